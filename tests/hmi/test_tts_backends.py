"""Every speech backend for real: audio on a PulseAudio null sink, cut by stop, no terminal noise.

The null sink is started by the ``null_sink`` fixture (``pulseaudio -D --exit-idle-time=-1`` when
no server answers, then ``pactl load-module module-null-sink``); tests skip with the reason when
the machine lacks PulseAudio or a backend's program. What reached the sink is read back from its
monitor with ``parec``.
"""

from __future__ import annotations

import array
import glob
import io
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Iterator

import pytest

from isana.errors import BackendUnavailable, SpeechError
from isana.hmi.tts import (
    BACKENDS,
    EspeakSpeech,
    FallbackSpeech,
    SilentSpeech,
    TextSpeech,
    VoiceProfile,
    open_backend,
    open_with_fallback,
)

LONG = ("This is a long sentence for the interruption test, and it goes on for quite a while "
        "so that there is plenty of time to cut it off in the middle.")
LOUD = 300  # int16 peak that counts as sound


class Monitor:
    """Reads a sink's monitor with parec and remembers when sound was heard."""

    def __init__(self, source: str) -> None:
        self.proc = subprocess.Popen(
            ["parec", "-d", source, "--raw", "--format=s16le", "--rate=8000", "--channels=1",
             "--latency-msec=20"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.loud_at: list[float] = []
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        while chunk := self.proc.stdout.read(160):
            if max(abs(x) for x in array.array("h", chunk[: len(chunk) // 2 * 2])) > LOUD:
                self.loud_at.append(time.monotonic())

    def wait_for_sound(self, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not self.loud_at and time.monotonic() < deadline:
            time.sleep(0.02)
        return bool(self.loud_at)

    def close(self) -> None:
        self.proc.kill()
        self.proc.wait()
        self.thread.join(timeout=1)
        assert self.proc.stdout is not None
        self.proc.stdout.close()


@pytest.fixture
def monitors(null_sink: str) -> Iterator[list[Monitor]]:
    """Monitors of our sink and of the default sink (where a running speech-dispatcher plays)."""
    mons = [Monitor(f"{null_sink}.monitor"), Monitor("@DEFAULT_MONITOR@")]
    time.sleep(0.3)
    yield mons
    for m in mons:
        m.close()


def live_members(pgid: int) -> list[int]:
    """Pids in process group ``pgid`` that are alive (zombies awaiting their reaper excluded)."""
    pids = []
    for stat in glob.glob("/proc/[0-9]*/stat"):
        try:
            with open(stat, encoding="utf-8") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.append(int(stat.split("/")[2]))
    return pids


def wait_group_gone(pgid: int, timeout_s: float = 1.0) -> list[int]:
    """Live members left in ``pgid`` after up to ``timeout_s`` (SIGKILL lands asynchronously)."""
    deadline = time.monotonic() + timeout_s
    while (alive := live_members(pgid)) and time.monotonic() < deadline:
        time.sleep(0.01)
    return alive


def open_or_skip(name: str) -> object:
    try:
        backend = open_backend(name)
    except BackendUnavailable as err:
        pytest.skip(f"{name} is not available here: {err}")
    if name == "pyttsx3":
        backend.wait_ready()
    return backend


STOP_BUDGET_S = {"espeak": 0.2, "pyttsx3": 0.3, "speechd": 3.0}


@pytest.mark.parametrize("name", ["espeak", "pyttsx3", "speechd"])
def test_a_real_backend_is_heard_on_the_null_sink_and_stop_cuts_it(name, monitors) -> None:
    backend = open_or_skip(name)
    try:
        backend.say(LONG)
        heard = any(m.wait_for_sound(6.0) for m in monitors)
        assert heard, f"{name}: no sound reached the sink within 6 s"
        assert backend.is_speaking()
        t0 = time.monotonic()
        backend.stop()
        stop_s = time.monotonic() - t0
        assert not backend.is_speaking()
        assert stop_s < STOP_BUDGET_S[name], f"{name}: stop took {stop_s:.3f} s"
        cut_at = time.monotonic()
        time.sleep(1.0)
        late = [t - cut_at for m in monitors for t in m.loud_at if t > cut_at + 0.3]
        assert not late, f"{name}: sound went on {max(late):.2f} s after stop"
    finally:
        backend.close()


@pytest.mark.parametrize("name", ["espeak", "pyttsx3", "speechd"])
def test_a_real_backend_ends_a_short_utterance_by_itself(name, null_sink) -> None:
    backend = open_or_skip(name)
    try:
        backend.say("Okay.")
        t0 = time.monotonic()
        assert backend.is_speaking()
        while backend.is_speaking():
            assert time.monotonic() - t0 < 6.0, f"{name}: a one-word utterance never ended"
            time.sleep(0.02)
    finally:
        backend.close()


def test_espeak_reports_the_duration_it_plays_and_ends_soon_after(null_sink) -> None:
    backend = open_or_skip("espeak")
    assert isinstance(backend, EspeakSpeech)
    try:
        backend.say("Turn left in five steps.")
        duration = backend.duration_hint_s
        assert duration is not None and 0.8 < duration < 4.0
        t0 = time.monotonic()
        while backend.is_speaking():
            time.sleep(0.01)
        assert duration - 0.1 < time.monotonic() - t0 < duration + backend.tail_s + 0.3
    finally:
        backend.close()


CHILD = """
import sys, time
from isana.hmi.tts import open_backend
b = open_backend(sys.argv[1])
if sys.argv[1] == "pyttsx3":
    b.wait_ready()
b.say("Quiet on the terminal, please.")
time.sleep(0.6)
b.stop()
b.say("Again")
while b.is_speaking():
    time.sleep(0.02)
b.close()
"""


@pytest.mark.parametrize("name", ["espeak", "pyttsx3", "speechd"])
def test_child_processes_never_write_onto_the_terminal(name, null_sink) -> None:
    open_or_skip(name).close()
    done = subprocess.run([sys.executable, "-c", CHILD, name], capture_output=True, text=True,
                          timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    assert (done.stdout, done.stderr) == ("", "")


def test_stop_kills_the_whole_espeak_process_group(null_sink) -> None:
    backend = open_or_skip("espeak")
    try:
        backend.say(LONG)
        pgid = backend.pid
        assert pgid is not None and os.getpgid(pgid) == pgid  # its own group, not ours
        assert os.getpgid(pgid) != os.getpgrp()
        assert live_members(pgid)
        backend.stop()
        assert wait_group_gone(pgid) == []
    finally:
        backend.close()


def test_pyttsx3_stop_kills_its_worker_group_and_a_fresh_worker_speaks_next(null_sink) -> None:
    backend = open_or_skip("pyttsx3")
    try:
        backend.say(LONG)
        assert backend.began(timeout_s=5.0)
        old_pid = backend._worker.proc.pid
        deadline = time.monotonic() + 2.0
        while len(live_members(old_pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert len(live_members(old_pid)) >= 2  # the worker and its player
        backend.stop()
        assert wait_group_gone(old_pid) == []
        backend.say("Next.")
        assert backend.began(timeout_s=10.0)
        assert backend._worker.proc.pid != old_pid
    finally:
        backend.close()


def test_a_failing_audio_path_falls_back_to_the_transcript_and_says_so(null_sink) -> None:
    primary = EspeakSpeech(VoiceProfile(), output="pulse", sink="no_such_sink_for_isana")
    transcript = io.StringIO()
    notes: list[str] = []
    speech = FallbackSpeech(primary, TextSpeech(stream=transcript), on_fallback=notes.append)
    speech.say("Turn right at the next door.")
    deadline = time.monotonic() + 10
    while speech.is_speaking():
        assert time.monotonic() < deadline
        time.sleep(0.02)
    assert speech.failure is not None and "exit status" in speech.failure
    assert len(notes) == 1 and notes[0].startswith("Speech output failed (")
    assert "continuing with the text transcript" in notes[0]
    assert transcript.getvalue() == "Turn right at the next door.\n"  # the lost line, repeated
    speech.say("Stop.")
    assert transcript.getvalue().endswith("Stop.\n") and speech.name == "text"
    speech.close()


def test_an_unknown_espeak_voice_is_a_speech_error_naming_espeak(null_sink) -> None:
    backend = open_or_skip("espeak")
    backend.close()
    bad = EspeakSpeech(VoiceProfile(voice="xx-no-such-voice"))
    try:
        with pytest.raises(SpeechError, match="espeak-ng could not render"):
            bad.say("hello")
    finally:
        bad.close()


@pytest.mark.parametrize("name", ["espeak", "pyttsx3", "speechd"])
def test_without_an_audio_device_opening_fails_fast_with_advice(name, monkeypatch) -> None:
    if glob.glob("/dev/snd/pcmC*D*p"):
        pytest.skip("this machine has an ALSA playback device")
    monkeypatch.setenv("PULSE_SERVER", "unix:/nonexistent/isana-no-pulse")
    t0 = time.monotonic()
    with pytest.raises(BackendUnavailable, match=r"no audio output .* use the .text. speech backend"):
        open_backend(name)
    assert time.monotonic() - t0 < 5.0
    backend, why = open_with_fallback(name, transcript=io.StringIO())
    assert isinstance(backend, TextSpeech) and "no audio output" in why


def test_a_missing_program_is_reported_with_how_to_install(monkeypatch) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(BackendUnavailable, match=r"espeak-ng is not installed: 'apt install espeak-ng'"):
        open_backend("espeak")


def test_an_unknown_backend_name_lists_the_choices() -> None:
    with pytest.raises(BackendUnavailable, match="unknown speech backend 'festival'; choose one of silent"):
        open_backend("festival")
    assert set(BACKENDS) == {"silent", "text", "espeak", "speechd", "pyttsx3"}


def test_the_silent_backend_records_and_times_from_the_profile_rate() -> None:
    silent = open_backend("silent", VoiceProfile(rate_wpm=120))
    assert isinstance(silent, SilentSpeech)
    silent.say("one two")
    silent.stop()
    assert silent.said == ["one two"] and silent.stops == 1
    assert silent.duration_s("one two") == pytest.approx(0.4 + 2 * 60 / 120)


def test_the_text_backend_writes_one_flushed_line_per_utterance() -> None:
    out = io.StringIO()
    text = TextSpeech(stream=out)
    text.say("Turn left\nnow")
    text.say("Stop")
    assert out.getvalue() == "Turn left now\nStop\n"
    assert not text.is_speaking() and text.duration_s("anything") == 0.0


def test_isana_speak_with_espeak_really_interrupts(isana_cli, tmp_path, null_sink) -> None:
    open_or_skip("espeak").close()
    script = tmp_path / "s.jsonl"
    script.write_text(
        '{"t":0,"text":"Walk forward along the hallway for twenty steps","priority":"guidance"}\n'
        '{"t":0.8,"text":"Stop","priority":"critical"}\n', encoding="utf-8")
    done = isana_cli("speak", "--script", str(script), "--backend", "espeak", "--json",
                     env={"PULSE_SINK": null_sink})
    assert done.returncode == 0, done.stderr
    walk, stop = (json.loads(line) for line in done.stdout.splitlines())
    assert walk["end"] == "interrupted" and stop["end"] == "finished"
    assert walk["end_t"] == pytest.approx(stop["start_t"], abs=0.05)
    assert 0.8 <= stop["start_t"] < 1.0
    assert stop["end_t"] - stop["start_t"] > 0.3  # it was played for real


def test_speechd_takes_native_priorities_through_the_queue_and_still_cancels(monitors) -> None:
    from isana.guidance.speech_queue import SpeechQueue
    from isana.types import Announcement, Priority

    backend = open_or_skip("speechd")
    try:
        queue = SpeechQueue(backend)
        queue.offer(Announcement(LONG, Priority.GUIDANCE), 0.0)
        assert backend._priority == "text"
        time.sleep(0.5)
        queue.offer(Announcement(LONG, Priority.CRITICAL), 0.5)
        assert backend._priority == "important"
        (cut,) = queue.advance(0.6)
        assert cut.end == "interrupted"
        time.sleep(0.5)
        t0 = time.monotonic()
        queue.flush(1.1)  # an "important" message is cancelled too
        assert time.monotonic() - t0 < STOP_BUDGET_S["speechd"]
        assert not backend.is_speaking()
    finally:
        backend.close()


def test_a_cue_tone_plays_on_the_sink_and_stops(monitors) -> None:
    from isana.guidance.cane import haptic_cue, render_cue_tone
    from isana.hmi.tts.tones import TonePlayer

    try:
        player = TonePlayer()
    except BackendUnavailable as err:
        pytest.skip(str(err))
    try:
        player.play(render_cue_tone(haptic_cue(1.2), duration_s=3.0), 22050)
        assert any(m.wait_for_sound(6.0) for m in monitors), "the cue tone never reached the sink"
        assert player.is_playing()
        player.stop()
        assert not player.is_playing()
    finally:
        player.close()


def test_isana_speak_without_audio_exits_2_at_once_with_advice(isana_cli, tmp_path) -> None:
    if glob.glob("/dev/snd/pcmC*D*p"):
        pytest.skip("this machine has an ALSA playback device")
    script = tmp_path / "s.jsonl"
    script.write_text('{"t":0,"text":"Hello","priority":"info"}\n', encoding="utf-8")
    t0 = time.monotonic()
    done = isana_cli("speak", "--script", str(script), "--backend", "espeak", "--json",
                     env={"PULSE_SERVER": "unix:/nonexistent/isana-no-pulse"})
    assert time.monotonic() - t0 < 10
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.startswith("isana: espeak-ng: no audio output (no PulseAudio server answers")


def test_a_queue_keeps_going_when_audio_fails_and_speech_falls_back_to_silent(null_sink) -> None:
    from isana.guidance.speech_queue import SpeechQueue
    from isana.types import Announcement, Priority

    primary = EspeakSpeech(VoiceProfile(), output="pulse", sink="no_such_sink_for_isana")
    notes: list[str] = []
    spare = SilentSpeech()
    queue = SpeechQueue(FallbackSpeech(primary, spare, on_fallback=notes.append))
    queue.offer(Announcement("Turn right at the next door.", Priority.GUIDANCE), 0.0)
    queue.offer(Announcement("You are in the lobby.", Priority.LOCATION), 0.1)
    records = []
    t = 0.1
    while len(records) < 2 and t < 20.0:
        t += 0.05
        records += queue.advance(t)
        time.sleep(0.01)
    assert [r.end for r in records] == ["finished", "finished"]
    assert len(notes) == 1
    assert spare.said == ["Turn right at the next door.", "You are in the lobby."]
