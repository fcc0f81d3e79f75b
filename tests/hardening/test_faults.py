"""Faults during a session: killed mid-walk, speech gone, sensor silent, disk full.

Each test drives real components (the simulator, the session log writer, the speech queue)
and injects the one fault it is about.
"""

from __future__ import annotations

import io
import json
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from isana.errors import LogWriteError, SensorLost, SpeechError
from isana.hmi.tts import FallbackSpeech, SilentSpeech, TextSpeech
from isana.io.log import SessionLogWriter, read_log
from isana.io.sources.watchdog import FrameWatchdog, watch_frames
from isana.types import Frame, Pose
from tests.hardening._cli import assert_bad_input, run_cli

REPO = Path(__file__).resolve().parents[2]


# -- killed mid-session --------------------------------------------------------------------------

def _start_walk(log: Path) -> subprocess.Popen[bytes]:
    env = {k: v for k, v in os.environ.items() if k != "ISANA_DEBUG"}
    return subprocess.Popen(
        [sys.executable, "-m", "isana", "sim", "--from", "Lobby", "--to", "601", "--speed", "1",
         "--headless", "--log", str(log)],
        cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_a_session_killed_with_sigkill_leaves_a_log_that_review_accepts(tmp_path: Path) -> None:
    log = tmp_path / "killed.jsonl"
    proc = _start_walk(log)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # walk until the log holds a few seconds of poses
            if log.exists() and log.read_bytes().count(b'"type":"pose"') >= 40:
                break
            assert proc.poll() is None, "the walk ended before it could be killed"
            time.sleep(0.05)
        else:
            pytest.fail("the session wrote no poses within 60 s")
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    assert stat.S_IMODE(log.stat().st_mode) == 0o600
    lines = log.read_text(encoding="utf-8").split("\n")
    for line in lines[:-1]:  # every line but the last parses: each was flushed whole
        record = json.loads(line)
        assert {"t", "type"} <= set(record)
    result = run_cli("review", log, "--json")
    assert result.code == 0, result.stderr
    review = json.loads(result.stdout)
    assert review["arrived"] is False and review["distance_m"] > 0
    assert review["skipped_lines"] == 0


def test_ctrl_c_mid_session_exits_130_in_one_line_and_leaves_a_whole_log(tmp_path: Path) -> None:
    log = tmp_path / "interrupted.jsonl"
    env = {k: v for k, v in os.environ.items() if k != "ISANA_DEBUG"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "isana", "sim", "--from", "Lobby", "--to", "601", "--speed", "1",
         "--headless", "--log", str(log)],
        cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (log.exists() and log.read_bytes().count(b'"type":"pose"') >= 30):
            assert proc.poll() is None and time.monotonic() < deadline, "the walk did not get going"
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert [line for line in err.splitlines() if line.strip()] == ["isana: interrupted"]
    text = log.read_text(encoding="utf-8")
    assert text.endswith("\n")  # closed cleanly: no half-written line
    assert read_log(log).skipped_lines == 0 and not read_log(log).truncated


@pytest.mark.parametrize("cut_back", [2, 7, 30])
def test_a_log_cut_anywhere_in_its_last_line_is_reviewed_as_truncated(
        cut_back: int, sim_session: tuple[Path, Path], tmp_path: Path) -> None:
    data = sim_session[0].read_bytes()
    cut = tmp_path / "cut.jsonl"
    cut.write_bytes(data[: len(data) - cut_back])  # the crash hit mid-write
    log = read_log(cut)
    assert log.truncated and log.skipped_lines == 0
    assert len(log.records) == data.count(b"\n") - 2  # the header and the cut line apart
    result = run_cli("review", cut, "--json")
    assert result.code == 0 and json.loads(result.stdout)["truncated"] is True


# -- speech backend disappears ---------------------------------------------------------------------

class DyingSpeech(SilentSpeech):
    """A voice whose audio device goes away after ``lives`` utterances (a headset unplugged)."""

    name = "dying"

    def __init__(self, lives: int) -> None:
        super().__init__()
        self.lives = lives

    def say(self, text: str) -> None:
        if self.lives <= 0:
            raise SpeechError("espeak-ng: the audio device went away (Connection refused)")
        self.lives -= 1
        super().say(text)


def test_speech_failing_mid_walk_moves_to_the_transcript_says_so_and_guidance_goes_on(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from isana.session import SessionSpec, run_walk

    transcript = io.StringIO()
    notices: list[str] = []
    primary = DyingSpeech(lives=2)
    backend = FallbackSpeech(primary, TextSpeech(stream=transcript), on_fallback=notices.append)

    log = tmp_path / "walk.jsonl"
    result = run_walk(SessionSpec(from_place="Lobby", to_place="101", log_path=log, follow_route=True),
                      voice=backend)  # the session builder takes the voice: no monkeypatching
    assert result.arrived, "guidance must not stop because audio failed"
    assert len(primary.said) == 2
    assert len(notices) == 1 and "continuing with the text transcript" in notices[0]
    said_on_transcript = [line for line in transcript.getvalue().splitlines() if line.strip()]
    assert any("arrived" in line for line in said_on_transcript)
    announced = [r["text"] for r in read_log(log).of_type("announce") if r["start_t"] is not None]
    assert announced[:2] == primary.said
    assert [t for t in announced[2:] if t not in said_on_transcript] == []  # nothing lost


# -- sensor lost -----------------------------------------------------------------------------------

def _frames(n: int, then: str = "stall", release: threading.Event | None = None) -> Iterator[Frame]:
    for i in range(n):
        yield Frame(stamp_ns=i * 33_000_000, pose=Pose(float(i), 0.0, 0.0, 1, stamp_ns=i * 33_000_000))
    if then == "stall":  # the camera stops answering: a read that blocks forever
        (release or threading.Event()).wait()
    elif then == "raise":
        raise OSError("USB device disconnected")


def test_a_source_that_stops_delivering_raises_sensor_lost_within_a_second() -> None:
    release = threading.Event()
    watched = FrameWatchdog(_frames(5, release=release), timeout_s=0.8, name="RealSense D435")
    got = []
    t_stall = time.monotonic()
    with pytest.raises(SensorLost, match=r"sensor lost: RealSense D435 delivered no frame for 0\.8 s"):
        for frame in watched:
            got.append(frame)
            t_stall = time.monotonic()
    waited = time.monotonic() - t_stall
    release.set()
    assert [f.stamp_ns for f in got] == [i * 33_000_000 for i in range(5)]
    assert 0.7 <= waited < 1.0
    assert list(watched) == []  # stays ended


def test_the_watchdog_passes_every_frame_in_order_and_ends_with_the_source() -> None:
    frames = list(watch_frames(_frames(200, then="end")))
    assert [f.stamp_ns for f in frames] == [i * 33_000_000 for i in range(200)]


def test_an_error_of_the_source_reaches_the_caller_unchanged() -> None:
    with pytest.raises(OSError, match="USB device disconnected"):
        list(watch_frames(_frames(3, then="raise")))


def test_a_slow_consumer_never_trips_the_watchdog() -> None:
    n = 0
    for _ in FrameWatchdog(_frames(4, then="end"), timeout_s=0.1):
        time.sleep(0.25)  # the engine taking longer than the timeout per frame
        n += 1
    assert n == 4


def test_the_first_frame_gets_its_own_longer_limit() -> None:
    def late_start() -> Iterator[Frame]:
        time.sleep(0.4)
        yield from _frames(2, then="end")

    assert len(list(FrameWatchdog(late_start(), timeout_s=0.2, first_timeout_s=1.0))) == 2
    with pytest.raises(SensorLost, match="waiting for the first frame"):
        list(FrameWatchdog(late_start(), timeout_s=0.2, first_timeout_s=0.2))


def test_the_simulator_runs_unchanged_behind_the_watchdog() -> None:
    from isana.io.sources.simulator import SimulatorSource
    from isana.mapping.places import resolve_place
    from isana.session import load_map_or_demo
    from isana.sim.scene import Scene
    from isana.sim.walker import Walker

    smap, _ = load_map_or_demo(None)
    start = resolve_place(smap, "Lobby")

    def source() -> SimulatorSource:
        walker = Walker(smap.level(start.level), start.x_m, start.y_m, 0.0)
        return SimulatorSource(smap, Scene(()), walker, duration_s=1.0)

    plain = [(f.stamp_ns, f.pose) for f in source()]
    watched = FrameWatchdog(source())
    assert [(f.stamp_ns, f.pose) for f in watched] == plain
    assert "simulat" in watched.name.lower()


def test_a_stalled_source_under_the_cli_is_one_line_and_exit_2(monkeypatch: pytest.MonkeyPatch) -> None:
    import isana.commands.track as track_cmd

    def stalled(*args: object, **kwargs: object) -> int:
        for _ in FrameWatchdog(_frames(1), timeout_s=0.2, name="live camera"):
            pass
        return 0

    monkeypatch.setattr(track_cmd, "run", stalled)
    assert_bad_input(run_cli("track", "-"), match="sensor lost: live camera")


# -- disk full ---------------------------------------------------------------------------------------

def test_a_full_disk_at_the_start_is_reported_in_one_line(tmp_path: Path) -> None:
    line = assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--headless",
                                    "--log", "/dev/full"), "/dev/full")
    assert "No space left on device" in line and "free some disk space" in line


