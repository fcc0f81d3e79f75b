"""The facts the screens show, as plain sentences (pure: from the engine's state)."""

from __future__ import annotations

import math
from typing import Any

from isana.geometry import map_to_user
from isana.pipeline import Engine, EngineState

__all__ = ["distance_words", "main_facts", "obstacle_facts"]

VERBOSITY_NAMES = ("terse", "normal", "chatty")


def distance_words(engine: Engine, distance_m: float) -> str:
    """A distance in the user's units (steps or feet)."""
    return engine.distance_words(distance_m)


def obstacle_facts(engine: Engine, state: EngineState, limit: int = 3) -> list[str]:
    """The nearest obstacles ahead as "Obstacle at 12 o'clock, 4 steps" lines (near edge)."""
    return [engine.obstacle_text(obs, max(0.0, obs.z_m - obs.length_m / 2)).rstrip(".")
            for obs in sorted(state.obstacles, key=lambda o: o.range_m)[:limit]]


def main_facts(engine: Engine, state: EngineState, *, title: str, speech: str, listening: bool,
               last_said: str | None, place_text: str | None, hands_free: bool = False) -> list[str]:
    """Every fact of the trainer's main screen, one a line, most stable first.

    The heading is a compass point only, so the line changes only when that point does (a
    hand-held camera in the field console turns all the time).
    """
    mode = "Navi-aid" if state.mode == "navi" else "Idle"
    facts = [title]
    if state.mode == "navi" and state.destination is not None:
        facts.append(f"Mode: {mode}, going to {engine.spoken_name(state.destination)}")
    else:
        facts.append(f"Mode: {mode}")
    if place_text:
        facts.append(f"Where: {place_text}")
    pose = state.pose
    if pose is not None:
        # the compass word only: map yaw counts degrees counter-clockwise from east, which no
        # listener expects; a compass point is what a trainee can use
        heading = round(math.degrees(pose.yaw_rad)) % 360
        facts.append(f"Level {pose.level}, facing {compass_words(heading)}")
    if state.mode == "navi" and state.route is not None:
        guide: Any = engine.guide
        route = state.route
        facts.append(f"Route: {distance_words(engine, route.length_m)}, {route.turns} turns, "
                     f"{len(route.waypoints)} waypoints")
        nxt = guide.next_waypoint if guide is not None else None
        if nxt is not None and pose is not None:
            x_r, z_f = map_to_user(pose, nxt.x_m, nxt.y_m)
            dist = math.hypot(x_r, z_f)
            if nxt.level != pose.level:
                facts.append(f"Next: take the connector to level {nxt.level}")
            else:
                facts.append(f"Next waypoint: {engine.wording.direction(math.atan2(x_r, z_f))}, "
                             f"{distance_words(engine, dist)}")
        if state.haptic is not None:
            facts.append(f"Cane: {state.haptic.as_text()}")
        obstacles = obstacle_facts(engine, state)
        facts.extend(obstacles or ["Obstacles: none ahead"])
    else:
        pages = engine.pages
        facts.append(f"Destinations, page {state.page + 1} of {pages}"
                     + (" (0 for next page)" if pages > 1 else "") + ":")
        for number, place in engine.destination_page(state.page):
            chosen = " (chosen, Enter to go)" if state.selection == number else ""
            facts.append(f"{number}. {engine.spoken_name(place)}, level {place.level}{chosen}")
        obstacles = obstacle_facts(engine, state, limit=1)
        facts.extend(obstacles)
    verbosity = VERBOSITY_NAMES[min(max(engine.settings.verbosity, 0), 2)]
    voice = "; listening" if listening else ""
    voice += "; hands-free: say ISANA, then a command" if hands_free else ""
    facts.append(f"Speech: {speech}; verbosity {verbosity}{voice}")
    facts.append(f"Said: {last_said}" if last_said else "Said: nothing yet")
    return facts


#: the 16 compass points, counter-clockwise from east (every other one is the 8-point rose)
_COMPASS_16 = ("east", "east-north-east", "north-east", "north-north-east", "north",
               "north-north-west", "north-west", "west-north-west", "west", "west-south-west",
               "south-west", "south-south-west", "south", "south-south-east", "south-east",
               "east-south-east")


def compass_words(deg: float, points: int = 8) -> str:
    """The compass point nearest ``deg`` (map yaw, counter-clockwise from east): "north-west";
    ``points=16`` adds the half-winds ("west-north-west") so a 15-degree turn is heard."""
    step = 16 // points
    return _COMPASS_16[round(deg / (22.5 * step)) % points * step]
