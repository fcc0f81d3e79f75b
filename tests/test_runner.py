"""The run loop: commands at their time, speech and log sinks, a lost sensor said aloud."""

from __future__ import annotations

import time

import pytest

from isana.errors import SensorLost
from isana.guidance.speech_queue import SpeechQueue
from isana.hmi.tts import SilentSpeech
from isana.io.log import SessionLogWriter, read_log
from isana.io.mapfile import load_map
from isana.io.sources.watchdog import FrameWatchdog
from isana.pipeline import Engine
from isana.runner import SessionRunner, SpeechSink, TimedCommand
from isana.types import Command, Frame, Pose


@pytest.fixture(scope="module")
def demo_map(repo_root):
    return load_map(repo_root / "maps" / "demo" / "building.json")


def pose_frames(n: int, start_ns: int = 0):
    for i in range(n):
        stamp = start_ns + i * 33_333_333
        yield Frame(stamp, pose=Pose(17.5, 3.0, 0.0, 1, stamp))


def make_runner(demo_map, tmp_path, commands=()):
    log = SessionLogWriter(tmp_path / "run.jsonl", {"map": "demo", "source": "test"})
    speech = SpeechSink(SpeechQueue(SilentSpeech()))
    return SessionRunner(Engine(demo_map), speech=speech, log=log, commands=commands), log


def test_commands_run_at_their_time_and_are_logged(demo_map, tmp_path):
    runner, log = make_runner(demo_map, tmp_path, [
        TimedCommand(0.5, Command("where_am_i", source="key", key="w"))])
    result = runner.run(pose_frames(60))
    log.close()
    session = read_log(tmp_path / "run.jsonl")
    commands = session.of_type("command")
    assert [c["action"] for c in commands] == ["where_am_i"]
    assert commands[0]["t"] == pytest.approx(0.5, abs=0.04)
    said = [r["text"] for r in session.of_type("announce")]
    assert any(t.startswith("You are in the Lobby") for t in said)
    assert result.frames == 60


def test_a_source_that_goes_quiet_is_said_as_sensor_lost_within_a_second(demo_map, tmp_path):
    def stalling():
        yield from pose_frames(10)
        time.sleep(5.0)
        yield from pose_frames(1, 10 * 33_333_333)

    runner, log = make_runner(demo_map, tmp_path)
    watched = FrameWatchdog(stalling(), timeout_s=0.5, name="test camera")
    t0 = time.monotonic()
    with pytest.raises(SensorLost):
        runner.run(watched)
    waited = time.monotonic() - t0
    watched.close()
    log.close()
    assert waited < 1.5
    session = read_log(tmp_path / "run.jsonl")
    assert {"kind": "sensor_lost"}.items() <= session.of_type("alert")[-1].items()
    said = [r for r in session.of_type("announce") if r["text"].startswith("Camera lost")]
    assert said and said[0]["priority"] == "critical"
