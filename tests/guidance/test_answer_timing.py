"""Issue 17: the trainee's own question is answered within 1.0 s of the key, and direction
words are worded when they are spoken (the queue's ``render`` hook), on the silent voice."""

from __future__ import annotations

import pytest

from isana.guidance.speech_policy import ANSWER_WAIT_S
from isana.guidance.speech_queue import SpeechQueue
from isana.hmi.tts import SilentSpeech
from isana.types import Announcement, Priority

G, INFO, W, C = Priority.GUIDANCE, Priority.INFO, Priority.WARNING, Priority.CRITICAL

NEW_ROUTE = Announcement("You are off the route. New route.", W, key="route")
HOW_FAR = Announcement("Room 105 is 20 steps away. Next waypoint in 3 steps, 2 o'clock.", INFO, key="how_far")


def records(q: SpeechQueue, t: float) -> dict[str, list]:
    out: dict[str, list] = {}
    for r in sorted(q.drain(t), key=lambda r: r.seq):
        out.setdefault(r.text, []).append(r)
    return out


def test_an_answer_cuts_a_warning_that_would_hold_it_past_a_second_and_the_warning_is_said_again():
    q = SpeechQueue(SilentSpeech())
    q.offer(NEW_ROUTE, 10.0)  # 2.5 s long
    q.offer(HOW_FAR, 10.5)  # the "f" key, 2 s before the warning would end
    recs = records(q, 11.0)
    answer = recs[HOW_FAR.text][0]
    assert answer.start_t == pytest.approx(10.5) and answer.end == "finished"
    first, again = recs[NEW_ROUTE.text]
    assert first.end == "interrupted" and again.end == "finished"
    assert again.start_t == pytest.approx(answer.end_t), "the warning is heard whole right after"


def test_an_answer_lets_a_warning_about_to_end_finish_and_starts_right_after_it():
    q = SpeechQueue(SilentSpeech())
    q.offer(NEW_ROUTE, 10.0)
    end_s = 10.0 + SilentSpeech().duration_s(NEW_ROUTE.text)
    q.offer(HOW_FAR, end_s - ANSWER_WAIT_S + 0.2)
    recs = records(q, end_s)
    assert [r.end for r in recs[NEW_ROUTE.text]] == ["finished"]
    assert recs[HOW_FAR.text][0].start_t == pytest.approx(end_s)


def test_an_answer_starts_before_waiting_warnings_but_a_critical_stop_is_never_cut_or_passed():
    q = SpeechQueue(SilentSpeech())
    stop = Announcement("Stop. Obstacle 1 step ahead.", C, key="obstacle")
    q.offer(stop, 0.0)
    q.offer(NEW_ROUTE, 0.1)
    q.offer(HOW_FAR, 0.2)
    recs = records(q, 1.0)
    assert recs[stop.text][0].end == "finished"
    assert recs[HOW_FAR.text][0].start_t == pytest.approx(recs[stop.text][0].end_t)
    assert recs[NEW_ROUTE.text][0].start_t == pytest.approx(recs[HOW_FAR.text][0].end_t)
    # and a warning offered while the answer is said waits for it
    q = SpeechQueue(SilentSpeech())
    q.offer(HOW_FAR, 0.0)
    q.offer(NEW_ROUTE, 0.5)
    recs = records(q, 1.0)
    assert recs[HOW_FAR.text][0].end == "finished"


def test_the_render_hook_words_a_message_when_it_starts_or_drops_it():
    heading = {"now": "2 o'clock"}
    turn = Announcement("Turn to 2 o'clock, then walk 3 steps.", G, key="guidance", kind="action")
    stale = Announcement("Turn to 9 o'clock, then walk 1 step.", G, key="old", kind="action")

    def render(a: Announcement) -> str | None:
        if a is stale:
            return None
        if a is turn:
            return f"Turn to {heading['now']}, then walk 3 steps."
        return a.text

    voice = SilentSpeech()
    q = SpeechQueue(voice, render=render)
    q.offer(NEW_ROUTE, 0.0)
    q.offer(turn, 0.1)
    q.offer(stale, 0.1)
    heading["now"] = "12 o'clock"  # the user turned while the warning was said
    done = sorted(q.drain(1.0), key=lambda r: r.seq)
    said = [r.text for r in done if r.start_t is not None]
    assert said == [NEW_ROUTE.text, "Turn to 12 o'clock, then walk 3 steps."]
    assert voice.said == said
    assert done[2].end == "dropped" and done[2].reason == "no longer true when due"


