"""Navigator: the table from action to handler, and destinations said back for confirmation."""

from __future__ import annotations

from isana.pipeline import Engine
from isana.records import Say, SetVerbosity
from isana.types import Action, Command, Frame, Pose

LOBBY = Pose(17.5, 3.0, 0.0, 1)


def said(events) -> list[str]:
    return [e.body.announcement.text for e in events if isinstance(e.body, Say)]


def started(demo_map):
    engine = Engine(demo_map)
    state, _ = engine.step(engine.initial_state(), Frame(0, pose=LOBBY))
    return engine, state


def test_an_unsure_destination_is_said_back_and_waits_for_yes(demo_map):
    engine, state = started(demo_map)
    state, events = engine.step(state, None, [Command("navigate", destination="101",
                                                      confirm_first=True)])
    assert state.mode == "idle" and state.pending is not None
    assert said(events) == ["Room 101. Say yes or press Enter."]
    assert [e.kind for e in events].count("route") == 0
    state, events = engine.step(state, None, [Command("confirm")])
    assert state.mode == "navi" and state.pending is None
    assert [e.kind for e in events].count("route") == 1 and "Going to room 101." in said(events)


def test_no_or_escape_drops_the_pending_destination(demo_map):
    engine, state = started(demo_map)
    state, _ = engine.step(state, None, [Command("navigate", destination="101", confirm_first=True)])
    state, events = engine.step(state, None, [Command("cancel", source="voice")])
    assert state.pending is None and state.mode == "idle"
    assert said(events) == ["Not going there. Choose another destination."]
    state, events = engine.step(state, None, [Command("confirm")])
    assert state.mode == "idle" and "No destination chosen" in said(events)[0]


def test_every_answering_action_has_a_handler_and_walking_keys_have_none(demo_map):
    from isana.guidance.navigator import _HANDLERS

    assert Action.WHERE_AM_I in _HANDLERS and Action.VERBOSITY_DOWN in _HANDLERS
    engine, state = started(demo_map)
    state, events = engine.step(state, None, [Command("step_forward")])
    assert [e.kind for e in events] == ["command"]


def test_minus_asks_the_speech_sink_for_a_lower_verbosity_and_the_settings_follow(demo_map):
    engine, state = started(demo_map)
    _, events = engine.step(state, None, [Command("verbosity_down")])
    assert [e.body.level for e in events if isinstance(e.body, SetVerbosity)] == [0]
    assert engine.settings.verbosity == 0
    assert said(events) == ["Verbosity 0: terse."]
