"""Shared fixtures: the real data folder, the repository root, a fresh CLI runner."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# Property tests are reproducible: derandomized (the same examples every run, in CI and here), no
# example database; a failure one of them finds becomes an explicit ``@example`` regression.
# ``ISANA_HYPOTHESIS=explore`` searches with fresh random examples when hunting for new bugs.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("explore", derandomize=False, database=None, print_blob=True)
settings.load_profile(os.environ.get("ISANA_HYPOTHESIS", "ci"))

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("ISANA_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(autouse=True)
def _hermetic_user_folders(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests never write the user's settings or map cache (subprocesses inherit these too)."""
    base = tmp_path_factory.getbasetemp()
    monkeypatch.setenv("ISANA_CONFIG_DIR", str(base / "config"))
    monkeypatch.setenv("ISANA_CACHE_DIR", str(base / "cache"))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root."""
    return REPO


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data``: real public data; the test skips with a reason when absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real test data not found at {SHARED_DATA} (set ISANA_SHARED_DATA)")
    return SHARED_DATA


def run_isana(*args: str, stdin: str | None = None, timeout: float = 120, cwd: Path | None = None,
              env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m isana ARGS`` as a user would; returns the completed process."""
    full_env = dict(os.environ)
    full_env.pop("ISANA_DEBUG", None)
    if env:
        full_env.update(env)
    return subprocess.run(
        [sys.executable, "-m", "isana", *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd or REPO,
        env=full_env,
        check=False,
    )


@pytest.fixture
def isana_cli():
    """The :func:`run_isana` helper as a fixture."""
    return run_isana


def pytest_addoption(parser: pytest.Parser) -> None:
    """``--update-golden`` rewrites the golden replay logs instead of comparing with them."""
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite tests/golden/*.jsonl from the current code (review the diff)")


@pytest.fixture
def update_golden(request: pytest.FixtureRequest) -> bool:
    """Whether this run refreshes the golden files."""
    return bool(request.config.getoption("--update-golden"))