def test_the_word_for_a_blocked_step_cuts_a_long_answer_which_is_said_again_once():
    q = SpeechQueue(SilentSpeech())
    around = Announcement(
        "Within 7 steps: the door of the Lobby, 2 steps at 6 o'clock; the door of "
        "room 117, 2 steps at 1 o'clock. No obstacles ahead.",
        INFO,
        key="around",
    )
    wall = Announcement(
        "Wall. Turn to 2 o'clock, then walk 6 steps.",
        G,
        key="blocked",
        ttl_s=3.0,
        kind="confirm",
        requested=True,
    )
    q.offer(around, 11.0)
    q.offer(wall, 12.4)  # the trainee walked on while listening and met the wall
    q.offer(wall, 14.0)  # and again, pressing into it: the repeated answer is not cut again
    recs = records(q, 15.0)
    first, again = recs[around.text]
    assert first.end == "interrupted" and again.end == "finished"
    walls = recs[wall.text]
    assert walls[0].start_t == pytest.approx(12.4), "the blocked step is said at once"
    assert walls[1].start_t == pytest.approx(walls[0].end_t), "the newest way on, while pressing"
    assert again.start_t == pytest.approx(walls[1].end_t), "then the answer, whole"


def test_a_blocked_step_waits_for_an_answer_that_ends_within_a_second():
    q = SpeechQueue(SilentSpeech())
    wall = Announcement("Wall.", G, key="blocked", ttl_s=3.0, kind="confirm", requested=True)
    q.offer(HOW_FAR, 0.0)
    end_s = SilentSpeech().duration_s(HOW_FAR.text)
    q.offer(wall, end_s - 0.5)
    recs = records(q, end_s)
    assert [r.end for r in recs[HOW_FAR.text]] == ["finished"]
    assert recs[wall.text][0].start_t == pytest.approx(end_s)


def test_an_answer_cut_by_a_critical_stop_is_said_again_after_it():
    q = SpeechQueue(SilentSpeech())
    stop = Announcement("Stop. Obstacle 1 step ahead.", C, key="obstacle")
    q.offer(HOW_FAR, 0.0)
    q.offer(stop, 0.5)
    recs = records(q, 1.0)
    first, again = recs[HOW_FAR.text]
    assert first.end == "interrupted" and again.end == "finished"
    assert again.start_t == pytest.approx(recs[stop.text][0].end_t)


def test_a_newer_question_replaces_the_waiting_answer_to_an_older_one():
    """w, then f while a critical stop is said: when the stop ends the newest question is
    answered at once, as a newer question cuts an older answer being said."""
    q = SpeechQueue(SilentSpeech())
    where = Announcement("You are in the Corridor, on level 6, near the door of room 603.", INFO, key="where")
    stop = Announcement("Stop. Obstacle 1 step ahead.", C, key="obstacle")
    q.offer(stop, 0.0)
    q.offer(where, 0.5)
    q.offer(HOW_FAR, 1.5)
    recs = records(q, 2.0)
    assert recs[where.text][0].end == "replaced" and recs[where.text][0].start_t is None
    assert recs[HOW_FAR.text][0].start_t == pytest.approx(recs[stop.text][0].end_t)
    help_keys = Announcement("Keys: w where am I, f how far.", INFO, key="help")
    help_voice = Announcement("Or say: take me to room 105.", INFO, key="help_voice")
    q = SpeechQueue(SilentSpeech())
    q.offer(help_keys, 0.0)
    q.offer(help_voice, 0.0)  # one answer in two parts, offered together: both are said
    assert [r.end for r in sorted(q.drain(1.0), key=lambda r: r.seq)] == ["finished", "finished"]
