"""Session review: walking errors against the route in force, metrics, CSV, table and plot."""

from __future__ import annotations

import csv
import io
import json
import math
import struct
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from isana.io.log import SessionLogWriter
from isana.review import (
    TimelineCursor,
    compare_reviews,
    distance_to_route_m,
    format_comparison,
    format_csv,
    format_table,
    format_timeline,
    parse_csv,
    review_log,
)
from isana.review.plot import plot_reviews
from tests.review.logs import alert, arrived, command, pose, route, said, tracks

ROUTE_1 = [{"x_m": 0.0, "y_m": 0.0, "level": 1}, {"x_m": 30.0, "y_m": 0.0, "level": 1}]
ROUTE_2 = [{"x_m": 18.0, "y_m": 0.0, "level": 1}, {"x_m": 18.0, "y_m": 5.0, "level": 1},
           {"x_m": 30.0, "y_m": 5.0, "level": 1}]


def walker_position(t: float) -> tuple[float, float]:
    """The scripted walk: 1 m/s along the first route with two excursions, then the new route.

    Excursion A: 5.0–10.0 s at 2 m off (an error). Excursion B: 14.0–16.0 s at 1.5 m off (too
    short). At 18 s the route is re-planned north; walking it is not an error although it is far
    from the old route. Excursion C: 26.0–30.5 s, 2 m off the new route (an error).
    """
    if t < 18.0:
        y = 2.0 if 5.0 <= t < 10.0 else (1.5 if 14.0 <= t < 16.0 else 0.0)
        return (t, y)
    if t < 23.0:
        return (18.0, t - 18.0)
    y = 7.0 if 26.0 <= t < 30.5 else 5.0
    return (18.0 + (t - 23.0), y)


def write_session(path: Path, *, arrive: bool = True, header: dict | None = None,
                  end_t: float = 35.0) -> Path:
    head = {"map": "building.json", "source": "sim", "started_at": "2026-12-12T08:00:00+00:00"}
    head.update(header or {})
    with SessionLogWriter(path, head) as log:
        log.write_record(route(0.0, ROUTE_1, length_m=30.0, destination="601"))
        log.write_record(command(0.0, "navigate", source="voice", destination="601"))
        steps = round(end_t * 10)
        for i in range(steps + 1):
            t = i / 10
            x, y = walker_position(t)
            log.write_record(pose(t, x, y))
            if i == 60:
                log.write_record(alert(t, "off_route"))
                log.write_record(said(t, "You are off the route", priority="warning", x=x, y=y))
            if i == 120:
                log.write_record(said(t, "Turn left in 5 steps", end="interrupted", x=x, y=y))
                log.write_record(alert(t, "obstacle"))
                log.write_record(tracks(t, (3, x + 1.2, y)))
            if i == 180:
                log.write_record(route(t, ROUTE_2, length_m=17.0, reason="replan"))
                log.write_record(command(t, "repeat"))
        if arrive:
            log.write_record(arrived(end_t, "601"))
    return path


@pytest.fixture
def session(tmp_path: Path) -> Path:
    return write_session(tmp_path / "trainee-a.jsonl")


def test_known_excursions_give_exactly_the_expected_walking_errors(session):
    r = review_log(session)
    assert r.walking_errors == 2
    stretches = [(s.t_start_s, s.t_end_s, s.is_error) for s in r.stretches]
    assert stretches == [(5.0, 10.0, True), (14.0, 16.0, False), (26.0, 30.5, True)]
    assert r.stretches[0].max_distance_m == pytest.approx(2.0)
    assert r.stretches[2].route_reason == "replan"
    assert r.time_off_course_s == pytest.approx(11.5)


def test_the_contract_metrics_are_computed(session):
    j = review_log(session).as_json()
    assert list(j)[:8] == ["log", "travel_time_s", "distance_m", "walking_errors", "replans", "alerts",
                           "utterances", "arrived"]
    assert j["travel_time_s"] == pytest.approx(35.0)
    assert j["replans"] == 1
    assert j["alerts"] == {"obstacle": 1, "off_route": 1}
    assert j["utterances"] == {"finished": 1, "interrupted": 1}
    assert j["arrived"] is True
    assert j["guidance_cut_off"] == 1
    assert j["commands"] == {"by_source": {"key": 1, "voice": 1}, "by_action": {"navigate": 1, "repeat": 1}}
    assert j["obstacles"]["encounters"] == 1
    assert j["obstacles"]["closest_m"] == pytest.approx(1.2)


