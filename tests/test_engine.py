"""Engine.step on the demo building, in process: modes, commands, cues, known structure."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from isana.io.mapfile import load_map
from isana.pipeline import Engine, EngineSettings
from isana.records import Say
from isana.types import Command, Frame, Pose


@pytest.fixture(scope="module")
def demo_map(repo_root):
    return load_map(repo_root / "maps" / "demo" / "building.json")


LOBBY = Pose(17.5, 3.0, 0.0, 1)


def said(events) -> list[str]:
    return [e.body.announcement.text for e in events if isinstance(e.body, Say)]


def start(engine: Engine, pose: Pose = LOBBY):
    state = engine.initial_state()
    return engine.step(state, Frame(0, pose=pose))


def test_the_engine_starts_idle_and_says_where_the_user_is(demo_map):
    engine = Engine(demo_map)
    state, events = start(engine)
    assert state.mode == "idle"
    assert any(t.startswith("You are in the Lobby") for t in said(events))
    state, events = engine.step(state, None, [Command("where_am_i", stamp_ns=1)])
    assert said(events)[0].startswith("You are in the Lobby")


def test_a_digit_then_enter_navigates_and_escape_returns_to_idle(demo_map):
    engine = Engine(demo_map)
    state, _ = start(engine)
    state, events = engine.step(state, None, [Command("select", value=1)])
    assert state.selection == 1 and "Press Enter" in said(events)[0]
    state, events = engine.step(state, None, [Command("confirm")])
    assert state.mode == "navi" and state.route is not None
    assert [e.kind for e in events].count("route") == 1
    state, events = engine.step(state, None, [Command("reset")])
    assert state.mode == "idle" and state.route is None
    assert "Navigation cancelled" in said(events)[0]


def test_an_unknown_destination_is_answered_with_the_closest_names(demo_map):
    engine = Engine(demo_map)
    state, _ = start(engine)
    state, events = engine.step(state, None, [Command("navigate", destination="room 6O1")])
    assert state.mode == "idle"
    assert "did you mean" in said(events)[0]


def test_the_spoken_cane_cue_follows_the_heading_error(demo_map):
    engine = Engine(demo_map, EngineSettings(speak_cue=True))
    state, _ = start(engine)
    state, _ = engine.step(state, None, [Command("navigate", destination="101")])
    facing_away = replace(LOBBY, yaw_rad=math.pi, stamp_ns=10**9)
    state, events = engine.step(state, Frame(10**9, pose=facing_away))
    assert state.haptic is not None and state.haptic.side != "none"
    assert any(t.lower().startswith(("turn", "keep turning")) for t in said(events)), said(events)


def test_walls_of_the_map_are_not_obstacles_but_an_unmapped_box_is(demo_map):
    from isana.io.sources.simulator import SimulatorSource
    from isana.sim.scene import scene_from_dict
    from isana.sim.walker import Walker

    # the lobby's west wall straight ahead, about 2 m away, and nothing else
    walker = Walker(demo_map.level(1), 12.5, 2.5, math.pi)
    empty = SimulatorSource(demo_map, scene_from_dict({"obstacles": []}), walker)
    engine = Engine(demo_map)
    state = engine.initial_state()
    for _ in range(7):
        state, _ = engine.step(state, empty.next_frame())
    assert state.depth_frames >= 1
    assert state.obstacles == ()
    boxed = SimulatorSource(demo_map, scene_from_dict(
        {"obstacles": [{"kind": "box", "at": [11.5, 2.5], "level": 1}]}), walker)
    engine = Engine(demo_map)
    state = engine.initial_state()
    for _ in range(7):
        state, _ = engine.step(state, boxed.next_frame())
    assert len(state.obstacles) == 1
    assert state.obstacles[0].z_m == pytest.approx(1.0, abs=0.3)
