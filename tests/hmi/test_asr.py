"""Speech recognition: audio input, grammar rendering, PocketSphinx on real espeak-ng speech,
the Vosk path up to model loading, and push-to-talk without a sound card."""

from __future__ import annotations

import shutil
import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest

from isana.errors import BackendUnavailable, InputFileError, UsageError
from isana.hmi import asr
from isana.hmi.asr.audio import read_wav, to_pcm16
from isana.hmi.asr.jsgf import render_jsgf, vosk_phrases
from isana.hmi.asr.microphone import PushToTalk, sounddevice_stream
from isana.hmi.asr.pronounce import arpabet_from_ipa, espeak_pronunciations
from isana.hmi.asr.vosk_backend import check_model_folder, recognition_from_vosk_result
from isana.intent import Intent, load_grammar, parse_intent

DESTS = ["101", "102", "601", "612", "Lobby", "Elevator", "Stairs", "Restroom"]
VOICE = "en-us+klatt"

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


def speak(text: str, rate_wpm: int = 160, voice: str = VOICE) -> tuple[np.ndarray, int]:
    """espeak-ng speech with half a second of quiet room tone before and after."""
    raw = subprocess.run(
        ["espeak-ng", "-v", voice, "-s", str(rate_wpm), "--stdout", text], capture_output=True, check=True
    ).stdout
    import io

    with wave.open(io.BytesIO(raw)) as w:
        rate = w.getframerate()
        frames = w.readframes(w.getnframes())
    x = np.frombuffer(frames[: len(frames) // 2 * 2], dtype=np.int16).astype(np.float32)
    rng = np.random.default_rng(1)
    pad = rng.normal(0, 20, rate // 2).astype(np.float32)
    return np.concatenate([pad, x, pad]).astype(np.int16), rate


def write_wav(path: Path, samples: np.ndarray, rate: int, channels: int = 1) -> Path:
    data = np.repeat(samples[:, None], channels, axis=1) if channels > 1 else samples
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(np.ascontiguousarray(data, dtype=np.int16).tobytes())
    return path


@pytest.fixture(scope="module")
def sphinx():
    pytest.importorskip("pocketsphinx")
    rec = asr.open_recognizer("pocketsphinx", DESTS)
    yield rec
    rec.close()


# ------------------------------------------------------------------ package surface


def test_public_names_are_sorted_and_exported():
    assert asr.__all__ == sorted(asr.__all__)
    for name in asr.__all__:
        assert hasattr(asr, name)
    assert set(asr.RECOGNIZERS) == {"pocketsphinx", "vosk"}


def test_default_backend_is_pocketsphinx_unless_a_vosk_model_is_configured(monkeypatch):
    monkeypatch.delenv("ISANA_VOSK_MODEL", raising=False)
    assert asr.default_backend() == "pocketsphinx"
    assert asr.default_backend("/models/vosk") == "vosk"
    monkeypatch.setenv("ISANA_VOSK_MODEL", "/models/vosk")
    assert asr.default_backend() == "vosk"


def test_unknown_backend_name_is_a_usage_error():
    with pytest.raises(UsageError, match="unknown speech recognizer 'whisper'; choose one of"):
        asr.open_recognizer("whisper", DESTS)


def test_vosk_without_a_model_says_how_to_get_one(monkeypatch):
    monkeypatch.delenv("ISANA_VOSK_MODEL", raising=False)
    with pytest.raises(BackendUnavailable, match=r"needs a model folder .*vosk-model-small-en-us-0\.15"):
        asr.open_recognizer("vosk", DESTS)


def test_vosk_model_folder_is_checked_before_loading(tmp_path):
    with pytest.raises(BackendUnavailable, match="no such Vosk model folder"):
        check_model_folder(tmp_path / "absent")
    (tmp_path / "model.zip").write_bytes(b"PK")
    with pytest.raises(BackendUnavailable, match=r"is a file, not a Vosk model folder \(unpack"):
        check_model_folder(tmp_path / "model.zip")
    with pytest.raises(BackendUnavailable, match=r"not a Vosk model folder \(no am/final.mdl\)"):
        check_model_folder(tmp_path)
    (tmp_path / "am").mkdir()
    (tmp_path / "am" / "final.mdl").write_bytes(b"x")
    with pytest.raises(BackendUnavailable, match="cannot take a command grammar"):
        check_model_folder(tmp_path)
    (tmp_path / "graph").mkdir()
    for name in ("HCLr.fst", "Gr.fst"):
        (tmp_path / "graph" / name).write_bytes(b"x")
    assert check_model_folder(tmp_path) == tmp_path


def test_vosk_result_becomes_a_recognition_and_unknown_speech_is_rejected():
    words = ["isana", "take", "me", "to", "six", "oh", "one"]
    result = {"text": " ".join(words), "result": [{"word": w, "conf": 0.9} for w in words]}
    ok = recognition_from_vosk_result(result, DESTS)
    assert ok.intent == Intent("navigate", "601")
    assert ok.confidence == pytest.approx(0.9)
    unk = recognition_from_vosk_result({"text": "[unk] stop", "result": []}, DESTS)
    assert unk.intent is None and unk.text == "" and unk.heard == "[unk] stop"
    low = recognition_from_vosk_result({"text": "stop", "result": [{"word": "stop", "conf": 0.2}]}, DESTS)
    assert low.rejected


def test_vosk_phrase_list_holds_only_commands_plus_unk():
    phrases = vosk_phrases(load_grammar(), DESTS)
    assert phrases[-1] == "[unk]"
    assert "isana take me to six oh one" in phrases
    assert "where am i" in phrases
    for phrase in phrases[:-1]:
        assert parse_intent(phrase, DESTS) is not None, phrase


# ------------------------------------------------------------------ audio input


@pytest.mark.parametrize("rate", [8000, 16000, 22050, 44100, 48000])
def test_wav_of_any_common_rate_reads_and_resamples_to_16_khz(tmp_path, rate):
    t = np.arange(rate) / rate
    tone = (0.3 * 32767 * np.sin(2 * np.pi * 440 * t)).astype(np.int16)
    path = write_wav(tmp_path / f"tone{rate}.wav", tone, rate, channels=2)
    samples, got_rate = read_wav(path)
    assert got_rate == rate and samples.dtype == np.float32 and samples.ndim == 1
    pcm = to_pcm16(samples, got_rate)
    assert pcm.dtype == np.int16
    assert abs(len(pcm) - 16000) <= 1
    spectrum = np.abs(np.fft.rfft(pcm.astype(np.float32)))
    assert abs(np.argmax(spectrum) * 16000 / len(pcm) - 440) < 3


def test_float_and_8_bit_wavs_are_read(tmp_path):
    from scipy.io import wavfile

    x = (0.5 * np.sin(np.linspace(0, 100, 8000))).astype(np.float32)
    wavfile.write(tmp_path / "f.wav", 8000, x)
    wavfile.write(tmp_path / "u8.wav", 8000, (x * 127 + 128).astype(np.uint8))
    f, _ = read_wav(tmp_path / "f.wav")
    u, _ = read_wav(tmp_path / "u8.wav")
    assert np.allclose(f, x, atol=1e-6)
    assert np.allclose(u, x, atol=0.02)


def test_a_file_that_is_not_a_wav_is_refused_with_its_name(tmp_path):
    bad = tmp_path / "note.wav"
    bad.write_text("not audio", encoding="utf-8")
    with pytest.raises(InputFileError, match=r"note\.wav: not a readable WAV file"):
        read_wav(bad)
    with pytest.raises(InputFileError, match="no such audio file"):
        read_wav(tmp_path / "absent.wav")


# ------------------------------------------------------------------ grammar and pronunciations


def test_jsgf_is_accepted_by_pocketsphinx_and_every_word_is_pronounceable(sphinx):
    assert "public <command>" in sphinx.jsgf
    assert sphinx.unsayable_words == ()
    assert "isana" in sphinx.added_words


def test_jsgf_references_the_destination_list_once():
    jsgf = render_jsgf(load_grammar(), DESTS)
    assert jsgf.count("<destination>") == 2  # its definition and one use in <navigate>
    assert "six (zero" in jsgf  # factored: "six" said once for all its forms


def test_ipa_maps_to_the_models_phones():
    assert arpabet_from_ipa("ɪsˈɑːnə") == "IH S AA N AH"
    assert arpabet_from_ipa("kˈæplən") == "K AE P L AH N"
    assert arpabet_from_ipa("☃") is None


@needs_espeak
def test_unusual_map_names_get_pronunciations_from_espeak():
    pytest.importorskip("pocketsphinx")
    prons = espeak_pronunciations(["zorvelik", "tavrosi"])
    assert prons["tavrosi"] == "T AE V R OW S IY"
    rec = asr.open_recognizer("pocketsphinx", ["Zorvelik Lounge", "601"])
    assert rec.added_words["zorvelik"] == prons["zorvelik"]
    assert "zorvelik lounge" in rec.jsgf


# ------------------------------------------------------------------ PocketSphinx on real speech


@needs_espeak
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("isana take me to six oh one", Intent("navigate", "601")),
        ("go to the elevator", Intent("navigate", "Elevator")),
        ("where am i", Intent("where_am_i")),
        ("what is around me", Intent("whats_around")),
        ("how far is it", Intent("how_far")),
        ("louder", Intent("louder")),
    ],
)
def test_pocketsphinx_recognizes_spoken_commands(sphinx, text, expected):
    samples, rate = speak(text)
    rec = sphinx.recognize_pcm(samples, rate)
    assert rec.intent in (expected, None), rec  # right, or rejected below its threshold: never wrong
    assert 0.0 < rec.confidence <= 1.0
    assert rec.heard == " ".join(text.split()) or rec.intent is None, rec


@needs_espeak
def test_pocketsphinx_recognizes_most_spoken_commands(sphinx):
    texts = [
        "isana take me to six oh one",
        "go to the elevator",
        "where am i",
        "what is around me",
        "how far is it",
        "louder",
    ]
    right = [sphinx.recognize_pcm(*speak(t)).intent is not None for t in texts]
    assert sum(right) >= 5, right  # measured 5 of 6 ("go to the elevator" heard right at 0.30)


@needs_espeak
def test_pocketsphinx_rejects_most_out_of_grammar_speech(sphinx):
    sentences = [
        "what is the weather like today",
        "i would like a cup of coffee",
        "the quick brown fox jumps over the lazy dog",
        "send an email to my boss",
        "tell me a joke",
    ]
    heard = [sphinx.recognize_pcm(*speak(s)) for s in sentences]
    rejected = [r.intent is None for r in heard]
    # measured with the calibrated confidence: 2 of 5 rejected ("weather" heard as "what is nearby"
    # at 0.55), the coffee and email sentences heard as destinations and asked back; the tuning
    # set's other speech is rejected 90 % of the time (52 % with the earlier confidence)
    assert sum(rejected) >= 2, heard
    from isana.hmi.asr.decision import STATE_CHANGING

    for r in heard:  # never a state change, never a route started without asking
        assert r.intent is None or r.intent.action not in STATE_CHANGING, r
        assert r.intent is None or r.intent.action != "navigate" or r.confirm_first, r


@needs_espeak
def test_pocketsphinx_decodes_each_utterance_as_if_alone(sphinx):
    samples, rate = speak("where am i")
    first = sphinx.recognize_pcm(samples, rate)
    sphinx.recognize_pcm(*speak("the quick brown fox jumps over the lazy dog"))
    again = sphinx.recognize_pcm(samples, rate)
    assert again.heard == first.heard
    assert again.confidence == pytest.approx(first.confidence, abs=1e-3)


@needs_espeak
@pytest.mark.parametrize("rate", [8000, 44100])
def test_wav_files_at_other_rates_are_recognized(sphinx, tmp_path, rate):
    from scipy.signal import resample_poly

    samples, native = speak("navigate to the lobby")
    import math

    g = math.gcd(rate, native)
    resampled = resample_poly(samples.astype(np.float32), rate // g, native // g)
    path = write_wav(tmp_path / "cmd.wav", np.clip(resampled, -32768, 32767).astype(np.int16), rate)
    assert sphinx.recognize_file(path).intent == Intent("navigate", "Lobby")


def test_silence_is_rejected(sphinx):
    rng = np.random.default_rng(0)
    rec = sphinx.recognize_pcm(rng.normal(0, 30, 16000).astype(np.int16), 16000)
    assert rec.intent is None and rec.text == ""


# ------------------------------------------------------------------ push-to-talk


class FakeStream:
    """Plays samples into the callback in blocks when started, like a microphone would."""

    def __init__(self, samples: np.ndarray, callback) -> None:
        self.samples = samples
        self.callback = callback
        self.started = self.stopped = self.closed = False

    def start(self) -> None:
        self.started = True
        for i in range(0, len(self.samples), 1024):
            block = self.samples[i : i + 1024].reshape(-1, 1)
            self.callback(block, len(block), None, None)

    def stop(self) -> None:
        self.stopped = True

    def close(self) -> None:
        self.closed = True


@needs_espeak
def test_push_to_talk_records_between_start_and_stop_and_recognizes(sphinx):
    samples, rate = speak("isana where am i")
    streams: list[FakeStream] = []

    def factory(rate_hz, callback):
        assert rate_hz == rate
        streams.append(FakeStream(samples, callback))
        return streams[-1]

    ptt = PushToTalk(sphinx, rate_hz=rate, stream_factory=factory)
    assert not ptt.listening
    ptt.start()
    assert ptt.listening
    with pytest.raises(UsageError, match="already recording"):
        ptt.start()
    rec = ptt.stop()
    assert rec.intent == Intent("where_am_i")
    assert streams[0].stopped and streams[0].closed and not ptt.listening
    with pytest.raises(UsageError, match="not recording"):
        ptt.stop()


def test_push_to_talk_too_short_a_press_is_not_understood(sphinx):
    ptt = PushToTalk(sphinx, stream_factory=lambda r, cb: FakeStream(np.zeros(100, np.int16), cb))
    ptt.start()
    assert ptt.stop().intent is None


def test_microphone_without_sounddevice_says_which_extra_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "sounddevice", None)
    with pytest.raises(BackendUnavailable, match=r"pip install 'isana\[mic\]'"):
        sounddevice_stream()


def test_pocketsphinx_recognizer_fulfils_the_recognizer_protocol(sphinx):
    assert isinstance(sphinx, asr.Recognizer)
    assert sphinx.name == "pocketsphinx"


def test_every_demo_building_destination_is_sayable(repo_root):
    pytest.importorskip("pocketsphinx")
    map_path = repo_root / "maps" / "demo" / "building.json"
    if not map_path.is_file():
        pytest.skip("the demo building map is not in this checkout")
    from isana.io.mapfile import load_map
    from isana.mapping.places import destinations

    names = [p.name for p in destinations(load_map(map_path))]
    rec = asr.open_recognizer("pocketsphinx", names)
    assert rec.unsayable_words == ()
    for name in dict.fromkeys(names):
        assert parse_intent(f"take me to {name}", names) == Intent("navigate", name)


# ------------------------------------------------------------------ accept, reject, confirm first


def test_state_changing_commands_need_a_higher_margin_than_questions():
    from isana.hmi.asr.decision import STATE_CHANGING, AcceptPolicy

    policy = AcceptPolicy(0.5, state_margin=0.2, sure_above=0.9)
    assert {"cancel", "stop", "reset", "confirm"} <= STATE_CHANGING
    assert policy.accepts(Intent("where_am_i"), 0.6) and not policy.accepts(Intent("cancel"), 0.6)
    assert policy.accepts(Intent("cancel"), 0.7) and not policy.accepts(None, 1.0)
    words = {"text": "cancel", "result": [{"word": "cancel", "conf": 0.6}]}
    assert recognition_from_vosk_result(words, DESTS).rejected  # Vosk: 0.5 + 0.2 for cancel
    words = {"text": "where am i", "result": [{"word": w, "conf": 0.6} for w in ("where", "am", "i")]}
    assert recognition_from_vosk_result(words, DESTS).intent == Intent("where_am_i")


def test_a_destination_is_confirmed_unless_heard_beyond_doubt_and_unlike_any_other():
    words = ["go", "to", "six", "oh", "one"]
    sure = {"text": " ".join(words), "result": [{"word": w, "conf": 1.0} for w in words]}
    rec = recognition_from_vosk_result(sure, DESTS)
    assert rec.intent == Intent("navigate", "601") and rec.confirm_first  # 601 sounds like 612, 101
    go_lobby = ("go", "to", "the", "lobby")
    lobby = {"text": "go to the lobby", "result": [{"word": w, "conf": 1.0} for w in go_lobby]}
    rec = recognition_from_vosk_result(lobby, DESTS)
    assert rec.intent == Intent("navigate", "Lobby") and not rec.confirm_first
    unsure = {"text": "go to the lobby", "result": [{"word": w, "conf": 0.9} for w in go_lobby]}
    assert recognition_from_vosk_result(unsure, DESTS).confirm_first
    where = {"text": "where am i", "result": [{"word": w, "conf": 0.9} for w in ("where", "am", "i")]}
    assert not recognition_from_vosk_result(where, DESTS).confirm_first  # only destinations are confirmed


# ------------------------------------------------------------------ end pointing, confidence, verifier


def test_end_pointing_keeps_the_loud_speaker_and_cuts_the_quiet_voices_around_it():
    from isana.hmi.asr.audio import trim_to_loudest_speaker

    rng = np.random.default_rng(0)
    quiet = rng.normal(0, 100, 16000)  # one second of far-away babble / room noise, 30 dB down
    loud = rng.normal(0, 3000, 8000)  # half a second of the speaker close to the microphone
    pcm = np.concatenate([quiet, loud, quiet]).astype(np.int16)
    kept = trim_to_loudest_speaker(pcm, within_db=20.0, margin_s=0.2)
    assert 8000 <= kept.size <= 8000 + 2 * 3200 + 410 + 320  # the loud half second and 0.2 s each side
    assert np.abs(kept).max() == np.abs(pcm[16000:24000]).max()
    assert trim_to_loudest_speaker(pcm, within_db=40.0).size == pcm.size  # noise within 40 dB: all kept


def test_the_calibrated_confidence_is_bounded_outside_the_range_it_was_fitted_on():
    from isana.hmi.asr.pocketsphinx_backend import calibrated_confidence

    typical = calibrated_confidence((0.75, 0.7, 0.6, 0.98, 35.0), 3)
    studio = calibrated_confidence((0.75, 0.7, 0.6, 0.98, 95.0), 3)  # 95 dB SNR: never seen
    assert 0.0 < typical < 1.0 and 0.0 < studio < 1.0
    assert studio - typical < 0.3  # the SNR term is clipped at 2 deviations, not extrapolated
    assert calibrated_confidence((0.3, 0.3, 0.2, 0.3, 20.0), 6) < 0.05  # everything badly matched


def test_competitor_words_are_the_language_models_most_frequent_ones():
    from isana.hmi.asr.verifier import competitor_words

    words = competitor_words()
    assert len(words) >= 300 and words[:3] == ["the", "to", "i"]
    assert competitor_words(limit=10) == words[:10]


@needs_espeak
def test_the_word_loop_verifier_scores_a_command_above_other_speech():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    rec = PocketSphinxRecognizer(DESTS, confidence="margin")
    try:
        command = rec.recognize_pcm(*speak("where am i"))
        margin_command = rec.last_margin
        rec.recognize_pcm(*speak("the quick brown fox jumps over the lazy dog"))
        assert command.intent == Intent("where_am_i")
        assert margin_command > rec.last_margin, (margin_command, rec.last_margin)
    finally:
        rec.close()


def test_the_room_tone_pad_has_the_spectrum_of_the_recordings_quiet_part():
    from isana.hmi.asr.frontend import pad_with_room_tone

    rng = np.random.default_rng(3)
    n = 16_000
    spec = (rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)) / (
        1.0 + (np.fft.rfftfreq(n, 1 / 16_000) / 300.0) ** 2
    )
    rumble = np.fft.irfft(spec, n)
    rumble *= 100.0 / rumble.std()
    x = rumble.copy()
    x[6000:10000] += 3000.0 * np.sin(2 * np.pi * 1000.0 * np.arange(4000) / 16_000)  # the "speech"
    padded = pad_with_room_tone(x.astype(np.int16), 0.3)
    pad = padded[:4800].astype(np.float64)
    assert np.array_equal(padded[4800:-4800], x.astype(np.int16))

    def low_share(y: np.ndarray) -> float:
        p = np.abs(np.fft.rfft(y)) ** 2
        return float(p[np.fft.rfftfreq(y.size, 1 / 16_000) < 600].sum() / p.sum())

    assert low_share(pad) > 0.8 and low_share(rumble[:4800]) > 0.8  # rumble, not hiss
    assert 50.0 < pad.std() < 200.0  # at the level of the quiet part
    silent = pad_with_room_tone(np.zeros(8000, dtype=np.int16), 0.3)[:4800].astype(np.float64)
    assert 0.3 < low_share(silent) * 16_000 / 1200 < 3.0  # digital silence: a flat, faint hiss
    assert 1.0 < silent.std() < 10.0


