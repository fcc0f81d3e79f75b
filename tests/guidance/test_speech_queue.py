"""The speech queue's rules, one example each, on the silent voice's simulated clock."""

from __future__ import annotations

import pytest

from isana.guidance.speech_queue import (
    END_STATES,
    QueueSettings,
    SpeechQueue,
    UtteranceRecord,
    estimate_duration_s,
)
from isana.hmi.tts import SilentSpeech
from isana.types import Announcement, Priority

G, L, INFO, W, C = Priority.GUIDANCE, Priority.LOCATION, Priority.INFO, Priority.WARNING, Priority.CRITICAL


def ann(text: str, priority: Priority = G, key: str | None = None,
        ttl_s: float | None = None) -> Announcement:
    return Announcement(text=text, priority=priority, key=key, ttl_s=ttl_s)


def by_text(records: list[UtteranceRecord]) -> dict[str, UtteranceRecord]:
    return {r.text: r for r in records}


class PollingVoice:
    """A voice without a duration model: the test says when it stops speaking."""

    def __init__(self) -> None:
        self.said: list[str] = []
        self.stops = 0
        self.speaking = False

    def say(self, text: str) -> None:
        self.said.append(text)
        self.speaking = True

    def stop(self) -> None:
        self.stops += 1
        self.speaking = False

    def is_speaking(self) -> bool:
        return self.speaking


def test_silent_duration_is_point_four_seconds_plus_sixty_over_170_per_word() -> None:
    assert estimate_duration_s("one two three") == pytest.approx(0.4 + 3 * 60 / 170)
    assert estimate_duration_s("  spaced\tout\nwords  ") == pytest.approx(0.4 + 3 * 60 / 170)
    assert SilentSpeech().duration_s("stop") == pytest.approx(0.4 + 60 / 170)


def test_an_utterance_finishes_after_its_simulated_duration() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("turn left now"), 1.0)
    assert q.advance(1.5) == []
    (rec,) = q.advance(10.0)
    assert (rec.end, rec.start_t, rec.end_t) == ("finished", 1.0, pytest.approx(1.0 + 0.4 + 3 * 60 / 170))


def test_a_strictly_higher_priority_interrupts_and_the_cut_utterance_is_not_resumed() -> None:
    voice = SilentSpeech()
    q = SpeechQueue(voice)
    q.offer(ann("walk ten steps to the door", G), 0.0)
    q.offer(ann("stop", C), 1.0)
    recs = by_text(q.drain(1.0))
    assert recs["walk ten steps to the door"].end == "interrupted"
    assert recs["walk ten steps to the door"].end_t == 1.0
    assert recs["stop"].start_t == 1.0 and recs["stop"].end == "finished"
    assert voice.said == ["walk ten steps to the door", "stop"]
    assert voice.stops == 1


def test_equal_priority_waits_first_in_first_out() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("a b c d e f g h", W), 0.0)
    q.offer(ann("second", W), 0.1)
    q.offer(ann("third", W), 0.2)
    recs = q.drain(0.2)
    in_order = [r.text for r in sorted(recs, key=lambda r: r.start_t or 0)]
    assert in_order == ["a b c d e f g h", "second", "third"]
    assert all(r.end == "finished" for r in recs)


def test_a_queued_message_is_replaced_by_a_newer_one_with_the_same_key() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("a long guidance sentence that takes a while", G), 0.0)
    q.offer(ann("ten steps", L, key="dist"), 0.1)
    q.offer(ann("eight steps", L, key="dist"), 0.2)
    recs = by_text(q.drain(0.2))
    assert recs["ten steps"].end == "replaced"
    assert recs["ten steps"].start_t is None and recs["ten steps"].end_t is None
    assert recs["ten steps"].closed_t == 0.2
    assert recs["eight steps"].end == "finished"


def test_a_lower_priority_never_replaces_a_higher_one_with_the_same_key() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("first critical message here", C), 0.0)
    q.offer(ann("obstacle close", C, key="obst"), 0.1)
    q.offer(ann("obstacle far", INFO, key="obst"), 0.2)
    recs = by_text(q.drain(0.2))
    assert recs["obstacle close"].end == "finished"
    assert recs["obstacle far"].end == "finished"


