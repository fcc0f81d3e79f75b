"""Issue 17, screen lines: the heading is a compass word (never counter-clockwise degrees), the
Next waypoint line follows the Directions setting, and setting values are said as words."""

from __future__ import annotations

import math
from dataclasses import replace

from isana.guidance.route_guide import GuideSettings
from isana.pipeline import EngineSettings
from isana.session import SessionSpec, build_session
from isana.types import Action, Command
from isana_tui.facts import main_facts
from isana_tui.preferences import value_words


def _facts_after_route(direction_style: str) -> list[str]:
    settings = EngineSettings(guide=GuideSettings(direction_style=direction_style))  # type: ignore[arg-type]
    session = build_session(SessionSpec(source="sim", from_place="Lobby", depth_size=(160, 120),
                                        settings=settings, log_path=None))
    try:
        engine = session.engine
        frame = next(session.frames())
        state, _ = engine.step(session.runner.state, frame, [Command(Action.NAVIGATE, destination="105")])
        # facing north: the map's yaw of 90 degrees (counter-clockwise from east)
        state = replace(state, pose=replace(state.pose, yaw_rad=math.pi / 2))
        return main_facts(engine, state, title="t", speech="silent", listening=False,
                          last_said=None, place_text=None)
    finally:
        session.close()


def test_the_heading_line_says_a_compass_word_and_no_counter_clockwise_degrees():
    facts = _facts_after_route("clock")
    heading = next(line for line in facts if "facing" in line)
    assert heading.endswith("facing north"), heading
    assert "degrees" not in heading


def test_the_next_waypoint_line_follows_the_directions_setting():
    clock = next(line for line in _facts_after_route("clock") if line.startswith("Next waypoint"))
    sides = next(line for line in _facts_after_route("leftright") if line.startswith("Next waypoint"))
    assert "o'clock" in clock or "straight ahead" in clock, clock
    assert "o'clock" not in sides, sides


def test_setting_values_are_words():
    assert value_words("leftright") == "left or right"
    assert value_words("feet") == "feet"
