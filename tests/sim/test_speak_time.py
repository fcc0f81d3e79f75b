"""Issue 17: direction words are worded when they are spoken. An instruction that waited in
the speech queue while the trainee turned is said for the heading the trainee has then,
through the real session (build_session, the runner's render hook, the route guide)."""

from __future__ import annotations

import re

from isana.session import SessionSpec, build_session


def _hour(text: str) -> int:
    m = re.search(r"(\d{1,2}) o'clock", text)
    assert m, text
    return int(m.group(1))


def test_an_instruction_said_after_a_turn_names_the_clock_hour_of_the_new_heading():
    session = build_session(
        SessionSpec(source="sim", from_place="Lobby", to_place="105", depth_size=(80, 60))
    )
    try:
        runner, walker, frames = session.runner, session.walker, session.frames()
        runner.step_frame(next(frames))  # the route starts: its first instruction is worded
        first = session.queue.speaking
        assert first is not None and "o'clock" in first.text, first
        hour = _hour(first.text)
        for _ in range(6):  # the trainee turns 90° to the right before it is said again
            walker.apply("right")
        runner.step_frame(next(frames))
        render = session.queue.render
        assert render is not None
        again = render(first)
        assert again is not None and again != first.text
        assert _hour(again) == (hour - 3 - 1) % 12 + 1, (first.text, again)
        for _ in range(6):  # turned back: the words of the first heading
            walker.apply("left")
        runner.step_frame(next(frames))
        assert render(first) == first.text
    finally:
        session.close()