def test_distance_is_the_unfiltered_sum_of_pose_steps(session):
    expected = 0.0
    prev = None
    for i in range(351):
        p = walker_position(i / 10)
        if prev is not None:
            expected += math.dist(p, prev)
        prev = p
    assert review_log(session).distance_m == pytest.approx(expected)


def test_an_excursion_of_exactly_the_limit_is_not_an_error(tmp_path):
    records = [{"type": "session", "schema": 1, "t": 0.0},
               {"t": 0.0, "type": "route", "waypoints": ROUTE_1, "length_m": 30.0, "reason": "start"}]
    for i in range(101):
        t = i / 10
        records.append({"t": t, "type": "pose", "x_m": t, "y_m": 3.0 if 2.0 <= t < 5.0 else 0.0,
                        "yaw_rad": 0.0, "level": 1})
    assert review_log(records).walking_errors == 0
    assert review_log(records, error_s=2.9).walking_errors == 1
    assert review_log(records, off_course_m=3.5).stretches == ()


def test_a_replan_that_meets_the_walker_is_not_an_error():
    records = [{"t": 0.0, "type": "route", "waypoints": ROUTE_1, "length_m": 30.0, "reason": "start"}]
    for i in range(200):
        t = i / 10
        records.append(pose(t, 5.0, t, 1))
        if i == 10:  # 1 s after leaving, the engine re-routes from where the walker is
            records.append({"t": t, "type": "route", "reason": "reroute", "length_m": 30.0,
                            "waypoints": [{"x_m": 5.0, "y_m": 1.0, "level": 1},
                                          {"x_m": 5.0, "y_m": 30.0, "level": 1}]})
    r = review_log(records)
    assert (r.walking_errors, r.reroutes, r.replans) == (0, 1, 0)


def test_a_truncated_log_still_reviews(tmp_path):
    path = write_session(tmp_path / "crash.jsonl", arrive=False, end_t=12.0)
    with path.open("a", encoding="utf-8") as fh:
        fh.write('{"t": 12.1, "type": "pose", "x_m": 12.')
    r = review_log(path)
    assert r.truncated
    assert not r.arrived
    assert r.walking_errors == 1  # excursion A; B was cut off by the crash
    assert r.travel_time_s is None  # never arrived: no travel time
    assert r.time_walked_s == pytest.approx(12.0)
    assert r.as_json()["truncated"] is True


def test_no_route_means_no_errors_and_no_travel_time():
    records = [pose(i / 10, 100.0, 0.0, 0) for i in range(100)]
    r = review_log(records)
    assert (r.walking_errors, r.travel_time_s, r.time_walked_s, r.arrived) == (0, None, 0.0, False)


def test_cancelling_navigation_ends_the_route_in_force():
    records = [{"t": 0.0, "type": "route", "waypoints": ROUTE_1, "length_m": 30.0, "reason": "start"},
               {"t": 1.0, "type": "command", "source": "key", "action": "cancel"}]
    records += [pose(1 + i / 10, 3.0, 10.0, 1) for i in range(100)]
    assert review_log(records).walking_errors == 0


def test_a_route_across_levels_only_judges_the_walkers_floor():
    route = [(0.0, 0.0, 1), (10.0, 0.0, 1), (10.0, 0.0, 6), (10.0, 20.0, 6)]
    assert distance_to_route_m(5.0, 3.0, 1, route) == pytest.approx(3.0)
    assert distance_to_route_m(12.0, 10.0, 6, route) == pytest.approx(2.0)
    assert distance_to_route_m(5.0, 3.0, 3, route) is None


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(st.floats(-50, 50), st.floats(-50, 50))
def test_the_distance_to_a_route_is_never_more_than_to_any_waypoint(x, y):
    route = [(0.0, 0.0, None), (10.0, 0.0, None), (10.0, 10.0, None)]
    d = distance_to_route_m(x, y, 0, route)
    assert d is not None
    assert d <= min(math.hypot(x - wx, y - wy) for wx, wy, _ in route) + 1e-9


def test_csv_round_trips(tmp_path, session):
    other = write_session(tmp_path / "trainee-b.jsonl", arrive=False, end_t=20.0)
    reviews = [review_log(session), review_log(other)]
    text = format_csv(reviews)
    rows = list(csv.reader(io.StringIO(text)))
    assert len(rows) == 3  # header + one row per log, no average
    back = parse_csv(text)
    for r, row in zip(reviews, back):
        j = r.as_json()
        for key in ("log", "walking_errors", "replans", "reroutes", "arrived", "truncated", "alerts",
                    "utterances", "help_requests"):
            assert row[key] == j[key], key
        for key in ("travel_time_s", "distance_m", "time_off_course_s", "time_walked_s"):
            assert row[key] == (None if j[key] is None else round(j[key], 2)), key
        assert row["closest_obstacle_m"] == round(r.closest_obstacle_m, 2)


