"""Where ``review --plot`` looks for the map a log header names."""

from __future__ import annotations

from pathlib import Path

import pytest

from isana.commands.review import find_map


@pytest.fixture
def project(tmp_path: Path) -> Path:
    (tmp_path / "proj" / "maps").mkdir(parents=True)
    (tmp_path / "proj" / "maps" / "b.json").write_text("{}", encoding="utf-8")
    (tmp_path / "proj" / "logs" / "2026").mkdir(parents=True)
    return tmp_path / "proj"


def test_a_relative_path_is_found_from_the_logs_folder_or_any_folder_above_it(project):
    log = project / "logs" / "2026" / "s.jsonl"
    assert find_map("maps/b.json", log) == project / "maps" / "b.json"


def test_a_relative_path_next_to_the_log_wins(project):
    (project / "logs" / "2026" / "maps").mkdir()
    near = project / "logs" / "2026" / "maps" / "b.json"
    near.write_text("{}", encoding="utf-8")
    assert find_map("maps/b.json", project / "logs" / "2026" / "s.jsonl") == near


def test_the_current_folder_is_tried_last(project, tmp_path, monkeypatch):
    monkeypatch.chdir(project)
    elsewhere = tmp_path / "other" / "s.jsonl"
    assert find_map("maps/b.json", elsewhere) == Path("maps/b.json")


def test_absolute_paths_are_taken_as_they_are(project):
    assert find_map(str(project / "maps" / "b.json"), Path("/nowhere/s.jsonl")) == project / "maps" / "b.json"
    assert find_map(str(project / "maps" / "gone.json"), project / "maps" / "s.jsonl") is None
