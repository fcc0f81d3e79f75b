"""The review package's seams: records read through isana.records (a renamed field is refused and
named, never a silent zero), redaction on typed events, progress and summaries."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from isana.review import Redactor, format_progress, review_log, trainee_progress
from isana.review.parse import PoseEvent, Unreadable, parse_event
from isana.review.redact import coarsen
from tests.review.logs import (
    alert,
    arrived,
    coached_walk,
    command,
    header,
    pose,
    route,
    said,
    written_session,
)

LINE = [(0.0, 0.0, 1), (10.0, 0.0, 1)]


def test_a_pose_is_read_through_the_records():
    assert parse_event(pose(1.0, 2.0, 3.0, 6)) == PoseEvent(1.0, 2.0, 3.0, 0.0, 6)


def test_a_renamed_field_is_refused_and_named_never_a_silent_zero(tmp_path):
    renamed = [{"t": i / 10, "type": "pose", "x": i / 10, "y_m": 0.0, "yaw_rad": 0.0, "level": 1}
               for i in range(11)]
    log = written_session(tmp_path / "renamed.jsonl", header(), [route(0.0, LINE, length_m=10.0), *renamed])
    r = review_log(log)
    assert r.skipped_lines == 11
    assert r.distance_m == 0.0 and not r.trajectory
    assert r.skipped_reasons == ("pose record: field 'x_m' is missing",)
    assert r.as_json()["skipped_reasons"] == ["pose record: field 'x_m' is missing"]


def test_a_mistyped_field_is_named():
    event = parse_event({"t": 2.0, "type": "alert", "kind": 7})
    assert isinstance(event, Unreadable) and "'kind'" in event.reason and event.t_s == 2.0


def test_a_position_out_of_range_is_unreadable_not_a_jump():
    event = parse_event(pose(1.0, 1e308, 0.0))
    assert isinstance(event, Unreadable) and "out of range" in event.reason


def test_unknown_record_types_stay_in_the_timeline():
    r = review_log([header(), {"t": 1.0, "type": "teleport", "text": "beam me"}])
    assert [e.text for e in r.timeline if e.kind == "teleport"] == ["Teleport: beam me"]


def _walk(tmp_path: Path) -> Path:
    records = [command(0.0, "navigate", source="voice", destination="Room 101"),
               route(0.0, LINE, length_m=10.0, destination="Room 101"),
               said(0.5, "Turn to 2 o'clock, then walk 7 steps.", x=0.5, y=0.0),
               alert(0.7, "obstacle"),
               {"t": 0.8, "type": "place", "name": "Lobby", "level": 1}]
    records += [pose(i / 10, i / 10, 0.3) for i in range(101)]
    records.append(arrived(10.0, "room 101"))
    head = header(trainee="Ana", started_at="2026-12-01T09:00:00+00:00",
                  **{"from": "Lobby", "to": "Room 101"})
    return written_session(tmp_path / "walk.jsonl", head, records)


def test_redaction_replaces_names_drops_words_and_keeps_the_figures(tmp_path):
    path = _walk(tmp_path)
    plain, shared = review_log(path), review_log(path, redactor=Redactor())
    assert (shared.walking_errors, shared.travel_time_s, shared.distance_m) == (
        plain.walking_errors, plain.travel_time_s, plain.distance_m)
    dumped = json.dumps(shared.as_json(timeline=True))
    for word in ("Ana", "Lobby", "101", "o'clock", "2026", "walk.jsonl"):
        assert word not in dumped, word
    assert shared.trainee == "trainee A"
    assert shared.route_name == "place A to place B"  # "Room 101" and "room 101" are one place
    texts = [e.text for e in shared.timeline]
    assert "Arrived at place B" in texts and "Place: place A" in texts
    assert "Said (guidance, finished)" in texts


def test_pseudonyms_follow_the_order_names_are_met_and_ignore_case():
    redactor = Redactor()
    assert [redactor.place(n) for n in ("Lobby", "601", " lobby ", "Stair 1")] == [
        "place A", "place B", "place A", "place C"]
    assert redactor.person("Bob") == "trainee A"
    many = Redactor()
    assert [many.place(str(i)) for i in range(28)][-3:] == ["place Z", "place AA", "place AB"]


def test_the_redacted_header_keeps_only_relative_time():
    redactor = Redactor([{"started_at": "2026-12-01T09:00:00+00:00"}])
    head = redactor.header({"type": "session", "schema": 1, "t": 0.0, "map": "/home/ana/b.json",
                            "source": "/home/ana/walk.bag", "trainee": "Ana", "argv": ["--to", "101"],
                            "started_at": "2026-12-03T09:00:00+00:00"})
    assert head == {"type": "session", "schema": 1, "t": 0.0, "trainee": "trainee A",
                    "started_after_s": 2 * 86400.0}


def test_coarsening_is_idempotent(tmp_path):
    shared = review_log(_walk(tmp_path), redactor=Redactor())
    assert coarsen(shared).trajectory == shared.trajectory


def test_progress_with_one_session_shows_no_change_line(tmp_path):
    r = review_log(coached_walk(tmp_path / "one.jsonl", trainee="Ana"))
    text = format_progress(trainee_progress([r], " ANA "))
    assert text.splitlines()[0] == "Progress of Ana: 1 session, 1 arrived, 0 did not arrive"
    assert "First to last" not in text
    with pytest.raises(ValueError, match="trainees found: Ana"):
        trainee_progress([r], "Bob")
