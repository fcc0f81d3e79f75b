"""Privacy and safety: logs are private, redaction strips positions, no input is ever executed,
and paths named inside a map file cannot reach outside its folder."""

from __future__ import annotations

import ast
import json
import os
import re
import stat
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from isana.io.log import LOG_DIR_ENV, SessionLogWriter, default_log_dir, default_log_path
from tests.hardening._cli import run_cli

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("isana", "isana_tui")
POSITION_KEYS = {"x_m", "y_m", "centroid", "waypoints", "positions", "trajectory", "at", "label_point"}


# -- session logs are private ------------------------------------------------------------------------

def test_a_new_session_log_is_readable_by_its_owner_only(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        with SessionLogWriter(tmp_path / "a.jsonl", {"map": "m", "source": "sim"}) as log:
            log.write("pose", 0.1, x_m=1.0, y_m=2.0, yaw_rad=0.0, level=1)
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.jsonl").stat().st_mode) == 0o600


def test_overwriting_a_world_readable_log_makes_it_private(tmp_path: Path) -> None:
    p = tmp_path / "old.jsonl"
    p.write_text("old\n", encoding="utf-8")
    p.chmod(0o644)
    SessionLogWriter(p, {"map": "m", "source": "sim"}).close()
    assert stat.S_IMODE(p.stat().st_mode) == 0o600
    assert "old" not in p.read_text(encoding="utf-8")


def test_a_simulated_walk_writes_a_private_log(sim_session: tuple[Path, Path]) -> None:
    assert stat.S_IMODE(sim_session[0].stat().st_mode) == 0o600


def test_the_logs_folder_is_a_setting(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(LOG_DIR_ENV, str(tmp_path / "private"))
    assert default_log_dir() == tmp_path / "private"
    path = default_log_path("trainer")
    assert path.parent == tmp_path / "private" and path.name.startswith("trainer-")
    SessionLogWriter(path, {"map": "m", "source": "sim"}).close()  # the folder is made on demand
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    monkeypatch.delenv(LOG_DIR_ENV)
    assert default_log_dir() == Path("logs")


# -- redaction ---------------------------------------------------------------------------------------

def _keys(value: Any) -> Iterator[str]:
    if isinstance(value, dict):
        for k, v in value.items():
            yield k
            yield from _keys(v)
    elif isinstance(value, list):
        for v in value:
            yield from _keys(v)


def _review(log: Path, *flags: str) -> dict[str, Any]:
    result = run_cli("review", str(log), "--json", "--timeline", *flags)
    assert result.code == 0, result.stderr
    doc: dict[str, Any] = json.loads(result.stdout)
    return doc


def test_review_redact_strips_every_position_and_file_path(sim_session: tuple[Path, Path]) -> None:
    log = sim_session[0]
    plain = _review(log)
    assert POSITION_KEYS & set(_keys(plain)), "the unredacted review should hold positions"
    redacted = _review(log, "--redact")
    assert not POSITION_KEYS & set(_keys(redacted))
    assert redacted["map"] is None and redacted["source"] is None
    assert redacted["log"] == "session-1"  # a pseudonym: a log's name may hold a date or a name
    text = json.dumps(redacted)
    assert str(log.parent) not in text and "building.json" not in text
    # the figures an instructor shares are kept
    for key in ("travel_time_s", "distance_m", "walking_errors", "arrived", "utterances"):
        assert redacted[key] == plain[key]


def test_review_redact_csv_and_timeline_hold_no_coordinates(sim_session: tuple[Path, Path],
                                                           tmp_path: Path) -> None:
    log = sim_session[0]
    out = tmp_path / "shared.csv"
    assert run_cli("review", log, "--csv", out, "--redact").code == 0
    header, row = out.read_text(encoding="utf-8").splitlines()[:2]
    assert not {"x_m", "y_m", "map", "source"} & set(header.split(","))
    assert str(log.parent) not in row
    plain = run_cli("review", log, "--timeline").stdout
    redacted = run_cli("review", log, "--timeline", "--redact").stdout
    at = re.compile(r" at -?\d+\.\d, -?\d+\.\d")
    assert at.search(plain), "the unredacted timeline should say where things happened"
    assert not at.search(redacted)
    poses = [json.loads(line) for line in log.read_text(encoding="utf-8").splitlines()
             if '"type":"pose"' in line]
    for pose in poses:
        assert f"{pose['x_m']:.1f}, {pose['y_m']:.1f}" not in redacted


# -- nothing from a file is ever executed ------------------------------------------------------------

FORBIDDEN_MODULES = {"pickle", "cPickle", "_pickle", "marshal", "shelve", "dill", "joblib", "cloudpickle"}
FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__"}


def _python_files() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (REPO / pkg).rglob("*.py"))


def _unsafe_uses(path: Path, root: Path = REPO) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in sorted(ast.walk(tree), key=lambda n: getattr(n, "lineno", 0)):
        where = f"{path.relative_to(root)}:{getattr(node, 'lineno', 0)}"
        if isinstance(node, ast.Import):
            found += [f"{where}: import {a.name}" for a in node.names
                      if a.name.split(".")[0] in FORBIDDEN_MODULES]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in FORBIDDEN_MODULES:
            found.append(f"{where}: from {node.module} import ...")
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
            if isinstance(func, ast.Name) and name in FORBIDDEN_CALLS:
                found.append(f"{where}: {name}()")
            kwargs = {k.arg: k.value for k in node.keywords}
            if name in ("load", "load_all") and isinstance(func, ast.Attribute) \
                    and isinstance(func.value, ast.Name) and func.value.id == "yaml" \
                    and not _is_safe_loader(kwargs.get("Loader")):
                found.append(f"{where}: yaml.{name} without a safe Loader")
            if name in ("unsafe_load", "full_load", "unsafe_load_all", "full_load_all"):
                found.append(f"{where}: yaml.{name}")
            allow = kwargs.get("allow_pickle")
            if isinstance(allow, ast.Constant) and allow.value is True:
                found.append(f"{where}: allow_pickle=True")
            shell = kwargs.get("shell")
            if isinstance(shell, ast.Constant) and shell.value is True:
                found.append(f"{where}: shell=True")
            if name in ("system", "popen") and isinstance(func, ast.Attribute) \
                    and isinstance(func.value, ast.Name) and func.value.id == "os":
                found.append(f"{where}: os.{name}()")
            if name in ("read_pickle", "to_pickle"):
                found.append(f"{where}: {name}()")
    return found


def _is_safe_loader(node: ast.expr | None) -> bool:
    text = ast.unparse(node) if node is not None else ""
    return "SafeLoader" in text or "CSafeLoader" in text or "BaseLoader" in text


def test_no_module_deserialises_or_executes_what_it_reads() -> None:
    files = _python_files()
    assert len(files) > 50
    problems = [p for f in files for p in _unsafe_uses(f)]
    assert problems == []


def test_the_scanner_finds_what_it_forbids(tmp_path: Path) -> None:
    probe = tmp_path / "probe.py"
    probe.write_text("import pickle\nimport yaml\nimport subprocess\nimport numpy as np\n"
                     "yaml.load(s)\nyaml.load(s, Loader=yaml.SafeLoader)\neval('1')\n"
                     "np.load(p, allow_pickle=True)\nsubprocess.run('ls', shell=True)\n", encoding="utf-8")
    assert [p.split(": ", 1)[1] for p in _unsafe_uses(probe, tmp_path)] == [
        "import pickle", "yaml.load without a safe Loader", "eval()", "allow_pickle=True", "shell=True"]


# -- map bundles cannot reach outside their folder ---------------------------------------------------

@pytest.mark.parametrize("escape", ["../../../../etc/passwd", "/etc/shadow", "..\\..\\secret.dxf"])
def test_file_names_inside_a_map_are_never_opened(escape: str, tmp_path: Path, demo_map: Path) -> None:
    doc = json.loads(demo_map.read_text(encoding="utf-8"))
    for source in doc["sources"]:
        source["file"] = escape
    bundle = tmp_path / "bundle"
    bundle.mkdir()
    mapfile = bundle / "building.json"
    mapfile.write_text(json.dumps(doc), encoding="utf-8")
    opened: list[str] = []

    def audit(event: str, args: tuple[Any, ...]) -> None:
        if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
            opened.append(os.fsdecode(args[0]))

    sys.addaudithook(audit)  # hooks cannot be removed; this one only appends to a local list
    start = len(opened)
    for argv in (("map", "info", mapfile, "--json"),
                 ("plan", mapfile, "--from", "Lobby", "--to", "101", "--json"),
                 ("map", "poi", "add", mapfile, "--name", "Bench", "--at", "18,5", "--level", "1")):
        result = run_cli(*argv)
        assert result.code == 0, result.stderr
    seen = opened[start:]
    opened.clear()  # the hook stays installed; keep it cheap for later tests
    outside = [p for p in seen if escape in p or p.endswith(("passwd", "shadow", "secret.dxf"))]
    assert outside == []
    written = json.loads(mapfile.read_text(encoding="utf-8"))
    assert [s["file"] for s in written["sources"]] == [escape] * len(doc["sources"])  # kept as data


def test_map_build_records_plan_names_not_paths(tmp_path: Path, demo_dxf: Path) -> None:
    import shutil

    plan = Path(shutil.copy(demo_dxf, tmp_path / "level6.dxf"))
    out = tmp_path / "m.json"
    result = run_cli("map", "build", plan, "--levels", "6", "-o", out)
    assert result.code == 0, result.stderr
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert [s["file"] for s in doc["sources"]] == ["level6.dxf"]
    assert str(tmp_path) not in out.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", ["walk.bag", "walk.mcap", "walk_ros2"])
def test_a_recorded_bag_is_private_like_a_log(name: str, tmp_path: Path) -> None:
    from isana.io.bags import BagRecorder

    path = tmp_path / name
    with BagRecorder(path):
        pass
    assert stat.S_IMODE(path.stat().st_mode) == (0o700 if path.is_dir() else 0o600)
    if path.is_dir():
        assert {stat.S_IMODE(p.stat().st_mode) for p in path.iterdir()} == {0o600}