def test_the_table_is_table_one_style_plain_text(tmp_path, session):
    other = write_session(tmp_path / "trainee-b.jsonl", arrive=False, end_t=20.0)
    table = format_table([review_log(session), review_log(other)])
    lines = table.splitlines()
    assert lines[0].split()[:3] == ["Session", "Errors", "Time(s)"]
    assert lines[1].split()[:3] == ["trainee-a", "2", "35.0"]
    assert lines[2].split()[:3] == ["trainee-b", "1", "-"]  # did not arrive: no travel time
    assert lines[3].split()[:3] == ["Average", "1.5", "35.0"]  # times of arrivals only
    assert lines[4] == ""  # then the footer
    assert "\x1b" not in table
    assert all(ord(c) < 128 for c in table)


def test_the_timeline_is_in_time_order_and_jumps_between_errors(session):
    r = review_log(session)
    times = [e.t_s for e in r.timeline]
    assert times == sorted(times)
    cursor = TimelineCursor(r.timeline)
    first = cursor.next_error()
    assert first is not None
    assert first.t_s == pytest.approx(5.0)
    assert (first.x_m, first.y_m) == pytest.approx((5.0, 2.0))
    second = cursor.next_error()
    assert second is not None
    assert second.t_s == pytest.approx(26.0)
    assert cursor.next_error() is None
    assert cursor.current is second
    assert cursor.previous_error() is first
    assert cursor.seek(12.0).t_s >= 12.0
    alert = cursor.next_of("alert")
    assert alert is not None
    assert alert.text == "Alert: obstacle"
    assert cursor.previous_of("alert").text == "Alert: off_route"
    assert cursor.previous_of("arrived") is None
    assert cursor.current.text == "Alert: off_route"
    kinds = {e.kind for e in r.timeline}
    assert {"route", "announce", "alert", "command", "arrived", "walking_error", "obstacle"} <= kinds
    text = format_timeline(r)
    assert "Walking error: off course" in text
    assert "at 5.0, 2.0" in text


def test_redacting_strips_every_position(session):
    r = review_log(session)
    j = r.as_json(redact=True, timeline=True)
    dumped = json.dumps(j)
    assert '"x_m"' not in dumped
    assert '"y_m"' not in dumped
    assert j["map"] is None
    assert "building.json" not in dumped
    assert "building.json" not in format_timeline(r, redact=True)
    assert "building.json" in format_timeline(r)
    assert j["log"] == "trainee-a.jsonl"
    assert " at 5.0, 2.0" not in format_timeline(r, redact=True)
    assert "x_m" not in format_csv([r], redact=True)


def test_sessions_compare_by_trainee_over_time_and_by_route(tmp_path):
    early = review_log(write_session(tmp_path / "a1.jsonl", header={"trainee": "Ana", "to": "601",
                                                                     "started_at": "2026-12-01T09:00:00"}))
    late = review_log(write_session(tmp_path / "a2.jsonl", end_t=12.0,
                                    header={"trainee": "Ana", "started_at": "2026-12-08T09:00:00"}))
    bob = review_log(write_session(tmp_path / "b1.jsonl", header={"trainee": "Bob"}))
    by_trainee = compare_reviews([late, bob, early], by="trainee")
    assert list(by_trainee.groups) == ["Ana", "Bob"]
    assert [s.log for s in by_trainee.groups["Ana"]] == [early.log, late.log]
    j = by_trainee.as_json()
    assert j["groups"][0]["change_walking_errors"] == late.walking_errors - early.walking_errors
    assert "first to last: errors -1" in format_comparison(by_trainee)
    by_route = compare_reviews([early, late, bob], by="route")
    assert set(by_route.groups) == {"to 601"}
    with pytest.raises(ValueError, match="expected 'trainee' or 'route'"):
        compare_reviews([early], by="day")


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_the_plot_is_a_real_image_of_the_right_size(tmp_path, session):
    r = review_log(session)
    out = plot_reviews([r], tmp_path / "one.png", size_px=(800, 600))
    assert png_size(out) == (800, 600)
    other = review_log(write_session(tmp_path / "b.jsonl", end_t=20.0))
    grid = plot_reviews([r, other, r], tmp_path / "grid.png")
    assert png_size(grid) == (1800, 1400)
    import matplotlib.image

    pixels = matplotlib.image.imread(grid)
    assert pixels[..., :3].std() > 0.05  # something was drawn, not a blank canvas


