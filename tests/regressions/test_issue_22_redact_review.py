"""Issue 22, privacy of review: ``--redact`` keeps no trainee name, wall-clock start, place name,
spoken text or position beyond a coarse grid, in any output; review CSV and plots are 0600 (an
existing 0644 file too); a relative map path in a header is found from another folder.

Built from a real ``isana sim --headless --log`` walk recorded with a relative ``--map`` in a
project folder, plus walks written with the records."""

from __future__ import annotations

import json
import re
import shutil
import stat
import struct
from pathlib import Path

import pytest

from isana.io.log import read_log
from isana.io.mapfile import load_map
from isana.resources import resource_path
from isana.review import GRID_M, Redactor, review_log
from tests.review.logs import coached_walk, set_header, sim_log

TRAINEE = "Ana Lopez"


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """proj/maps/building.json, and in proj/logs/ a real sim walk recorded from proj with
    ``--map maps/building.json --trainee`` (its header then names the map as typed, relative
    to proj, as isana wrote it before the header held absolute paths) and two walks written
    with the records, all of trainee Ana Lopez on three days."""
    proj = tmp_path_factory.mktemp("proj")
    (proj / "maps").mkdir()
    (proj / "logs").mkdir()
    shutil.copy(resource_path("demo", "building.json"), proj / "maps" / "building.json")
    sim_log(proj / "logs" / "walk-20261201-0900.jsonl", "Lobby", "101", "--map", "maps/building.json",
            "--trainee", TRAINEE, cwd=proj)
    set_header(proj / "logs" / "walk-20261201-0900.jsonl", map="maps/building.json",
               started_at="2026-12-01T09:00:00+00:00")
    coached_walk(proj / "logs" / "walk-20261208-0930.jsonl", trainee=TRAINEE,
                 started_at="2026-12-08T09:30:00+00:00")
    coached_walk(proj / "logs" / "walk-20261215-1000.jsonl", goal="601", strays=False, trainee=TRAINEE,
                 started_at="2026-12-15T10:00:00+00:00")
    return proj


def _logs(project: Path) -> list[str]:
    return sorted(str(p) for p in (project / "logs").glob("*.jsonl"))


def _forbidden(project: Path) -> list[re.Pattern[str]]:
    """Everything that names a person, a place or a wall-clock time, or says what was spoken."""
    smap = load_map(project / "maps" / "building.json")
    names = {r.label for lvl in smap.levels for r in lvl.regions if r.label}
    names |= {p.name for p in smap.pois} | {c.name for c in smap.connectors}
    words = [*names, "Ana", "Lopez", "building.json", "walk-2026", str(project)]
    patterns = [re.compile(rf"(?<![\w.]){re.escape(w)}(?![\w.])", re.IGNORECASE) for w in words]
    patterns.append(re.compile(r"\d{4}-\d{2}-\d{2}"))  # an ISO date
    patterns.append(re.compile(r"\d{1,2}:\d{2}"))  # a clock time
    for path in _logs(project):
        for record in read_log(path).records:
            if record["type"] == "announce" and len(record["text"]) > 3:
                patterns.append(re.compile(re.escape(record["text"])))
            if record["type"] == "pose":
                patterns.append(re.compile(re.escape(f"{record['x_m']:.1f}, {record['y_m']:.1f}")))
    return patterns


REDACTED_RUNS = {
    "json timeline": ("--json", "--timeline"),
    "table": ("--table",),
    "timeline": ("--timeline",),
    "compare trainee": ("--compare", "trainee"),
    "compare route json": ("--compare", "route", "--json"),
    "trainee progress": ("--trainee", TRAINEE),
    "trainee progress json": ("--trainee", TRAINEE, "--json"),
}


