"""Voice commands measured on the held-out set (never used for tuning), and the sets kept apart.

The default run decodes a small fixed subset of each synthesizer family (espeak-ng: clean and
street noise at 10 dB; flite: clean and babble at 10 dB) with floors that fail when recognition
gets worse; ``-m slow`` decodes the whole held-out set of each family (every voice, noise type and
SNR) and checks the figures docs/VOICE.md reports.
"""

from __future__ import annotations

import shutil

import pytest

from tests.voice.evalset import (
    FAMILIES,
    HELDOUT,
    TUNING,
    EvalSet,
    demo_destinations,
    evaluate,
    load_set,
    synthesize,
)

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
needs_flite = pytest.mark.skipif(
    shutil.which("flite") is None, reason="flite is not installed (apt install flite; scripts/setup.sh --dev)"
)


def test_the_held_out_set_shares_no_voice_phrase_or_sentence_with_the_tuning_set() -> None:
    held, tune = load_set(HELDOUT, "all"), load_set(TUNING, "all")
    assert not {i.voice for i in held.commands} & {i.voice for i in tune.commands}
    assert not {i.text for i in held.commands} & {i.text for i in tune.commands}
    assert not {i.text for i in held.out_of_grammar} & {i.text for i in tune.out_of_grammar}
    assert not {i.rate_wpm for i in held.commands} & {i.rate_wpm for i in tune.commands}
    assert held.seed != tune.seed
    assert set(held.noises) == {"babble", "hvac", "street"} and set(held.snrs_db) == {20.0, 10.0, 5.0}
    # the flite family's pitch factors are apart too (espeak-ng's pitch 50 is in both: kept so
    # the espeak-ng figures stay reproducible)
    held_f, tune_f = load_set(HELDOUT, "flite"), load_set(TUNING, "flite")
    assert not {i.pitch for i in held_f.commands} & {i.pitch for i in tune_f.commands}


@pytest.mark.parametrize("path", [HELDOUT, TUNING], ids=["heldout", "tuning"])
def test_every_family_speaks_the_same_commands_and_sentences(path) -> None:
    espeak = load_set(path)
    for family in FAMILIES:
        s = load_set(path, family)
        items = (*s.commands, *s.out_of_grammar)
        assert {i.family for i in items} == {family}
        assert len({i.voice for i in s.commands}) >= 2, family
        assert [(i.text, i.expected) for i in s.commands] == [(i.text, i.expected) for i in espeak.commands]
        assert [i.text for i in s.out_of_grammar] == [i.text for i in espeak.out_of_grammar]
    every = load_set(path, "all")
    assert len(every.commands) == len(FAMILIES) * len(espeak.commands)
    with pytest.raises(ValueError, match="no synthesizer family"):
        load_set(path, "festival")


@needs_flite
def test_flite_speech_comes_out_at_16_khz_at_the_rate_asked() -> None:
    narrow = synthesize("take me to room six oh four", "flite:kal", 150, 1.0)  # flite writes 8 kHz
    wide = synthesize("take me to room six oh four", "flite:kal16", 150, 1.0)  # and 16 kHz
    assert abs(narrow.size - wide.size) < 0.02 * wide.size  # the same diphones, both read at 16 kHz
    fast = synthesize("take me to room six oh four", "flite:kal16", 200, 1.0)
    assert 0.65 < fast.size / wide.size < 0.85  # duration_stretch 0.75
    with pytest.raises(ValueError, match="flite has no voice"):
        synthesize("hello", "flite:nobody", 150, 1.0)


def test_every_held_out_command_parses_to_its_intent_and_no_sentence_does() -> None:
    from isana.intent import parse_intent

    names = demo_destinations()
    held = load_set(HELDOUT, "all")
    for item in held.commands:
        assert parse_intent(item.text, names) == item.expected, item.text
    for item in held.out_of_grammar:
        assert parse_intent(item.text, names) is None, item.text


@pytest.fixture(scope="module")
def recognizer():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    rec = PocketSphinxRecognizer(demo_destinations())
    yield rec
    rec.close()


def _subset(s: EvalSet) -> EvalSet:
    commands = tuple(s.commands[k] for k in (0, 2, 3, 8, 10, 12, 16, 20, 24, 28))
    return EvalSet(s.name, s.seed, commands, s.out_of_grammar[:6], ("street",), (10.0,))


