"""Voice profiles (voices/profiles/*.toml), the tone writer, and the package's public names."""

from __future__ import annotations

import wave

import numpy as np
import pytest

from isana.errors import InputFileError, UsageError
from isana.guidance.cane import haptic_cue, render_cue_tone
from isana.hmi import tts
from isana.hmi.tts import VoiceProfile, available_profiles, load_profile
from isana.hmi.tts.espeak import EspeakSpeech
from isana.hmi.tts.tones import write_wav


def test_the_shipped_profiles_load_and_default_matches_the_contract_rate() -> None:
    assert {"default", "slow", "fast"} <= set(available_profiles())
    default = load_profile()
    assert default.rate_wpm == 170 and default.voice == "en-us"
    assert load_profile("slow").rate_wpm < default.rate_wpm < load_profile("fast").rate_wpm


def test_louder_and_quieter_stay_within_range() -> None:
    p = VoiceProfile(volume=0.95)
    assert p.louder().volume == 1.0
    assert VoiceProfile(volume=0.05).quieter().volume == 0.0
    assert p.quieter().volume == pytest.approx(0.85)


def test_a_profile_file_with_bad_settings_names_the_file(tmp_path) -> None:
    bad = tmp_path / "loud.toml"
    bad.write_text("rate_wpm = 170\nvolume = 3\n", encoding="utf-8")
    with pytest.raises(InputFileError, match=r"loud.toml: voice profile 'loud': volume must be 0..1"):
        load_profile(bad)
    typo = tmp_path / "typo.toml"
    typo.write_text("rate = 170\n", encoding="utf-8")
    with pytest.raises(InputFileError, match=r"typo.toml: unknown voice settings \['rate'\]"):
        load_profile(typo)
    broken = tmp_path / "broken.toml"
    broken.write_text("rate_wpm = \n", encoding="utf-8")
    with pytest.raises(InputFileError, match=r"broken.toml: not a valid TOML voice profile"):
        load_profile(broken)
    with pytest.raises(UsageError, match=r"no such voice profile; available in .*: default, fast, slow"):
        load_profile("whisper")


def test_espeak_flags_follow_the_profile() -> None:
    speech = EspeakSpeech.__new__(EspeakSpeech)
    speech.profile = VoiceProfile(rate_wpm=200, volume=0.5, voice="en-gb", pitch=0.4)
    assert speech.voice_args() == ["-v", "en-gb", "-s", "200", "-a", "100", "-p", "40"]


def test_a_cue_tone_is_written_as_a_stereo_wav(tmp_path) -> None:
    samples = render_cue_tone(haptic_cue(1.0), duration_s=0.2, sample_rate_hz=8000)
    path = write_wav(tmp_path / "cue.wav", samples, 8000)
    with wave.open(str(path), "rb") as wav:
        assert (wav.getnchannels(), wav.getframerate(), wav.getnframes()) == (2, 8000, 1600)
        pcm = np.frombuffer(wav.readframes(1600), dtype="<i2").reshape(-1, 2)
    assert np.abs(pcm[:, 0]).max() > 1000 and np.abs(pcm[:, 1]).max() == 0
    with pytest.raises(ValueError, match=r"expected samples of shape \(n,\) or \(n, 2\)"):
        write_wav(tmp_path / "bad.wav", np.zeros((4, 3)), 8000)


def _isort_key(name: str) -> tuple[int, str]:
    """Constants, then classes, then functions, as the project's other ``__all__`` lists."""
    return (0 if name.isupper() else 1 if name[0].isupper() else 2, name)


def test_the_public_names_are_sorted_and_all_exist() -> None:
    from isana.guidance import cane
    from isana.guidance import speech_queue as sq

    for module in (tts, cane, sq):
        assert module.__all__ == sorted(module.__all__, key=_isort_key)
        assert all(hasattr(module, name) for name in module.__all__)


def test_ssip_bodies_escape_a_leading_dot_and_end_with_a_lone_dot() -> None:
    from isana.hmi.tts.speechd import SSIP_PRIORITY, _ssip_escape
    from isana.types import Priority

    assert _ssip_escape("Turn left") == b"Turn left\r\n.\r\n"
    assert _ssip_escape(".5 metres\nthen stop") == b"..5 metres\r\nthen stop\r\n.\r\n"
    assert SSIP_PRIORITY[Priority.CRITICAL] == "important"
    assert SSIP_PRIORITY[Priority.WARNING] == "message"
    assert {SSIP_PRIORITY[p] for p in (Priority.GUIDANCE, Priority.LOCATION, Priority.INFO)} == {"text"}
