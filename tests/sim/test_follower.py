"""The words-only follower (issue 17): a trainee who hears only completed utterances."""

from __future__ import annotations

import pytest

from isana.pipeline import Engine, EngineSettings
from isana.session import load_map_or_demo
from isana.sim.follower import Heard, parse_words
from isana.sim.words_walk import run_words_walk


def test_the_contract_s_guidance_words_are_understood():
    assert parse_words("Turn to 7 o'clock, then walk 7 steps.") == Heard(turn_deg=-150.0, steps=7)
    assert parse_words("Turn to 2 o'clock, then walk 1 step.") == Heard(turn_deg=60.0, steps=1)
    assert parse_words("Continue straight ahead for 4 steps.") == Heard(turn_deg=0.0, steps=4)
    assert parse_words("You are at the stairs. Go up to the sixth floor.") == Heard(ride="up")
    assert parse_words("You have arrived at room 601.") == Heard(arrived=True)
    for words in ("In 3 steps, turn to 3 o'clock.", "passing room 104", "Going to room 105.",
                  "Route to room 105: 6 waypoints, 3 turns, about 45 steps."):
        assert parse_words(words) is None, words


def _destinations() -> list[str]:
    smap, _ = load_map_or_demo(None)
    engine = Engine(smap, EngineSettings())
    names = [p.name for page in range(engine.pages) for _, p in engine.destination_page(page)]
    return sorted({n for n in names if n != "Lobby"})


def _check(to: str) -> None:
    walk = run_words_walk("Lobby", to, max_s=300.0)
    assert walk.arrived, (to, walk.heard[-6:])
    assert walk.longest_blocked_silence_s <= 3.0, to
    assert walk.first_direction_s is not None and walk.first_direction_s <= 1.5
    assert walk.late_utterances == []


@pytest.mark.parametrize("to", ["105", "601", "Water fountain"])
def test_the_words_alone_lead_to_a_few_destinations_on_both_floors(to):
    _check(to)


@pytest.mark.slow
@pytest.mark.parametrize("to", _destinations())
def test_the_words_alone_lead_to_every_destination_of_the_demo_building(to):
    _check(to)
