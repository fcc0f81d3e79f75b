"""``isana review`` on the command line, as CONTRACT.md specifies it."""

from __future__ import annotations

import json
import struct

from tests.test_review import write_session


def test_review_json_has_the_contract_keys(tmp_path, isana_cli):
    log = write_session(tmp_path / "s1.jsonl")
    proc = isana_cli("review", str(log), "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert {"log", "travel_time_s", "distance_m", "walking_errors", "replans", "alerts", "utterances",
            "arrived"} <= set(doc)
    assert (doc["walking_errors"], doc["replans"], doc["arrived"]) == (2, 1, True)


def test_review_of_several_logs_gives_a_list_and_honours_the_thresholds(tmp_path, isana_cli):
    a = write_session(tmp_path / "s1.jsonl")
    b = write_session(tmp_path / "s2.jsonl", end_t=12.0, arrive=False)
    proc = isana_cli("review", str(a), str(b), "--json", "--error-s", "4.8")
    docs = json.loads(proc.stdout)
    assert [d["walking_errors"] for d in docs] == [1, 1]
    assert docs[1]["arrived"] is False


def test_review_table_and_csv(tmp_path, isana_cli):
    a = write_session(tmp_path / "s1.jsonl")
    b = write_session(tmp_path / "s2.jsonl", end_t=20.0)
    out = tmp_path / "out.csv"
    proc = isana_cli("review", str(a), str(b), "--table", "--csv", str(out))
    assert proc.returncode == 0, proc.stderr
    rows = proc.stdout.split("\n\n")[0].splitlines()
    assert [r.split()[0] for r in rows] == ["Session", "s1", "s2", "Average"]
    assert "\x1b" not in proc.stdout
    lines = out.read_text().splitlines()
    assert len(lines) == 3
    assert lines[0].startswith("log,travel_time_s,distance_m,walking_errors")


def test_review_plot_without_a_map_warns_and_draws_the_trajectory(tmp_path, isana_cli):
    log = write_session(tmp_path / "s1.jsonl", header={"map": "missing/building.json"})
    png = tmp_path / "s1.png"
    proc = isana_cli("review", str(log), "--plot", str(png), "--plot-size", "640x480")
    assert proc.returncode == 0, proc.stderr
    assert "warning" in proc.stderr
    assert "trajectory alone" in proc.stderr
    assert struct.unpack(">II", png.read_bytes()[16:24]) == (640, 480)


def test_review_timeline_lists_events_in_order(tmp_path, isana_cli):
    log = write_session(tmp_path / "s1.jsonl")
    proc = isana_cli("review", str(log), "--timeline")
    assert proc.returncode == 0, proc.stderr
    assert "Walking error: off course" in proc.stdout
    assert "Arrived at 601" in proc.stdout
    proc = isana_cli("review", str(log), "--timeline", "--json", "--redact")
    doc = json.loads(proc.stdout)
    assert doc["timeline"][0]["kind"] == "session"
    assert "x_m" not in proc.stdout


def test_review_refuses_a_missing_or_foreign_file(tmp_path, isana_cli):
    proc = isana_cli("review", str(tmp_path / "nope.jsonl"), "--json")
    assert proc.returncode == 2
    assert proc.stderr.startswith("isana: ")
    assert "no such session log" in proc.stderr
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0, "type": "pose"}\n')
    proc = isana_cli("review", str(bad))
    assert proc.returncode == 2
    assert "not a session header" in proc.stderr
    proc = isana_cli("review", str(bad), "--off-course-m", "0")
    assert proc.returncode == 2
    assert "--off-course-m" in proc.stderr


def test_review_of_a_log_cut_off_by_a_crash_warns_and_reviews(tmp_path, isana_cli):
    log = write_session(tmp_path / "crash.jsonl", arrive=False, end_t=12.0)
    with log.open("a", encoding="utf-8") as fh:
        fh.write('{"t": 12.1, "type": "po')
    proc = isana_cli("review", str(log), "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert (doc["truncated"], doc["arrived"], doc["walking_errors"]) == (True, False, 1)
    assert "cut off" in proc.stderr