def test_end_pointing_narrows_only_when_the_floor_is_near_the_speech():
    from isana.hmi.asr.pocketsphinx_backend import ENDPOINT_MIN_DB, endpoint_within_db

    quiet_room = np.r_[np.full(50, 20.0), np.full(100, 75.0)]  # speech 55 dB above the floor
    assert endpoint_within_db(quiet_room, 20.0) == 20.0  # cut as always: soft word ends kept
    babble = np.r_[np.full(50, 50.0), np.full(100, 75.0)]  # other voices 25 dB below the speaker
    assert endpoint_within_db(babble, 20.0) == pytest.approx(10.0)
    noisy = np.r_[np.full(50, 68.0), np.full(100, 75.0)]  # the floor nearly as loud as the speech
    assert endpoint_within_db(noisy, 20.0) == ENDPOINT_MIN_DB


# ------------------------------------------------------------------ the speaker's span in babble


def _babble_scene(text: str, voice: str, snr_db: float, lead_s: float = 0.8) -> tuple[np.ndarray, int, int]:
    """A command with three other espeak-ng voices talking before, under and after it.

    (int16 samples at 16 kHz, first and last sample of the command). The other voices are
    ``snr_db`` below the command's speech power, as in tests/voice's babble.
    """
    import io

    def say(words: str, who: str, rate: int = 160) -> np.ndarray:
        raw = subprocess.run(
            ["espeak-ng", "-v", who, "-s", str(rate), "--stdout", words], capture_output=True, check=True
        ).stdout
        with wave.open(io.BytesIO(raw)) as w:
            r, frames = w.getframerate(), w.readframes(w.getnframes())
        return to_pcm16(np.frombuffer(frames[: len(frames) // 2 * 2], dtype=np.int16), r).astype(np.float64)

    speech = say(text, voice)
    voiced = np.abs(speech) > 100
    speech = speech[int(np.argmax(voiced)) : voiced.size - int(np.argmax(voiced[::-1]))]
    pad = int(lead_s * 16_000)
    n = speech.size + 2 * pad
    others = np.zeros(n)
    sentences = (
        "the meeting was moved to thursday afternoon because of the weather",
        "we should buy some more bread and milk on the way home tonight",
        "he said the train was late again and nobody told the passengers why",
    )
    for k, (words, who) in enumerate(zip(sentences, ("en-gb", "en-us+f2", "en-gb-x-rp"))):
        y = say(words, who, 170)
        others += np.resize(np.roll(y / y.std(), 4000 * k), n)
    x = np.random.default_rng(1).normal(0, 20, n)
    x[pad : pad + speech.size] += speech
    x += others / others.std() * np.sqrt(np.mean(speech**2) / 10 ** (snr_db / 10))
    return np.clip(np.round(x), -32768, 32767).astype(np.int16), pad, pad + speech.size


def _voices_floor(n: int, rng: np.random.Generator) -> np.ndarray:
    """Frame energies (10 ms, dB) of other voices talking: a level that comes and goes by syllables."""
    t = np.arange(n) / 100.0
    syllables = 3.0 * np.sin(2 * np.pi * 3.3 * t) + 2.0 * np.sin(2 * np.pi * 1.7 * t + 1.0)
    return 50.0 + syllables + rng.normal(0, 1.0, n)


def test_speaker_span_keeps_the_loudest_stretch_and_not_the_other_voices_around_it():
    from isana.hmi.asr.frontend import speaker_span

    rng = np.random.default_rng(4)
    energy = _voices_floor(300, rng)  # three seconds of other voices
    energy[40:55] += 9.0  # a burst of another voice in the lead-in, 0.15 s, 9 dB up
    energy[260:270] += 10.0  # and one in the tail
    energy[120:200] = 64.0 + rng.normal(0, 1.5, 80)  # the speaker, 14 dB above the others
    energy[150:160] = 52.0  # a pause between two words
    span = speaker_span(energy)
    assert span is not None
    assert 112 <= span[0] <= 122 and 198 <= span[1] <= 208  # the command, its pause included
    quiet = energy - np.r_[np.full(120, 30.0), np.zeros(80), np.full(100, 30.0)]  # a quiet room
    assert speaker_span(quiet) is None  # the peak-relative end pointing decides there
    assert speaker_span(np.zeros(0)) is None


def test_speaker_span_leaves_steady_noise_to_the_peak_relative_rule():
    from isana.hmi.asr.frontend import speaker_span

    rng = np.random.default_rng(6)
    steady = 50.0 + rng.normal(0, 1.0, 300)  # a fan: the level outside the speech does not move
    steady[120:200] = 64.0 + rng.normal(0, 1.5, 80)
    assert speaker_span(steady) is None
    moving = _voices_floor(300, rng)
    moving[120:200] = 64.0 + rng.normal(0, 1.5, 80)
    assert speaker_span(moving) is not None


def test_speaker_span_is_relative_to_the_recording_not_its_level():
    from isana.hmi.asr.frontend import speaker_span

    rng = np.random.default_rng(5)
    energy = _voices_floor(250, rng) - 5.0
    energy[100:170] += 17.0
    span = speaker_span(energy)
    assert span is not None and span == speaker_span(energy + 20.0)  # 20 dB louder, same span


@needs_espeak
def test_speaker_span_on_real_speech_in_babble_ends_where_the_command_does():
    from isana.hmi.asr.audio import frame_energy_db
    from isana.hmi.asr.frontend import highpass, speaker_span

    close = 0
    texts = ("take me to room six oh one", "where am i", "repeat", "what is around me", "cancel", "help")
    for text in texts:
        pcm, start, end = _babble_scene(text, VOICE, 10.0)
        span = speaker_span(frame_energy_db(highpass(pcm, 250.0)))
        assert span is not None  # the other voices are within 30 dB: the rule applies
        first_s, last_s = span[0] / 100, span[1] / 100 + 0.0256
        close += abs(first_s - start / 16_000) < 0.25 and abs(last_s - end / 16_000) < 0.25
    # 5 of 6 here; first-to-last frame near the peak ended 0.5-0.8 s late on all 6 (other voices)
    assert close >= 4, close


@needs_espeak
def test_a_command_with_other_voices_before_it_is_decoded_from_the_speakers_span_only():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    new = PocketSphinxRecognizer(DESTS)
    old = PocketSphinxRecognizer(DESTS, speaker_span=False)  # first to last frame near the peak
    try:
        pcm, _start, _end = _babble_scene("repeat", VOICE, 10.0)
        heard_old = old.recognize_pcm(pcm, 16_000).heard
        got = new.recognize_pcm(pcm, 16_000)
        assert got.intent == Intent("repeat"), (got.heard, got.confidence)
        assert heard_old != "repeat"  # the other voices' lead-in became words ("route to 102")
        pcm, _start, _end = _babble_scene("cancel", VOICE, 10.0)
        assert new.recognize_pcm(pcm, 16_000).intent == Intent("cancel")
    finally:
        new.close()
        old.close()


@needs_espeak
def test_clean_speech_is_end_pointed_as_before():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.audio import frame_energy_db
    from isana.hmi.asr.frontend import highpass, speaker_span
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    new = PocketSphinxRecognizer(DESTS)
    old = PocketSphinxRecognizer(DESTS, speaker_span=False)
    try:
        for text in ("where am i", "take me to room six oh one"):
            pcm, rate = speak(text)
            assert speaker_span(frame_energy_db(highpass(to_pcm16(pcm, rate), 250.0))) is None
            a, b = new.recognize_pcm(pcm, rate), old.recognize_pcm(pcm, rate)
            assert (a.heard, a.confidence) == (b.heard, b.confidence)
    finally:
        new.close()
        old.close()


@needs_espeak
def test_the_fixed_bar_end_pointing_is_left_as_it_was():
    pytest.importorskip("pocketsphinx")
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    fixed = PocketSphinxRecognizer(DESTS, endpoint_above_floor_db=None)  # as main at cef70bd
    fixed_old = PocketSphinxRecognizer(DESTS, endpoint_above_floor_db=None, speaker_span=False)
    try:
        pcm, _start, _end = _babble_scene("repeat", VOICE, 10.0)
        a, b = fixed.recognize_pcm(pcm, 16_000), fixed_old.recognize_pcm(pcm, 16_000)
        assert (a.heard, a.confidence) == (b.heard, b.confidence)
    finally:
        fixed.close()
        fixed_old.close()
