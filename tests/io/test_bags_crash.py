"""Recordings survive SIGKILL: ``isana sim --record`` is killed at a random point while it records,
``isana record recover`` makes what was written replayable, and the bag replays.

The default run kills one recording of each kind (.bag, .mcap, ROS 2 folder) at once; under
``-m slow`` twenty recordings are killed at seeded random points.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from isana.errors import BagError
from isana.io.bags import open_bag_source
from isana.io.bags.recover import partial_of, recover_bag
from tests.hardening._cli import assert_bad_input, run_cli

KINDS = ("rec.bag", "rec.mcap", "rec_folder")
ISANA = [sys.executable, "-m", "isana"]


def _written(path: Path) -> int:
    """Bytes the recording holds so far, wherever its writer puts them."""
    where = partial_of(path) if path.suffix == ".mcap" and not path.exists() else path
    if where.is_dir():
        return sum(f.stat().st_size for f in where.iterdir() if f.is_file())
    return where.stat().st_size if where.exists() else 0


def _start(folder: Path, name: str) -> tuple[subprocess.Popen[bytes], Path]:
    out = folder / name
    proc = subprocess.Popen(
        [*ISANA, "sim", "--from", "603", "--to", "616", "--headless", "--speed", "2", "--quiet",
         "--record", str(out), "--log", str(folder / f"{name}.jsonl")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    return proc, out


def _kill_while_recording(procs: list[tuple[subprocess.Popen[bytes], Path]], rng: random.Random) -> None:
    """Wait until each has written a few frames, then SIGKILL it a random moment later."""
    deadline = time.monotonic() + 120
    due: dict[int, float] = {}
    while len(due) < len(procs) or any(p.poll() is None for p, _ in procs):
        assert time.monotonic() < deadline, "recordings never started"
        now = time.monotonic()
        for i, (proc, out) in enumerate(procs):
            if i not in due and _written(out) > 1_500_000:
                due[i] = now + rng.uniform(0.0, 3.0)
            if i in due and now >= due[i] and proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            if proc.poll() is not None and i not in due:
                err = proc.stderr.read().decode() if proc.stderr else ""
                pytest.fail(f"{out.name}: the recording ended before it could be killed\n{err}")
        time.sleep(0.05)
    for proc, _ in procs:
        proc.wait()
        if proc.stderr:
            proc.stderr.close()
        assert proc.returncode == -signal.SIGKILL, proc.returncode


def _replays(out: Path) -> tuple[int, int]:
    """(frames with depth, frames with pose) the recovered bag gives."""
    depth = poses = 0
    with open_bag_source(out) as source:
        for frame in source:
            depth += frame.depth is not None
            poses += frame.pose is not None
    return depth, poses


def _opens_as_is(out: Path) -> bool:
    try:
        _replays(out)
    except BagError:
        return False
    return True


def _crash_and_recover(tmp_path: Path, names: list[str], seed: int) -> list[str]:
    rng = random.Random(seed)
    procs = [_start(tmp_path, name) for name in names]
    _kill_while_recording(procs, rng)
    failures = []
    for _, out in procs:
        assert not _opens_as_is(out)  # a killed recording is not replayable without recovery
        result = recover_bag(out)
        assert result.recovered and result.messages > 0, result
        depth, poses = _replays(out)
        if depth == 0 or poses == 0:
            failures.append(f"{out.name}: {depth} depth frames, {poses} poses after recovery")
        assert recover_bag(out).recovered is False  # a second recovery has nothing to do
    return failures


def test_a_recording_of_each_kind_killed_mid_way_replays_after_recover(tmp_path: Path) -> None:
    assert _crash_and_recover(tmp_path, list(KINDS), seed=22) == []
    bag = tmp_path / "rec.bag"
    result = subprocess.run([*ISANA, "replay", str(bag), "--headless", "--quiet",
                             "--log", str(tmp_path / "replay.jsonl")],
                            check=False, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert (os.stat(bag).st_mode & 0o777) == 0o600


@pytest.mark.slow
def test_twenty_recordings_killed_at_random_points_all_replay(tmp_path: Path) -> None:
    failures: list[str] = []
    for round_ in range(7):  # 7 rounds of 3 = 21 kills (three at a time: two cores)
        folder = tmp_path / f"round{round_}"
        folder.mkdir()
        failures += _crash_and_recover(folder, list(KINDS), seed=1000 + round_)
    assert failures == []


def test_recording_again_to_a_cut_off_mcap_keeps_the_partial_and_says_what_to_do(tmp_path: Path) -> None:
    from isana.io.bags import BagRecorder

    out = tmp_path / "walk.mcap"
    partial = partial_of(out)
    partial.mkdir()
    inner = partial / f"{partial.name}.mcap"
    inner.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 100)
    with pytest.raises(BagError, match="record recover"):
        BagRecorder(out).open()
    assert inner.read_bytes().startswith(b"\x89MCAP0\r\n")
    result = subprocess.run([*ISANA, "sim", "--from", "603", "--to", "616", "--headless", "--record",
                             str(out), "--log", str(tmp_path / "l.jsonl")],
                            check=False, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "record recover" in lines[0] and "cut off" in lines[0], lines
    assert inner.exists() and not out.exists()


def test_recover_has_nothing_to_do_on_a_whole_recording_and_refuses_an_empty_one(tmp_path: Path) -> None:
    import numpy as np

    from isana.io.bags import BagRecorder
    from isana.types import DepthFrame, Frame, Intrinsics, Pose

    intr = Intrinsics(64, 48, 50.0, 50.0, 31.5, 23.5)
    for name in ("whole.bag", "whole.mcap", "whole_folder"):
        bag = tmp_path / name
        with BagRecorder(bag) as rec:
            for i in range(3):
                ns = i * 200_000_000
                depth = DepthFrame(ns, np.full((48, 64), 1500, np.uint16), intr, 0.001)
                rec.write(Frame(stamp_ns=ns, depth=depth, pose=Pose(1.0 * i, 2.0, 0.1, 1, ns)))
        before = sorted(p.name for p in tmp_path.iterdir())
        result = run_cli("record", "recover", bag)
        assert result.code == 0 and "nothing to recover" in result.stdout, result.stderr
        assert sorted(p.name for p in tmp_path.iterdir()) == before
        assert _replays(bag) == (3, 3)
    empty = tmp_path / "cut.bag"
    empty.write_bytes(b"#ROSBAG V2.0\n" + b"\x00" * 10)
    assert_bad_input(run_cli("record", "recover", empty), empty, match="nothing to replay")
    assert_bad_input(run_cli("record", "recover", tmp_path / "none.bag"), "none.bag")
