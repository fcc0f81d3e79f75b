"""Issue 22: writes are never redirected through a planted symlink or a predictable temp file, and
files holding a trajectory, a name or speech are private (0600), existing ones included."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from isana.io.control_points import write_control_points
from isana.localization.align import ControlPoint
from tests.hardening._cli import assert_bad_input, run_cli


def _mode(path: Path) -> int:
    return stat.S_IMODE(os.lstat(path).st_mode)


def test_a_symlink_at_the_log_path_is_refused_and_its_target_untouched(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    victim.chmod(0o644)
    link = tmp_path / "walk.jsonl"
    link.symlink_to(victim)
    assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--log", link),
                     link, match="symlink")
    assert victim.read_text() == "precious"
    assert _mode(victim) == 0o644


def test_an_existing_0644_log_becomes_0600(tmp_path: Path) -> None:
    log = tmp_path / "walk.jsonl"
    log.write_text("old\n")
    log.chmod(0o644)
    result = run_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--log", log, timeout_s=120)
    assert result.code == 0, result.stderr
    assert _mode(log) == 0o600


def test_align_save_never_writes_through_a_predictable_temp_file(tmp_path: Path) -> None:
    cp = write_control_points(tmp_path / "cp.csv", [
        ControlPoint(0.0, 0.0, 1.0, 1.0), ControlPoint(10.0, 0.0, 11.0, 1.0),
        ControlPoint(0.0, 5.0, 1.0, 6.0)])
    map_path = tmp_path / "building.json"
    map_path.write_text(json.dumps({"schema": 1, "levels": []}))
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (tmp_path / "building.json.tmp").symlink_to(victim)
    result = run_cli("align", cp, "--json", "--save", map_path)
    assert result.code == 0, result.stderr
    assert victim.read_text() == "precious"
    assert "alignment" in json.loads(map_path.read_text())
    leftovers = {p.name for p in tmp_path.iterdir()} - {"cp.csv", "building.json", "victim.txt",
                                                       "building.json.tmp"}
    assert leftovers == set()