def test_the_utterance_in_progress_is_not_replaced_by_its_key() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("ten steps to the door", G, key="dist"), 0.0)
    q.offer(ann("eight steps", G, key="dist"), 0.5)
    recs = by_text(q.drain(0.5))
    assert recs["ten steps to the door"].end == "finished"
    assert recs["eight steps"].start_t == pytest.approx(recs["ten steps to the door"].end_t)


def test_a_message_whose_ttl_passed_when_it_would_start_expires() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("one two three four five six seven", G), 0.0)  # 2.87 s
    q.offer(ann("battery low", INFO, ttl_s=1.0), 0.5)
    q.offer(ann("you are in the lobby", INFO, ttl_s=5.0), 0.5)
    recs = by_text(q.drain(0.5))
    assert recs["battery low"].end == "expired"
    assert recs["battery low"].closed_t == pytest.approx(0.4 + 7 * 60 / 170)
    assert recs["you are in the lobby"].end == "finished"


def test_a_ttl_is_not_checked_while_the_message_is_being_spoken() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("a fairly long sentence of nine words in all", INFO, ttl_s=0.1), 0.0)
    (rec,) = q.drain(0.0)
    assert rec.end == "finished"


def test_verbosity_zero_drops_location_and_info_but_never_warnings() -> None:
    q = SpeechQueue(SilentSpeech(), QueueSettings(verbosity=0))
    q.offer(ann("you are in the lobby", L), 0.0)
    q.offer(ann("obstacle ahead", W), 0.0)
    q.offer(ann("status ok", INFO), 0.0)
    q.offer(ann("status on request", INFO), 0.0, requested=True)
    recs = by_text(q.drain(0.0))
    assert recs["you are in the lobby"].end == "dropped"
    assert recs["you are in the lobby"].reason == "verbosity 0 < 1"
    assert recs["status ok"].end == "dropped"
    assert recs["obstacle ahead"].end == "finished"
    assert recs["status on request"].end == "finished"


def test_chatty_only_messages_need_verbosity_two() -> None:
    q = SpeechQueue(SilentSpeech(), QueueSettings(verbosity=1))
    q.offer(ann("passing a door on your left", L), 0.0, min_verbosity=2)
    q.set_verbosity(5)  # clamped to 2
    assert q.settings.verbosity == 2
    q.offer(ann("passing a second door", L), 10.0, min_verbosity=2)
    recs = by_text(q.drain(10.0))
    assert recs["passing a door on your left"].end == "dropped"
    assert recs["passing a second door"].end == "finished"


def test_a_rate_limit_drops_a_key_repeated_too_soon_and_glob_patterns_match() -> None:
    q = SpeechQueue(SilentSpeech(), QueueSettings(rate_limits_s={"dist:*": 5.0}))
    q.offer(ann("ten steps", G, key="dist:wp1"), 0.0)
    q.offer(ann("nine steps", G, key="dist:wp1"), 3.0)
    q.offer(ann("seven steps", G, key="dist:wp1"), 5.0)
    q.offer(ann("other waypoint", G, key="dist:wp2"), 5.0)
    q.offer(ann("unlimited key", G, key="place"), 5.0)
    recs = by_text(q.drain(5.0))
    assert recs["nine steps"].end == "dropped"
    assert "rate limit 5 s" in recs["nine steps"].reason
    assert recs["seven steps"].end == "finished"
    assert recs["other waypoint"].end == "finished"
    assert recs["unlimited key"].end == "finished"


def test_repeat_speaks_the_last_guidance_again_and_only_when_asked() -> None:
    voice = SilentSpeech()
    q = SpeechQueue(voice)
    assert q.repeat_last_guidance(0.0) is None
    q.offer(ann("turn left at the door", G), 0.0)
    q.offer(ann("you are in the lobby", L), 5.0)
    seq = q.repeat_last_guidance(10.0)
    recs = q.drain(10.0)
    assert seq is not None
    assert voice.said == ["turn left at the door", "you are in the lobby", "turn left at the door"]
    again = next(r for r in recs if r.seq == seq)
    assert again.requested and again.end == "finished"


def test_withdraw_drops_queued_messages_whose_subject_is_gone() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("a long sentence keeps the voice busy for a while", C), 0.0)
    q.offer(ann("person on your right", W, key="obst:7"), 0.1)
    assert q.withdraw("obst:7", 0.2) == 1
    recs = by_text(q.drain(0.2))
    assert recs["person on your right"].end == "dropped"
    assert recs["person on your right"].reason == "no longer true"