@pytest.mark.parametrize("run", REDACTED_RUNS, ids=list(REDACTED_RUNS))
def test_redacted_output_names_no_person_place_wall_clock_or_spoken_words(run, project, isana_cli, tmp_path):
    csv_out = tmp_path / "shared.csv"
    proc = isana_cli("review", *_logs(project), *REDACTED_RUNS[run], "--redact", "--csv", str(csv_out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() or run == "trainee progress"  # with --csv, progress prints nothing
    shared_csv = csv_out.read_text(encoding="utf-8")
    for text in (proc.stdout, shared_csv):
        for pattern in _forbidden(project):
            assert not pattern.search(text), (pattern.pattern, text[:2000])
    assert ",trainee A," in shared_csv and "place A to place" in shared_csv


def test_the_plain_review_does_name_them(project, isana_cli):
    """The patterns above find what a plain review shows (so their absence means something)."""
    text = isana_cli("review", *_logs(project), "--json", "--timeline").stdout
    found = [p.pattern for p in _forbidden(project) if p.search(text)]
    assert len(found) > 10
    assert any("Ana" in p for p in found) and any("Lobby" in p for p in found)
    assert r"\d{4}-\d{2}-\d{2}" in found


def test_redacted_json_keeps_the_figures_and_gives_cells_not_coordinates(project, isana_cli):
    logs = _logs(project)
    plain = json.loads(isana_cli("review", *logs, "--json", "--timeline").stdout)
    shared = json.loads(isana_cli("review", *logs, "--json", "--timeline", "--redact").stdout)
    for a, b in zip(plain, shared):
        for key in ("travel_time_s", "distance_m", "walking_errors", "arrived", "utterances",
                    "help_requests"):
            assert a[key] == b[key], key
        assert b["started_at"] is None and b["map"] is None and b["source"] is None
        dumped = json.dumps(b)
        assert '"x_m"' not in dumped and '"y_m"' not in dumped
        cells = [e["cell"] for e in b["timeline"] if "cell" in e]
        assert cells and all(all(isinstance(v, int) for v in c[:2]) for c in cells)
    assert [d["log"] for d in shared] == ["session-1", "session-2", "session-3"]
    assert [d["started_after_s"] for d in shared] == [0.0, 7 * 86400 + 1800.0, 14 * 86400 + 3600.0]


def test_pseudonyms_are_stable_across_the_logs_of_one_review(project, isana_cli):
    shared = json.loads(isana_cli("review", *_logs(project), "--json", "--redact").stdout)
    routes = [d["route"] for d in shared]
    assert routes[0] == routes[1] != routes[2]  # Lobby to 101 twice, then Lobby to 601
    assert routes[0].startswith("place A to place ")
    assert {d["trainee"] for d in shared} == {"trainee A"}


def test_redacted_positions_are_on_the_coarse_grid_and_the_plot_has_no_map(project, isana_cli, tmp_path):
    review = review_log(_logs(project)[0], redactor=Redactor())
    assert review.redacted and review.trajectory
    for _, x, y, _, _ in review.trajectory:
        assert (x / GRID_M) % 1 == pytest.approx(0.5) and (y / GRID_M) % 1 == pytest.approx(0.5)
    out = tmp_path / "shared.png"
    proc = isana_cli("review", *_logs(project), "--plot", str(out), "--redact")
    assert proc.returncode == 0, proc.stderr
    assert "warning" not in proc.stderr  # the map is left out on purpose, not missed
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_review_csv_and_plots_are_private_even_over_an_existing_public_file(project, isana_cli, tmp_path):
    csv_out, png_out, progress_png = tmp_path / "r.csv", tmp_path / "r.png", tmp_path / "p.png"
    for path in (csv_out, png_out, progress_png):
        path.write_text("old", encoding="utf-8")
        path.chmod(0o644)
    logs = _logs(project)
    assert isana_cli("review", *logs, "--csv", str(csv_out), "--plot", str(png_out)).returncode == 0
    assert isana_cli("review", *logs, "--trainee", TRAINEE, "--plot", str(progress_png)).returncode == 0
    for path in (csv_out, png_out, progress_png):
        assert stat.S_IMODE(path.stat().st_mode) == 0o600, path
        assert "old" not in path.read_bytes().decode("latin-1")[:3]


def test_a_relative_map_path_in_the_header_is_found_from_another_folder(project, isana_cli, tmp_path):
    log = _logs(project)[0]
    assert read_log(log).header["map"] == "maps/building.json"  # as typed in proj/
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = elsewhere / "plot.png"
    proc = isana_cli("review", log, "--plot", str(out), "--plot-size", "640x480", cwd=elsewhere)
    assert proc.returncode == 0, proc.stderr
    assert "warning" not in proc.stderr, proc.stderr
    assert struct.unpack(">II", out.read_bytes()[16:24]) == (640, 480)
    moved = tmp_path / "moved.jsonl"  # a log away from its project: the map really is missing
    shutil.copy(log, moved)
    proc = isana_cli("review", str(moved), "--plot", str(elsewhere / "alone.png"), cwd=elsewhere)
    assert proc.returncode == 0 and "was not found" in proc.stderr
