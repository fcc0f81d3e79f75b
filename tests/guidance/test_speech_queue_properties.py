"""The queue's rules as properties over random scripts (hypothesis), on the simulated clock."""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isana.guidance.speech_queue import END_STATES, QueueSettings, SpeechQueue, UtteranceRecord
from isana.hmi.tts import SilentSpeech
from isana.types import Announcement, Priority

#: the machine is shared: slow example generation is not a failure
PROPERTY = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}

offers = st.lists(
    st.tuples(
        st.floats(min_value=0.0, max_value=3.0, allow_nan=False),  # gap since the previous offer
        st.sampled_from(list(Priority)),
        st.sampled_from([None, None, "dist", "place", "obst"]),  # key
        st.sampled_from([None, None, 0.0, 0.5, 2.0]),  # ttl_s
        st.integers(min_value=1, max_value=9),  # words
    ),
    min_size=1,
    max_size=25,
)


def run_script(script, queue_settings: QueueSettings | None = None, *, with_queue: bool = False):
    voice = SilentSpeech()
    queue = SpeechQueue(voice, queue_settings or QueueSettings(verbosity=None))
    t = 0.0
    offered: list[Announcement] = []
    for i, (gap, priority, key, ttl, words) in enumerate(script):
        t += gap
        a = Announcement(" ".join([f"m{i}"] + ["word"] * (words - 1)), priority, key, ttl)
        offered.append(a)
        queue.offer(a, t)
    records = queue.drain(t)
    if with_queue:
        return voice, offered, sorted(records, key=lambda r: r.seq), queue
    return voice, offered, sorted(records, key=lambda r: r.seq)


def spoken(records: list[UtteranceRecord]) -> list[UtteranceRecord]:
    return sorted((r for r in records if r.start_t is not None), key=lambda r: (r.start_t, r.seq))


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_every_offer_ends_in_exactly_one_recorded_state(script) -> None:
    _, offered, records = run_script(script)
    assert [r.seq for r in records] == list(range(len(offered)))
    for rec, a in zip(records, offered):
        assert rec.end in END_STATES
        assert rec.text == a.text
        assert rec.end != "dropped"  # no verbosity or rate limit asked for
        if rec.start_t is None:
            assert rec.end in ("replaced", "expired") and rec.end_t is None
        else:
            assert rec.end in ("finished", "interrupted")
            assert rec.queued_t <= rec.start_t <= rec.end_t


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_nothing_is_spoken_twice_and_one_thing_at_a_time(script) -> None:
    voice, _, records, queue = run_script(script, with_queue=True)
    talk = spoken(records)
    said = list(voice.said)
    for text in queue.taken_back:  # started and taken back at one instant: never heard
        said.remove(text)
    assert said == [r.text for r in talk]
    assert len(set(said)) == len(said)
    for before, after in itertools.pairwise(talk):
        assert before.end_t <= after.start_t + 1e-9


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_a_critical_message_is_never_dropped_or_delayed_by_a_lower_one(script) -> None:
    _, _, records = run_script(script)
    for c in records:
        if c.priority != Priority.CRITICAL:
            continue
        assert c.end in ("finished", "interrupted", "replaced", "expired")
        assert c.end != "interrupted", "nothing outranks critical, so nothing may cut it"
        waited_until = c.start_t if c.start_t is not None else c.closed_t
        if c.end == "replaced":
            assert any(r.key == c.key and r.priority == Priority.CRITICAL and r.seq > c.seq for r in records)
        for r in spoken(records):
            if r.priority < Priority.CRITICAL:  # a lower one never speaks while a critical waits
                assert max(r.start_t, c.queued_t) >= min(r.end_t, waited_until) - 1e-9


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_only_a_strictly_higher_priority_interrupts_and_never_a_place_callout(script) -> None:
    _, _, records = run_script(script)
    for r in records:
        if r.end == "interrupted":
            assert r.start_t < r.end_t  # what started at the cutting instant was taken back
            assert any(o.priority > r.priority and o.priority != Priority.LOCATION
                       and o.queued_t == r.end_t and o.seq > r.seq for o in records)


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_equal_priorities_are_spoken_first_in_first_out(script) -> None:
    _, _, records = run_script(script)
    for priority in Priority:
        starts = [r.seq for r in spoken(records) if r.priority == priority]
        assert starts == sorted(starts)


@settings(max_examples=300, **PROPERTY)
@given(offers)
def test_ttl_expiry_happens_exactly_when_a_message_would_start_too_late(script) -> None:
    _, offered, records = run_script(script)
    for rec, a in zip(records, offered):
        if a.ttl_s is None:
            assert rec.end != "expired"
        elif rec.end == "expired":
            assert rec.closed_t > rec.queued_t + a.ttl_s
        elif rec.start_t is not None:
            assert rec.start_t <= rec.queued_t + a.ttl_s + 1e-9


@settings(max_examples=200, **PROPERTY)
@given(offers, st.sampled_from([0, 1, 2]), st.floats(min_value=0.5, max_value=5.0))
def test_filters_drop_at_offer_time_and_spare_critical_and_warnings(script, level, limit_s) -> None:
    limits = QueueSettings(verbosity=level, rate_limits_s={"place": limit_s})
    _, _, records = run_script(script, limits)
    accepted_place: list[float] = []
    for rec in records:
        if rec.end == "dropped":
            assert rec.closed_t == rec.queued_t and rec.start_t is None
            if rec.reason.startswith("verbosity"):
                assert rec.priority not in (Priority.CRITICAL, Priority.WARNING)
            else:
                assert rec.key == "place"
                assert rec.queued_t - accepted_place[-1] < limit_s
        elif rec.key == "place":
            accepted_place.append(rec.queued_t)
    assert all(b - a >= limit_s - 1e-9 for a, b in itertools.pairwise(accepted_place))