def _flite_subset(s: EvalSet) -> EvalSet:
    """Four commands of each flite voice (awb, slt, kal), clean and in babble at 20 dB: the
    condition where flite's voices are neither all right nor all lost (10 dB: 1 of 12 right)."""
    commands = tuple(s.commands[k] for k in (0, 9, 15, 24, 4, 13, 19, 28, 2, 11, 20, 26))
    return EvalSet(s.name, s.seed, commands, s.out_of_grammar[:6], ("babble",), (20.0,), s.family)


@needs_espeak
def test_a_fixed_held_out_subset_meets_its_floors(recognizer) -> None:
    tallies = evaluate(recognizer, _subset(load_set(HELDOUT)))
    clean, noisy = tallies["clean"], tallies["10 dB"]
    report = "\n".join(tallies["all"].failures)
    assert tallies["all"].wrong_destination_unconfirmed == 0, report
    # measured (shaped room tone, floor-aware end pointing, refitted confidence): 14/20 right
    # (7 clean, 7 street 10 dB), 12/12 out-of-grammar rejected; main at cef70bd: 13/20, 12/12;
    # the session-start system: 12/20 right, 4/12 rejected
    assert clean.right + noisy.right >= 13, report
    assert tallies["all"].rejected_oog >= 11, report


@needs_espeak  # the babble bed
@needs_flite
def test_a_fixed_flite_held_out_subset_meets_its_floors(recognizer) -> None:
    tallies = evaluate(recognizer, _flite_subset(load_set(HELDOUT, "flite")))
    clean, noisy = tallies["clean"], tallies["20 dB"]
    report = "\n".join(tallies["all"].failures)
    assert tallies["all"].wrong_destination_unconfirmed == 0, report
    # measured (shipped recognizer at a36b4bb): clean 12/12, babble 20 dB 8/12, 12/12 out-of-grammar
    # rejected; main at cef70bd ('start'): 12/12, 7/12, 10/12
    assert clean.right >= 11, report
    assert clean.right + noisy.right >= 18, report
    assert tallies["all"].rejected_oog >= 11, report


@needs_espeak
@pytest.mark.slow
def test_the_whole_held_out_set(recognizer) -> None:
    tallies = evaluate(recognizer, load_set(HELDOUT))
    report = "\n".join(tallies["all"].failures)
    assert tallies["all"].wrong_destination_unconfirmed == 0, report
    # measured (docs/VOICE.md, third session: speaker span, wake-free length score, both-family
    # refit): clean 26/32, 20 dB 77/96, 10 dB 60/96, 5 dB 48/96; 195/200 out-of-grammar rejected;
    # wake-word commands 44/60 (main at c328898, the session's start: 26/32, 72/96, 54/96, 49/96;
    # 191/200; 40/60)
    assert tallies["clean"].accuracy >= 0.78, report
    assert tallies["20 dB"].accuracy >= 0.77, report
    assert tallies["10 dB"].accuracy >= 0.59, report
    assert tallies["5 dB"].accuracy >= 0.47, report
    assert tallies["all"].rejection >= 0.95, report
    assert tallies["all"].wake_right >= 41, report
    assert tallies["all"].rtf < 0.1, f"decoding at {tallies['all'].rtf:.3f} x real time (CPU)"


@pytest.fixture(scope="module")
def flite_held_out(recognizer):
    return evaluate(recognizer, load_set(HELDOUT, "flite"))


@needs_espeak  # the babble bed
@needs_flite
@pytest.mark.slow
def test_the_whole_flite_held_out_set(flite_held_out) -> None:
    tallies = flite_held_out
    report = "\n".join(tallies["all"].failures)
    # measured (docs/VOICE.md, third session, shipped: speaker span, wake-free length score,
    # both-family refit, every destination asked back): clean 31/32, 20 dB 79/96, 10 dB 56/96,
    # 5 dB 51/96; 165/200 out-of-grammar rejected; wake-word commands 35/60; no wrong destination
    # started unasked (main at c328898: 31/32, 79/96, 56/96, 52/96; 160/200; 33/60; 3 wrong
    # destinations started unasked: 'take me to paris' heard 'take me to stairs' at 0.98-0.99)
    assert tallies["clean"].accuracy >= 0.93, report
    assert tallies["20 dB"].accuracy >= 0.79, report
    assert tallies["10 dB"].accuracy >= 0.55, report
    assert tallies["5 dB"].accuracy >= 0.50, report
    assert tallies["all"].rejection >= 0.80, report
    assert tallies["all"].wake_right >= 32, report
    assert tallies["all"].wrong_destination_unconfirmed == 0, report
    assert tallies["all"].rtf < 0.1, f"decoding at {tallies['all'].rtf:.3f} x real time (CPU)"
