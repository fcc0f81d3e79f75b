"""Issue 17, speech timing, through the real path: `isana sim` walks logged and read back."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from isana.cli import main
from isana.sim.metrics import timing_figures


def _walk(tmp_path: Path, to: str, keys: list[tuple[float, str]] | None = None) -> list[dict]:
    """``isana sim --from Lobby --to TO --headless --log L [--keys K]``, the log read back."""
    log = tmp_path / "walk.jsonl"
    argv = ["sim", "--from", "Lobby", "--to", to, "--headless", "--quiet", "--log", str(log),
            "--depth-size", "160x120", "--max-s", "120"]
    if keys:
        keys_path = tmp_path / "keys.jsonl"
        keys_path.write_text("".join(json.dumps({"t": t, "key": k}) + "\n" for t, k in keys))
        argv += ["--keys", str(keys_path)]
    assert main(argv) == 0
    return [json.loads(line) for line in log.read_text().splitlines()]


def _said(records: list[dict]) -> list[dict]:
    return [r for r in records if r["type"] == "announce"]


@pytest.mark.parametrize("to", ["room 105", "room 601"])
def test_the_first_direction_is_heard_within_1_5_s_and_is_never_replaced(tmp_path, to):
    records = _walk(tmp_path, to)
    figures = timing_figures(records)
    assert figures.first_direction_s and figures.worst_first_direction_s <= 1.5
    assert figures.late == (), "no reminder starts after its point (or on another floor)"
    first = next(r for r in _said(records) if "o'clock" in r["text"] or "straight ahead" in r["text"])
    assert first["end"] == "finished"
    assert first["start_t"] < next(r["start_t"] for r in _said(records)
                                   if r["text"].startswith(("Route to", "Your destination")))


def test_the_connector_instruction_is_heard_and_no_reminder_after_the_floor_change(tmp_path):
    records = _walk(tmp_path, "room 601")
    said = _said(records)
    conn = [r for r in said if r["text"] == "You are at the stairs. Go up to the sixth floor."]
    assert conn and conn[0]["end"] == "finished"
    ride_t = next(r["t"] for r in records if r["type"] == "pose" and r["level"] == 6)
    for r in said:
        if r["text"].startswith("In ") and r["start_t"] is not None:
            assert not (r["text"].endswith("the stairs.") and r["start_t"] >= ride_t)
    arrived_t = next(r["t"] for r in records if r["type"] == "arrived")
    assert not any(r["text"].startswith("In ") and r["start_t"] is not None and r["start_t"] >= arrived_t
                   for r in said), "no reminder of a point after arriving there"


def test_place_callouts_never_cut_anything(tmp_path):
    said = _said(_walk(tmp_path, "room 105", keys=[(2.0, "f"), (12.0, "w")]))
    for cut in (r for r in said if r["end"] == "interrupted"):
        successor = [r for r in said if r["start_t"] is not None and abs(r["start_t"] - cut["end_t"]) < 1e-6
                     and r is not cut]
        assert successor and all(r["priority"] != "location" for r in successor), (cut, successor)
    for r in said:
        if r["key"] in ("how_far", "where"):  # "passing room 104" no longer cuts an answer
            assert r["end"] == "finished", r


def test_answers_start_within_1_s_of_the_key(tmp_path):
    records = _walk(tmp_path, "room 105", keys=[(1.0, "w"), (4.0, "f"), (9.0, "a"), (12.0, "w")])
    figures = timing_figures(records)
    assert len(figures.answer_s) == 4
    assert figures.worst_answer_s <= 1.0, figures.answer_s
