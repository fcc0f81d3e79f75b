"""Issue 16: obstacle alerts ignored Directions = left/right and always said "at 1 o'clock"."""

from __future__ import annotations

import math

import pytest

from isana.guidance.route_guide import GuideSettings
from isana.pipeline import Engine, EngineSettings
from isana.records import Say
from isana.types import Command


@pytest.fixture(scope="module")
def demo_map(repo_root):
    from isana.io.mapfile import load_map

    return load_map(repo_root / "maps" / "demo" / "building.json")


def _walk_past_a_box_on_the_right(demo_map, style: str) -> tuple[list[str], str]:
    """The lobby, facing west, a box 1.5 m ahead and 0.9 m to the right (about 30 degrees)."""
    from isana.io.sources.simulator import SimulatorSource
    from isana.sim.scene import scene_from_dict
    from isana.sim.walker import Walker

    walker = Walker(demo_map.level(1), 12.8, 2.5, math.pi)
    scene = scene_from_dict({"obstacles": [{"kind": "box", "at": [11.3, 3.4], "level": 1}]})
    source = SimulatorSource(demo_map, scene, walker)
    engine = Engine(demo_map, EngineSettings(guide=GuideSettings(direction_style=style)))
    state = engine.initial_state()
    said: list[str] = []
    for _ in range(10):
        state, events = engine.step(state, source.next_frame())
        said += [e.body.announcement.text for e in events if isinstance(e.body, Say)]
    state, events = engine.step(state, None, [Command("whats_around", stamp_ns=state.stamp_ns)])
    around = next(e.body.announcement.text for e in events if isinstance(e.body, Say))
    return said, around


def test_an_obstacle_alert_says_on_your_right_with_left_right_directions(demo_map):
    said, around = _walk_past_a_box_on_the_right(demo_map, "leftright")
    alerts = [t for t in said if t.startswith("Obstacle")]
    assert alerts, said
    assert "on your right" in alerts[0] and "o'clock" not in alerts[0], alerts
    assert "Obstacle on your right" in around, around


def test_with_clock_directions_the_same_alert_names_the_hour(demo_map):
    said, around = _walk_past_a_box_on_the_right(demo_map, "clock")
    alerts = [t for t in said if t.startswith("Obstacle")]
    assert alerts and "at 1 o'clock" in alerts[0], said
    assert "Obstacle at 1 o'clock" in around, around
