"""Issue 17, settings: verbosity filters unsolicited talk only; units and directions reach every
sentence that says a distance or a direction. Through plain mode lines and session logs."""

from __future__ import annotations

import argparse
import io
import json

from isana.guidance.route_guide import GuideSettings
from isana.pipeline import EngineSettings
from isana.runner import TimedCommand
from isana.session import SessionSpec, run_walk
from isana.sim.metrics import timing_figures
from isana.types import Action, Command
from isana_tui.plain import PlainConsole


def test_terse_verbosity_still_answers_every_question_in_plain_mode(tmp_path):
    out = io.StringIO()
    args = argparse.Namespace(map=None, from_place="Lobby", to_place=None, obstacles=None,
                              speech=None, no_speech=True, log=None, no_log=True, source="sim",
                              review=None)
    console = PlainConsole(args, stdin=io.StringIO(""), stdout=out)
    try:
        for line in ("-", "-", "w", "a", "take me to room 105", "f", "h"):
            console.handle(line)
    finally:
        console.session.close()
    text = out.getvalue()
    assert "You are in the Lobby" in text  # w
    assert "Within" in text or "Nothing" in text or "obstacle" in text.lower()  # a
    assert "Next waypoint in" in text  # f
    assert "Plain mode inputs:" in text  # help: the plain mode's own inputs, said through the navigator
    assert "I did not understand" not in text


def _log_of(tmp_path, guide: GuideSettings, keys: list[tuple[float, Action]]) -> list[dict]:
    log = tmp_path / "walk.jsonl"
    spec = SessionSpec(source="sim", from_place="Lobby", to_place="room 105", log_path=log,
                       follow_route=True, depth_size=(160, 120),
                       settings=EngineSettings(guide=guide),
                       keys=tuple(TimedCommand(t, Command(a)) for t, a in keys))
    run_walk(spec, max_s=20.0)
    return [json.loads(line) for line in log.read_text().splitlines()]


def test_feet_and_left_right_reach_where_am_i_and_how_far(tmp_path):
    records = _log_of(tmp_path, GuideSettings(units="feet", direction_style="leftright"),
                      [(3.0, Action.WHERE_AM_I), (9.0, Action.HOW_FAR)])
    said = {r["key"]: r["text"] for r in records if r["type"] == "announce" and r["start_t"] is not None}
    assert "o'clock" not in said["where"] and "step" not in said["where"], said["where"]
    assert "feet" in said["how_far"] or "foot" in said["how_far"], said["how_far"]
    assert "o'clock" not in said["how_far"] and "step" not in said["how_far"], said["how_far"]
    figures = timing_figures(records)
    assert figures.worst_answer_s is not None and figures.worst_answer_s <= 1.0