def test_flush_cuts_the_current_utterance_and_drops_the_rest() -> None:
    voice = SilentSpeech()
    q = SpeechQueue(voice)
    q.offer(ann("one two three four five", G), 0.0)
    q.offer(ann("queued", INFO), 0.5)
    recs = by_text(q.flush(1.0))
    assert recs["one two three four five"].end == "interrupted"
    assert recs["one two three four five"].end_t == 1.0
    assert recs["queued"].end == "dropped"
    assert q.idle and voice.stops == 1


def test_a_polling_voice_ends_an_utterance_when_it_stops_speaking() -> None:
    voice = PollingVoice()
    q = SpeechQueue(voice)
    q.offer(ann("turn right", G), 0.0)
    q.offer(ann("then left", G), 0.1)
    assert q.advance(0.5) == []
    voice.speaking = False
    (rec,) = q.advance(0.7)
    assert (rec.text, rec.end, rec.end_t) == ("turn right", "finished", 0.7)
    assert voice.said == ["turn right", "then left"]
    with pytest.raises(RuntimeError, match="drain needs a voice that reports durations"):
        q.drain(1.0)


def test_time_going_backwards_and_bad_settings_are_refused() -> None:
    q = SpeechQueue(SilentSpeech())
    q.advance(2.0)
    with pytest.raises(ValueError, match="time went backwards"):
        q.advance(1.0)
    with pytest.raises(ValueError, match="ttl_s must be seconds >= 0"):
        q.offer(ann("x", ttl_s=-1.0), 3.0)
    with pytest.raises(ValueError, match="verbosity must be 0, 1 or 2"):
        QueueSettings(verbosity=3)
    with pytest.raises(ValueError, match="rate limit for key 'k'"):
        QueueSettings(rate_limits_s={"k": -1.0})


def test_records_serialise_as_the_contract_line() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("hello", INFO, key="greet"), 0.25)
    (rec,) = q.drain(0.25)
    line = rec.as_json()
    assert list(line)[:6] == ["text", "priority", "queued_t", "start_t", "end_t", "end"]
    assert line["priority"] == "info" and line["end"] in END_STATES


def test_a_message_is_never_started_only_to_be_cut_at_the_same_instant() -> None:
    voice = SilentSpeech()
    q = SpeechQueue(voice)
    q.offer(ann("one", G), 0.0)
    q.offer(ann("waiting info", INFO), 0.1)
    end_s = estimate_duration_s("one")
    q.offer(ann("stop", C), end_s)  # offered exactly when "one" ends
    recs = by_text(q.drain(end_s))
    assert recs["one"].end == "finished"
    assert recs["stop"].start_t == end_s
    assert recs["waiting info"].end == "finished"
    assert recs["waiting info"].start_t == pytest.approx(recs["stop"].end_t)
    assert voice.said == ["one", "stop", "waiting info"] and voice.stops == 0


def test_a_polled_voice_that_fell_silent_yields_to_an_offer_at_that_moment() -> None:
    voice = PollingVoice()
    q = SpeechQueue(voice)
    q.offer(ann("turn right", G), 0.0)
    q.offer(ann("you are in the lobby", L), 0.1)
    voice.speaking = False
    q.offer(ann("obstacle ahead", W), 2.0)
    assert voice.said == ["turn right", "obstacle ahead"] and voice.stops == 0


def test_speaking_is_the_same_object_while_one_utterance_lasts() -> None:
    q = SpeechQueue(SilentSpeech())
    first = ann("walk on for a while", G)
    q.offer(first, 0.0)
    assert q.speaking is first
    q.advance(0.5)
    assert q.speaking is first
    q.repeat_last_guidance(0.6)  # asked for: it cuts the utterance and says it again at once
    q.advance(1.0)
    assert q.speaking is not first and q.speaking.text == first.text  # the repeat is a new one
    q.advance(10.0)
    assert q.speaking is None and q.idle


def test_log_fields_carry_what_the_announce_record_needs() -> None:
    q = SpeechQueue(SilentSpeech())
    q.offer(ann("you are in the lobby", L, key="place"), 1.0)
    (rec,) = q.drain(1.0)
    fields = rec.log_fields()
    assert fields["text"] == "you are in the lobby" and fields["priority"] == "location"
    assert fields["end"] == "finished" and fields["key"] == "place"
    assert fields["start_t"] == 1.0 and fields["end_t"] == pytest.approx(rec.closed_t)
