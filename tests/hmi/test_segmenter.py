"""Cutting a continuous stream into utterances: levels relative to the room, never fixed."""

from __future__ import annotations

import numpy as np
import pytest

from isana.hmi.asr.segmenter import SegmenterSettings, UtteranceSegmenter

RATE = 16_000


def _room(seconds: float, level: float, rng: np.random.Generator) -> np.ndarray:
    return rng.normal(0.0, level, int(seconds * RATE))


def _speechlike(seconds: float, level: float, rng: np.random.Generator) -> np.ndarray:
    """A voiced buzz with syllable-rate loudness changes (4 Hz), as loud as ``level`` RMS."""
    t = np.arange(int(seconds * RATE)) / RATE
    buzz = np.sign(np.sin(2 * np.pi * 140 * t)) * (0.6 + 0.4 * np.abs(np.sin(2 * np.pi * 4 * t)))
    return level * buzz / buzz.std() + rng.normal(0.0, level * 0.05, t.size)


def _stream(parts: list[np.ndarray]) -> np.ndarray:
    return np.clip(np.concatenate(parts), -32768, 32767).astype(np.int16)


def _cut(pcm: np.ndarray, block: int = 1000, **settings) -> list:
    seg = UtteranceSegmenter(RATE, SegmenterSettings(**settings) if settings else None)
    out = []
    for i in range(0, pcm.size, block):
        out.extend(seg.push(pcm[i : i + block]))
    return out + seg.flush()


@pytest.mark.parametrize("room_level", [3.0, 100.0, 1500.0])
def test_two_utterances_are_cut_where_they_are_whatever_the_room_level(room_level: float) -> None:
    rng = np.random.default_rng(1)
    speech = room_level * 10 ** (25 / 20)  # 25 dB above the room, in a quiet or a loud room
    pcm = _stream([
        _room(2.0, room_level, rng), _speechlike(1.0, speech, rng), _room(1.5, room_level, rng),
        _speechlike(0.7, speech, rng), _room(1.5, room_level, rng),
    ])
    cuts = _cut(pcm)
    assert len(cuts) == 2
    first, second = cuts
    assert first.start_sample <= 2.0 * RATE <= first.start_sample + 0.4 * RATE
    assert 3.0 * RATE <= first.end_sample <= 3.9 * RATE
    assert second.start_sample <= 4.5 * RATE <= second.start_sample + 0.4 * RATE
    assert np.array_equal(first.pcm, pcm[first.start_sample : first.end_sample])


def test_the_same_stream_in_other_block_sizes_gives_the_same_cuts() -> None:
    rng = np.random.default_rng(2)
    pcm = _stream([_room(1.5, 50, rng), _speechlike(0.8, 2000, rng), _room(1.2, 50, rng)])
    a, b = _cut(pcm, block=160), _cut(pcm, block=4096)
    assert [(c.start_sample, c.end_sample) for c in a] == [(c.start_sample, c.end_sample) for c in b]


def test_a_click_is_not_an_utterance_and_nothing_is_cut_from_room_tone() -> None:
    rng = np.random.default_rng(3)
    room = _room(6.0, 50, rng)
    room[3 * RATE : 3 * RATE + 400] += 8000  # 25 ms click
    assert _cut(_stream([room])) == []


def test_an_endless_talker_is_cut_at_the_longest_utterance() -> None:
    rng = np.random.default_rng(4)
    pcm = _stream([_room(1.5, 30, rng), _speechlike(20.0, 3000, rng)])
    cuts = _cut(pcm, max_utterance_s=5.0)
    # cut at 5 s, again at 10 s; by then the 8 s floor window is all talk, which becomes the room
    assert len(cuts) >= 2
    assert all(c.pcm.size <= 5.0 * RATE + 800 for c in cuts)


def test_the_floor_follows_a_room_that_gets_louder() -> None:
    """A fan switched on: the louder room itself is not speech once the floor has caught up."""
    rng = np.random.default_rng(5)
    pcm = _stream([
        _room(2.0, 20, rng), _room(12.0, 600, rng),
        _speechlike(1.0, 600 * 10 ** (25 / 20), rng), _room(1.5, 600, rng),
    ])
    cuts = _cut(pcm)
    assert cuts[-1].start_sample >= 13.5 * RATE  # the last cut is the speech
    assert sum(c.pcm.size for c in cuts[:-1]) <= 8.5 * RATE  # the fan's onset at most one cut


def test_nothing_is_cut_before_the_floor_is_known() -> None:
    seg = UtteranceSegmenter(RATE)
    assert seg.floor_db() is None
    assert seg.push(np.full(RATE // 2, 5000, dtype=np.int16)) == []
    assert seg.floor_db() is None


def test_digital_silence_between_words_is_not_taken_for_the_room() -> None:
    """A gated input writes exact zeros: the floor stays the room's, so room tone is not speech."""
    rng = np.random.default_rng(6)
    zeros = np.zeros(RATE // 2)
    pcm = _stream([
        _room(1.5, 30, rng), _speechlike(0.8, 3000, rng), zeros, _room(1.5, 30, rng),
        _speechlike(0.8, 3000, rng), zeros, _room(1.5, 30, rng),
    ])
    cuts = _cut(pcm)
    assert len(cuts) == 2, [(c.start_sample / RATE, c.end_sample / RATE) for c in cuts]
    assert all(c.pcm.size < 2.2 * RATE for c in cuts)