def test_bad_thresholds_are_refused(session):
    with pytest.raises(ValueError, match="off_course_m must be a positive distance"):
        review_log(session, off_course_m=0.0)
    with pytest.raises(ValueError, match="error_s must be a non-negative"):
        review_log(session, error_s=-1.0)


excursion_lists = st.lists(st.tuples(st.integers(1, 80), st.integers(2, 40), st.floats(1.05, 5.0)),
                           max_size=6)


@settings(max_examples=60, deadline=None)
@example([(30, 5, 2.0), (31, 7, 2.0), (29, 3, 1.5)] * 2)
@given(excursion_lists)
def test_walking_errors_are_exactly_the_excursions_longer_than_the_limit(excursions):
    """Random excursions (duration and gap in 0.1 s ticks, distance in m) along a straight route."""
    records: list[dict] = [{"t": 0.0, "type": "route", "waypoints": ROUTE_1, "length_m": 30.0,
                            "reason": "start"}]
    tick = 0
    expected_errors = 0
    expected_off = 0.0
    for duration, gap, off in excursions:
        for _ in range(gap):
            records.append(pose(tick / 10, 1.0, 0.0, 1))
            tick += 1
        for _ in range(duration):
            records.append(pose(tick / 10, 1.0, off, 1))
            tick += 1
        expected_errors += duration > 30  # "more than 3 s", exactly 3.0 s is not an error
        expected_off += duration / 10
    records.append(pose(tick / 10, 1.0, 0.0, 1))
    r = review_log(records)
    assert r.walking_errors == expected_errors
    assert len(r.stretches) == len(excursions)
    assert r.time_off_course_s == pytest.approx(expected_off)


def test_pipeline_style_records_review_sensibly():
    """Utterances are logged when they end, sometimes without a position; walking keys are many."""
    records = [{"t": 0.0, "type": "route", "waypoints": ROUTE_1, "length_m": 30.0, "reason": "start"},
               pose(0.0, 0.0, 0.0, 1),
               pose(2.0, 2.0, 0.0, 1)]
    records += [{"t": 0.1 * i, "type": "command", "source": "key", "action": "step_forward"}
                for i in range(1, 30)]
    records.append({"t": 2.5, "type": "announce", "text": "Walk ahead", "priority": "guidance",
                    "end": "finished", "queued_t": 0.2, "start_t": 0.3, "end_t": 2.5,
                    "x_m": None, "y_m": None})
    r = review_log(records)
    said = [e for e in r.timeline if e.kind == "announce"]
    assert [(e.t_s, e.x_m, e.y_m) for e in said] == [(0.3, 0.0, 0.0)]
    assert r.commands_by_action == {"step_forward": 29}
    assert not any(e.kind == "command" for e in r.timeline)


def test_a_flood_of_one_alert_is_one_timeline_entry_per_burst_and_counted_exactly():
    records = [pose(0.0, 0.0, 0.0, 1)]
    records += [{"t": i / 30, "type": "alert", "kind": "route_blocked"} for i in range(30)]
    records += [{"t": 0.5, "type": "alert", "kind": "obstacle_warning"}]
    records += [{"t": 5.0 + i / 30, "type": "alert", "kind": "route_blocked"} for i in range(10)]
    r = review_log(records)
    assert r.alerts == {"obstacle_warning": 1, "route_blocked": 40}
    alerts = [e for e in r.timeline if e.kind == "alert"]
    assert [e.text for e in alerts] == ["Alert: route_blocked, 30 times in 1.0 s", "Alert: obstacle_warning",
                                        "Alert: route_blocked, 10 times in 0.3 s"]
    assert alerts[0].detail["count"] == 30


def test_a_trip_through_the_elevator_is_plotted_one_panel_per_level(tmp_path):
    from isana.review.plot import levels_walked, panels

    route = [{"x_m": 0.0, "y_m": 0.0, "level": 1}, {"x_m": 10.0, "y_m": 0.0, "level": 1},
             {"x_m": 10.0, "y_m": 0.0, "level": 6}, {"x_m": 10.0, "y_m": 8.0, "level": 6}]
    records = [{"t": 0.0, "type": "route", "waypoints": route, "length_m": 18.0, "reason": "start"}]
    records += [pose(i / 10, i / 10, 0.0, 1) for i in range(101)]
    records += [pose(12 + i / 10, 10.0, i / 10, 6) for i in range(81)]
    r = review_log(records)
    assert r.walking_errors == 0  # the jump between floors is not judged
    assert levels_walked(r) == [1, 6]
    assert [level for _, level in panels([r])] == [1, 6]
    out = plot_reviews([r], tmp_path / "levels.png")
    assert png_size(out) == (1800, 700)
