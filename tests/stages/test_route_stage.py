"""RouteStage: a route starts with its words, the guide leads to arrival, a blockage re-plans."""

from __future__ import annotations

from dataclasses import replace

from isana.guidance.route_stage import RouteStage
from isana.guidance.wording import Wording
from isana.mapping.places import resolve_place
from isana.planning.replanner import Replanner
from isana.records import AlertRecord, ArrivedRecord, RouteRecord, Say
from isana.state import EngineState
from isana.tracking.stage import TrackStage
from isana.types import NS_PER_S, Pose, Track

LOBBY = Pose(17.5, 3.0, 0.0, 1)
WORDS = Wording()


def stage_for(demo_map) -> RouteStage:
    return RouteStage(demo_map, Replanner(demo_map), TrackStage())


def test_a_route_starts_with_going_to_and_ends_with_arrival(demo_map):
    stage = stage_for(demo_map)
    place = resolve_place(demo_map, "101")
    events: list = []
    state = stage.start(EngineState(pose=LOBBY), place, "room 101", WORDS, events)
    assert state.mode == "navi" and state.route is not None and stage.guide is not None
    assert isinstance(events[0].body, RouteRecord)
    said = [e.body.announcement.text for e in events if isinstance(e.body, Say)]
    assert said[0] == "Going to room 101."
    at_goal = Pose(place.x_m, place.y_m, 0.0, place.level, stamp_ns=NS_PER_S)
    events = []
    for wp in state.route.waypoints[1:]:  # stand on each waypoint in turn
        pose = Pose(wp.x_m, wp.y_m, 0.0, wp.level, stamp_ns=NS_PER_S)
        state = stage.step(replace(state, pose=pose, stamp_ns=pose.stamp_ns), events)
    if not state.arrived:
        state = stage.step(replace(state, pose=at_goal), events)
    assert state.arrived and state.mode == "idle" and stage.guide is None
    assert [e.body.destination for e in events if isinstance(e.body, ArrivedRecord)] == ["101"]


def test_a_confirmed_track_on_the_way_blocks_and_replans(demo_map):
    stage = stage_for(demo_map)
    events: list = []
    state = stage.start(EngineState(pose=LOBBY), resolve_place(demo_map, "101"), "room 101", WORDS,
                        events)
    a, b = state.route.waypoints[0], state.route.waypoints[1]
    block = Track(1, True, (a.x_m + b.x_m) / 2, (a.y_m + b.y_m) / 2, 0.0, 0.0, 0.8, 0.8)
    events = []
    state = stage.replan(replace(state, tracks=(block,), stamp_ns=NS_PER_S), WORDS, events)
    kinds = [e.body.kind for e in events if isinstance(e.body, AlertRecord)]
    assert kinds == ["route_blocked"]
    reasons = [e.body.reason for e in events if isinstance(e.body, RouteRecord)]
    assert reasons == ["replan"] and state.replans == 1
