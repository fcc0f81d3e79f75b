"""Fixtures of the bad-input catalogue: valid files to break, built once per session."""

from __future__ import annotations

import shutil
import wave
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "maps" / "demo"

#: 3 kB of fixed "random" bytes: what a user gets opening the wrong file or a broken download
JUNK = np.random.default_rng(13).integers(0, 256, 3000, dtype=np.uint8).tobytes()


@pytest.fixture(scope="session")
def demo_map() -> Path:
    """The demo building's map file (read only)."""
    return DEMO / "building.json"


@pytest.fixture(scope="session")
def demo_dxf() -> Path:
    """A real floor plan of the demo building (read only; millimetres)."""
    return DEMO / "level6.dxf"


@pytest.fixture(scope="session")
def good_wav(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One second of 16 kHz mono silence."""
    p = tmp_path_factory.mktemp("wav") / "good.wav"
    with wave.open(str(p), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(16000)
        w.writeframes(b"\0\0" * 16000)
    return p


@pytest.fixture(scope="session")
def sim_session(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(session log, recorded ROS1 bag) of a short simulated walk on the demo building."""
    from tests.hardening._cli import run_cli

    d = tmp_path_factory.mktemp("session")
    log, bag = d / "walk.jsonl", d / "walk.bag"
    result = run_cli("sim", "--from", "Lobby", "--to", "Information desk", "--headless",
                     "--log", log, "--record", bag, timeout_s=120)
    assert result.code == 0, result.stderr
    return log, bag


@pytest.fixture
def demo_map_copy(tmp_path: Path, demo_map: Path) -> Path:
    """A private copy of the demo map for commands that edit it."""
    return Path(shutil.copy(demo_map, tmp_path / "building.json"))


@pytest.fixture(autouse=True)
def _private_map_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Maps built here go to a throw-away cache, never the user's ``~/.cache/isana``."""
    monkeypatch.setenv("ISANA_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "map-cache"))
