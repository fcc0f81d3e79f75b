"""speech-dispatcher: an utterance whose end is never reported cannot stall the speech queue
(issue 16: with only the 'dummy' module, is_speaking stayed true for ever)."""

from __future__ import annotations

import time

import pytest

from isana.errors import BackendUnavailable
from isana.hmi.tts.speechd import SpeechdSpeech


def _open(monkeypatch: pytest.MonkeyPatch | None = None) -> SpeechdSpeech:
    if monkeypatch is not None:  # keep a synthesizer-less daemon usable, to meet the stall
        monkeypatch.setattr(SpeechdSpeech, "_check_modules", lambda self: None)
    try:
        return SpeechdSpeech()
    except BackendUnavailable as err:
        pytest.skip(f"speech-dispatcher is not available here: {err}")


def test_is_speaking_ends_even_when_speech_dispatcher_never_reports_the_end(
        null_sink: str, monkeypatch: pytest.MonkeyPatch) -> None:
    backend = _open(monkeypatch)
    try:
        ends = {"702", "703"}
        real_on_event = SpeechdSpeech._on_event

        def no_end_events(self: SpeechdSpeech, block: list[str]) -> None:
            if block[-1][:3] not in ends:  # what the 'dummy' module does: BEGIN, then nothing
                real_on_event(self, block)

        monkeypatch.setattr(SpeechdSpeech, "_on_event", no_end_events)
        backend.say("Okay.")
        t0 = time.monotonic()
        while backend.is_speaking():
            assert time.monotonic() - t0 < 15.0, "is_speaking stayed true"
            time.sleep(0.05)
        assert backend.overruns == 1
        assert not backend.is_speaking()
    finally:
        backend.close()


def test_a_daemon_with_only_the_dummy_module_is_unavailable_not_stuck(
        null_sink: str, monkeypatch: pytest.MonkeyPatch) -> None:
    def only_dummy(self: SpeechdSpeech, line: str, body: bytes | None = None) -> list[str]:
        if line == "LIST OUTPUT_MODULES":
            return ["250-dummy", "250 OK MODULE LIST SENT"]
        return real_command(self, line, body)

    real_command = SpeechdSpeech._command
    monkeypatch.setattr(SpeechdSpeech, "_command", only_dummy)
    with pytest.raises(BackendUnavailable, match="speech-dispatcher-espeak-ng"):
        try:
            SpeechdSpeech()
        except BackendUnavailable as err:
            if "dummy" not in str(err):
                pytest.skip(f"speech-dispatcher is not available here: {err}")
            raise