def test_a_disk_filling_up_mid_session_is_reported_not_ignored(tmp_path: Path) -> None:
    path = tmp_path / "walk.jsonl"
    writer = SessionLogWriter(path, {"map": "m.json", "source": "sim"})
    writer.write("pose", 0.1, x_m=1.0, y_m=2.0, yaw_rad=0.0, level=1)
    assert writer._fh is not None
    full = os.open("/dev/full", os.O_WRONLY)
    try:
        os.dup2(full, writer._fh.fileno())  # the disk is full from now on
    finally:
        os.close(full)
    with pytest.raises(LogWriteError, match=r"walk\.jsonl: could not write the session log \(No space "
                                            r"left on device\); free some disk space"):
        writer.write("pose", 0.2, x_m=1.0, y_m=2.1, yaw_rad=0.0, level=1)
    with pytest.raises(LogWriteError, match="already closed"):  # and stays reported
        writer.write("pose", 0.3, x_m=1.0, y_m=2.2, yaw_rad=0.0, level=1)
    writer.close()


def test_a_full_disk_during_a_walk_stops_the_headless_run_with_one_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from isana import session as _session

    real_open_log = _session.open_log

    def open_log_that_fills(path: Path, header: object) -> SessionLogWriter | None:
        writer = real_open_log(path, header)
        assert writer is not None
        real_write = writer.write
        calls = {"n": 0}

        def write(record_type: str, t: float, **fields: object) -> None:
            calls["n"] += 1
            if calls["n"] == 50 and writer._fh is not None:
                full = os.open("/dev/full", os.O_WRONLY)
                os.dup2(full, writer._fh.fileno())
                os.close(full)
            real_write(record_type, t, **fields)

        writer.write = write  # type: ignore[method-assign]
        return writer

    monkeypatch.setattr(_session, "open_log", open_log_that_fills)
    log = tmp_path / "walk.jsonl"
    line = assert_bad_input(run_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--log", log),
                            "walk.jsonl")
    assert "No space left on device" in line
    kept = read_log(log)  # what was written before the disk filled is intact
    assert len(kept.records) >= 40 and kept.skipped_lines == 0
