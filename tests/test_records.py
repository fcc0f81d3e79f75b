"""The session-log schema as typed records: round trips, clear errors, the golden log parses."""

from __future__ import annotations

import json

import pytest

from isana.errors import LogError
from isana.records import (
    AlertRecord,
    AnnounceRecord,
    CommandRecord,
    OtherRecord,
    PoseRecord,
    RouteRecord,
    SessionHeader,
    TracksRecord,
    parse_record,
)
from isana.types import Action, Command, Waypoint


def test_every_line_of_the_golden_log_parses_and_writes_back_the_same(repo_root):
    from isana.jsonable import dump_json

    lines = (repo_root / "tests" / "golden" / "demo_walk.replay.jsonl").read_text().splitlines()
    header = SessionHeader.from_json(json.loads(lines[0]))
    assert header.source.startswith("bag:") and header.trainee is None
    kinds = set()
    for line in lines[1:]:
        record = parse_record(json.loads(line))
        kinds.add(type(record))
        assert dump_json(record.to_json()) == line
    assert {PoseRecord, RouteRecord, TracksRecord, AnnounceRecord, CommandRecord} <= kinds
    assert OtherRecord not in kinds


def test_optional_fields_are_left_out_as_the_contract_shows():
    assert CommandRecord("key", "repeat", t=1.5).to_json() == {
        "t": 1.5, "type": "command", "source": "key", "action": "repeat"}
    assert AlertRecord("obstacle_warning", range_m=1.2).at(2.0).to_json() == {
        "t": 2.0, "type": "alert", "kind": "obstacle_warning", "range_m": 1.2}
    route = RouteRecord((Waypoint(1.0, 2.0, 1), Waypoint(3.0, 2.0, 1)), 2.0, "start", 0, "101")
    assert parse_record(route.to_json()) == route


def test_the_trainee_is_in_the_header_only_when_given():
    assert "trainee" not in SessionHeader(map=None, source="sim").to_json()
    header = SessionHeader(map="/m.json", source="sim", trainee="Alex", fields={"from": "Lobby"})
    d = header.to_json()
    assert d["trainee"] == "Alex" and d["from"] == "Lobby" and d["type"] == "session"
    assert SessionHeader.from_json(d) == header


@pytest.mark.parametrize(("line", "field"), [
    ({"t": 0.0, "type": "pose", "x_m": 1.0, "yaw_rad": 0.0, "level": 1}, "y_m"),
    ({"t": 0.0, "type": "pose", "x_m": "1", "y_m": 1.0, "yaw_rad": 0.0, "level": 1}, "x_m"),
    ({"t": 0.0, "type": "pose", "x_m": 1.0, "y_m": 1.0, "yaw_rad": 0.0, "level": True}, "level"),
    ({"t": 0.0, "type": "announce", "priority": "info", "end": "finished"}, "text"),
    ({"t": 0.0, "type": "route", "waypoints": [{"x_m": 1}], "length_m": 1.0, "reason": "start"}, "y_m"),
    ({"type": "alert", "kind": "x"}, "t"),
])
def test_a_missing_or_mistyped_field_is_named(line, field):
    with pytest.raises(LogError, match=f"'{field}'"):
        parse_record(line)


def test_unknown_record_types_are_kept():
    record = parse_record({"t": 1.0, "type": "future_thing", "n": 3})
    assert isinstance(record, OtherRecord) and record.to_json()["n"] == 3


def test_actions_are_a_str_enum_and_commands_refuse_unknown_ones():
    assert Command("navigate").action is Action.NAVIGATE
    assert Action("ride_up") == "ride_up"
    with pytest.raises(ValueError, match="unknown command action 'fly'"):
        Command("fly")  # type: ignore[arg-type]
