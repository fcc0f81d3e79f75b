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
                  "Route to room 105: 6 waypoints, 3 turns, about 45 steps.",
                  "Within 7 steps: the door to the Corridor, 1 step at 8 o'clock. No obstacles ahead."):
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


def test_questions_on_the_way_are_answered_within_a_second_and_the_walk_still_arrives(tmp_path, capsys):
    """Issue 17 through the real path: the words-only walk with "w", "f", "a" pressed on the
    way (the issue's 9 s and 10 s, and every 30 s), its log read back (isana review, and the
    log's timing figures): every answer starts within 1.0 s of its key unless a critical
    "Stop." was being said, which nothing cuts."""
    import json

    from isana.cli import main
    from isana.guidance.cane import command_for_key
    from isana.runner import TimedCommand
    from isana.sim.metrics import timing_figures

    keys = [TimedCommand(base + dt, command_for_key(k))
            for base in (0.0, 30.0, 60.0) for dt, k in ((9.0, "w"), (10.0, "f"), (11.0, "a"))]
    log = tmp_path / "walk.jsonl"
    walk = run_words_walk("Lobby", "105", max_s=300.0, log_path=str(log), keys=keys)
    assert walk.arrived, walk.heard[-6:]
    capsys.readouterr()
    assert main(["review", str(log), "--json"]) == 0
    review = json.loads(capsys.readouterr().out)
    assert review["arrived"] is True and review["help_requests"] == 9
    records = [json.loads(line) for line in log.read_text().splitlines()]
    figures = timing_figures(records)
    # every key is answered, or its answer gave way to the trainee's next question unheard
    assert len(figures.answer_s) + len(figures.superseded) == 9 and len(figures.answer_s) >= 3
    critical = [(r["start_t"], r["end_t"]) for r in records
                if r["type"] == "announce" and r["priority"] == "critical" and r["start_t"] is not None]
    for action, t0, delay in figures.answer_s:
        assert delay is not None, (action, t0)
        behind_stop = any(s <= t0 + 1e-9 < e and t0 + delay <= e + 1e-6 for s, e in critical)
        assert delay <= 1.0 or behind_stop, (action, t0, delay)


def test_isana_sim_walker_words_reaches_room_607_around_the_chair_and_says_so(tmp_path, capsys):
    """The command instructors run (issue 17): the words-only walk to 607, past the demo scene's
    chair by the doorway, arrives; its figures line and the log read back by isana review."""
    import json
    import re

    from isana.cli import main

    log = tmp_path / "607.jsonl"
    assert main(["sim", "--from", "Lobby", "--to", "room 607", "--headless", "--walker", "words",
                 "--quiet", "--log", str(log), "--depth-size", "80x60", "--max-s", "300"]) == 0
    line = capsys.readouterr().err.strip().splitlines()[-1]
    m = re.search(r"arrived after [\d.]+ s .*first direction at ([\d.]+) s, (\d+) utterances after "
                  r"their point, longest blocked without a word ([\d.]+) s", line)
    assert m, line
    assert float(m.group(1)) <= 1.5 and m.group(2) == "0" and float(m.group(3)) <= 3.0
    assert main(["review", str(log), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["arrived"] is True
