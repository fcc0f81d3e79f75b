"""Live sources short of the hardware: a growing MCAP file, and RealSense through a stand-in module."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from isana.errors import BackendUnavailable, BagError, SensorLost
from isana.io.sources import FrameSource
from isana.io.sources.realsense import RealSenseSource, pose_from_realsense
from isana.io.sources.ros2 import MCAP_MAGIC, McapFollowSource, parse_mcap_records
from tests.io.test_bags import BagBuilder, walking_bag

NS = 1_000_000_000


class GrowingFile:
    """Feeds a finished MCAP file into ``path`` piece by piece, one piece per ``sleep`` call."""

    def __init__(self, data: bytes, path: Path, pieces: int) -> None:
        self.data, self.path = data, path
        self.cuts = [len(data) * (i + 1) // pieces for i in range(pieces)]
        self.written = 0
        self.now = 0.0

    def sleep(self, seconds: float) -> None:
        self.now += seconds
        if self.cuts:
            end = self.cuts.pop(0)
            with self.path.open("ab") as fh:
                fh.write(self.data[self.written : end])
            self.written = end

    def clock(self) -> float:
        return self.now


def recorded_mcap(tmp_path: Path) -> bytes:
    bag = walking_bag(tmp_path / "walk.mcap", seconds=2.0)
    return bag.read_bytes()


def test_mcap_records_are_parsed_only_when_complete(tmp_path: Path) -> None:
    data = recorded_mcap(tmp_path)
    assert data.startswith(MCAP_MAGIC)
    records, end = parse_mcap_records(data, len(MCAP_MAGIC))
    assert end == len(data) - len(MCAP_MAGIC) and records[-1].opcode == 2  # the footer, then the magic again
    messages = [r for r in records if r.opcode == 5]
    assert len(messages) == 10 + 10 + 61
    part, stop = parse_mcap_records(data[: len(data) // 2], len(MCAP_MAGIC))
    assert stop < len(data) // 2 + 1 and len(part) < len(records)


def test_following_a_growing_recording_gives_the_frames_a_finished_bag_gives(tmp_path: Path) -> None:
    data = recorded_mcap(tmp_path)
    live = tmp_path / "live.mcap"
    feed = GrowingFile(data, live, pieces=7)
    source = McapFollowSource(
        live, sleep=feed.sleep, clock=feed.clock, poll_s=0.01, idle_timeout_s=1.0, wait_for_file_s=1.0
    )
    assert isinstance(source, FrameSource)
    frames = list(source)
    assert feed.written == len(data)
    depth = [f for f in frames if f.depth is not None]
    assert len(depth) == 10
    assert depth[0].depth.intrinsics.fx == 50.0 and depth[0].depth.depth[5, 5] == 1000
    assert depth[0].pose.x_m == pytest.approx(0.010, abs=1e-6)  # interpolated between 30 Hz poses
    stamps = [f.stamp_ns for f in frames]
    assert stamps == sorted(stamps) and len(stamps) == 71
    assert source.depth_topic == "/camera/depth/image_rect_raw" and source.pose_topic == "/pose"


def test_a_recording_that_stops_growing_ends_after_the_idle_timeout(tmp_path: Path) -> None:
    data = recorded_mcap(tmp_path)
    live = tmp_path / "live.mcap"
    live.write_bytes(data[: len(data) // 2])  # no footer: the recorder is still running
    now = [0.0]

    def sleep(s: float) -> None:
        now[0] += s

    source = McapFollowSource(live, sleep=sleep, clock=lambda: now[0], idle_timeout_s=0.5)
    frames = list(source)
    assert any("no new data for 0.5 s" in w for w in source.stats.warnings)
    assert all(f.stamp_ns > 0 for f in frames)


def test_a_missing_or_foreign_live_file_is_a_clear_error(tmp_path: Path) -> None:
    now = [0.0]

    def sleep(s: float) -> None:
        now[0] += s

    with pytest.raises(SensorLost, match=r"did not appear within 0\.2 s"):
        list(McapFollowSource(tmp_path / "none.mcap", sleep=sleep, clock=lambda: now[0], wait_for_file_s=0.2))
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x00" * 100)
    with pytest.raises(BagError, match="not an MCAP file"):
        list(McapFollowSource(junk, sleep=sleep, clock=lambda: now[0]))


def test_live_depth_before_any_camera_info_is_skipped_and_counted(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "noinfo.mcap")
    b.image("/camera/depth/image_rect_raw", NS, np.full((48, 64), 1000, np.uint16), "16UC1")
    b.image("/camera/depth/image_rect_raw", 3 * NS, np.full((48, 64), 1000, np.uint16), "16UC1")
    b.camera_info("/camera/depth/camera_info", 5 * NS)  # arrives after the first image left the window
    data = b.write().read_bytes()
    live = tmp_path / "live.mcap"
    live.write_bytes(data)
    source = McapFollowSource(live, sleep=lambda s: None)
    frames = list(source)
    assert [f.stamp_ns for f in frames] == [3 * NS]
    assert source.stats.skipped["depth before any camera_info"] == 1


# --------------------------------------------------------------------------- RealSense


class FakeDepthFrame:
    def __init__(self, stamp_ms: float, value: int) -> None:
        self.stamp_ms, self.value = stamp_ms, value

    def __bool__(self) -> bool:
        return True

    def get_timestamp(self) -> float:
        return self.stamp_ms

    def get_data(self) -> np.ndarray:
        return np.full((48, 64), self.value, np.uint16)


class FakePoseFrame:
    def __init__(self, stamp_ms: float, x: float) -> None:
        self.stamp_ms, self.x = stamp_ms, x

    def __bool__(self) -> bool:
        return True

    def get_timestamp(self) -> float:
        return self.stamp_ms

    def get_pose_data(self) -> Any:
        # RealSense axes: x right, y up, z backward; walking forward = decreasing z
        return SimpleNamespace(
            translation=SimpleNamespace(x=0.0, y=0.0, z=-self.x),
            rotation=SimpleNamespace(x=0.0, y=0.0, z=0.0, w=1.0),
        )


class FakeFrames:
    def __init__(self, depth: FakeDepthFrame | None, pose: FakePoseFrame | None) -> None:
        self.depth, self.pose = depth, pose

    def get_depth_frame(self) -> Any:
        return self.depth

    def get_pose_frame(self) -> Any:
        return self.pose


class FakePipeline:
    def __init__(self, framesets: list[FakeFrames], fail_start: bool = False) -> None:
        self.framesets, self.fail_start, self.stopped = list(framesets), fail_start, False

    def start(self, config: Any) -> Any:
        if self.fail_start:
            raise RuntimeError("No device connected")
        intr = SimpleNamespace(width=64, height=48, fx=40.0, fy=41.0, ppx=31.0, ppy=23.0)
        stream = SimpleNamespace(as_video_stream_profile=lambda: SimpleNamespace(get_intrinsics=lambda: intr))
        sensor = SimpleNamespace(get_depth_scale=lambda: 0.001)
        device = SimpleNamespace(first_depth_sensor=lambda: sensor)
        return SimpleNamespace(get_device=lambda: device, get_stream=lambda _s: stream)

    def wait_for_frames(self, timeout_ms: int) -> FakeFrames:
        if not self.framesets:
            raise RuntimeError("Frame didn't arrive within 2000")
        return self.framesets.pop(0)

    def stop(self) -> None:
        self.stopped = True


def fake_rs(pipeline: FakePipeline) -> Any:
    enabled: list[tuple[Any, ...]] = []

    class Config:
        def enable_stream(self, *args: Any) -> None:
            enabled.append(args)

        def enable_device(self, serial: str) -> None:
            enabled.append(("device", serial))

    module = SimpleNamespace(
        pipeline=lambda: pipeline,
        config=Config,
        stream=SimpleNamespace(depth="depth", pose="pose"),
        format=SimpleNamespace(z16="z16"),
    )
    module.enabled = enabled
    return module


def test_realsense_depth_is_thinned_to_5_hz_with_pose_on_every_frame() -> None:
    sets = [
        FakeFrames(
            FakeDepthFrame(1000.0 + i * 1000 / 30, 1000 + i), FakePoseFrame(1000.0 + i * 1000 / 30, i * 0.1)
        )
        for i in range(31)
    ]
    pipeline = FakePipeline(sets)
    rs = fake_rs(pipeline)
    source = RealSenseSource(with_pose_stream=True, rs_module=rs)
    frames = []
    with pytest.raises(SensorLost, match="no frames for 2 s"):
        for f in source:
            frames.append(f)
    source.close()
    assert pipeline.stopped
    assert ("depth", 640, 480, "z16", 30) in rs.enabled and ("pose",) in rs.enabled
    assert len(frames) == 31
    with_depth = [i for i, f in enumerate(frames) if f.depth is not None]
    assert with_depth == [0, 6, 12, 18, 24, 30]
    d = frames[6].depth
    assert d.intrinsics.fx == 40.0 and d.depth_scale_m == 0.001 and d.depth[0, 0] == 1006
    assert frames[6].stamp_ns == round((1000.0 + 6 * 1000 / 30) * 1e6)
    assert frames[10].pose.x_m == pytest.approx(1.0) and frames[10].pose.y_m == pytest.approx(0.0)


def test_realsense_pose_axes_become_map_axes() -> None:
    # turned 90° left (about RealSense's up axis y): the camera now looks along its old -x
    q = SimpleNamespace(x=0.0, y=math.sin(math.pi / 4), z=0.0, w=math.cos(math.pi / 4))
    pose = pose_from_realsense(SimpleNamespace(x=-2.0, y=1.5, z=-3.0), q, 7)
    assert (pose.x_m, pose.y_m) == (3.0, 2.0)
    assert pose.yaw_rad == pytest.approx(math.pi / 2)
    assert pose.stamp_ns == 7


def test_no_camera_or_no_pyrealsense2_is_backend_unavailable() -> None:
    rs = fake_rs(FakePipeline([], fail_start=True))
    with pytest.raises(BackendUnavailable, match="no RealSense camera could be started"):
        list(RealSenseSource(rs_module=rs))
    try:
        import pyrealsense2  # type: ignore[import-not-found]  # noqa: F401
    except ImportError:
        with pytest.raises(BackendUnavailable, match=r"pip install 'isana\[realsense\]'"):
            RealSenseSource()


def test_a_damaged_live_recording_gives_frames_or_one_isana_error(tmp_path: Path) -> None:
    import random

    from isana.errors import IsanaError

    data = walking_bag(tmp_path / "w.mcap", seconds=0.6).read_bytes()
    rng = random.Random(3)
    for _ in range(40):
        damaged = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        if rng.random() < 0.3:
            damaged = damaged[: rng.randrange(len(damaged))]
        live = tmp_path / "live.mcap"
        live.write_bytes(bytes(damaged))
        now = [0.0]

        def sleep(s: float, now: list[float] = now) -> None:
            now[0] += s

        try:
            frames = list(
                McapFollowSource(live, sleep=sleep, clock=lambda now=now: now[0], idle_timeout_s=0.2)
            )
        except IsanaError as err:
            assert "\n" not in str(err)
            continue
        assert [f.stamp_ns for f in frames] == sorted(f.stamp_ns for f in frames)


def test_live_source_names_choose_the_backend_or_say_what_is_expected(tmp_path: Path) -> None:
    from isana.errors import UsageError
    from isana.io.sources import open_live_source
    from isana.io.sources.live import parse_live_spec

    assert parse_live_spec("live") == ("realsense", None)
    assert parse_live_spec("live:realsense:123") == ("realsense", "123")
    assert parse_live_spec("live:ros2:/tmp/a.mcap") == ("ros2", "/tmp/a.mcap")
    assert parse_live_spec("live:bridge:ws://robot:9090") == ("bridge", "ws://robot:9090")
    with pytest.raises(UsageError, match="live source kind 'kinect' is not one of bridge, realsense, ros2"):
        parse_live_spec("live:kinect")
    with pytest.raises(UsageError, match="live:ros2 needs the MCAP file"):
        open_live_source("live:ros2")
    source = open_live_source(f"live:ros2:{tmp_path / 'x.mcap'}")
    assert isinstance(source, McapFollowSource) and source.path == tmp_path / "x.mcap"


def tf_recording(tmp_path: Path, with_map: bool = True) -> bytes:
    """A live-style MCAP: static base_footprint→camera_link, odometry at 20 Hz, map→odom from 0.5 s, depth."""
    b = BagBuilder(tmp_path / "tf.mcap")
    b.tf(NS, [("base_footprint", "camera_link", 0.0, 0.0, 0.0)], static=True)
    for i in range(41):
        t = NS + i * 50_000_000
        b.tf(t, [("odom", "base_footprint", 0.05 * i, 0.0, 0.0)])
        if with_map and i >= 10 and i % 10 == 0:
            b.tf(t, [("map", "odom", 10.0, 5.0, math.pi / 2)])
        if i % 4 == 0:
            b.image(
                "/camera/depth/image_rect_raw", t + 5_000_000, np.full((48, 64), 1000, np.uint16), "16UC1"
            )
            b.camera_info("/camera/depth/camera_info", t + 5_000_000)
    return b.write().read_bytes()


def test_the_follower_takes_poses_from_a_tf_chain_preferring_the_map(tmp_path: Path) -> None:
    live = tmp_path / "live.mcap"
    live.write_bytes(tf_recording(tmp_path))
    source = McapFollowSource(live, sleep=lambda s: None)
    frames = list(source)
    assert source.tf is not None and source.tf.label == "map→odom→base_footprint"
    poses = [f.pose for f in frames if f.pose is not None]
    # until AMCL's first map→odom (at 0.5 s) the chain cannot be composed: no pose yet
    assert poses[0].stamp_ns >= NS + 500_000_000
    last = poses[-1]
    # odom x = 2.0 m, turned 90° into the map and moved to (10, 5)
    assert (last.x_m, last.y_m) == pytest.approx((10.0, 7.0)) and last.yaw_rad == pytest.approx(math.pi / 2)
    depth = [f for f in frames if f.depth is not None]
    assert depth and all(f.pose is not None for f in depth)
    assert source.stats.skipped["depth frame without a pose"] >= 1  # the images before the map chain
    assert "/tf map→odom→base_footprint" in source.describe()


def test_named_frames_and_an_odometry_only_chain(tmp_path: Path) -> None:
    live = tmp_path / "live.mcap"
    live.write_bytes(tf_recording(tmp_path, with_map=False))
    source = McapFollowSource(live, sleep=lambda s: None)
    poses = [f.pose for f in source if f.pose is not None]
    assert source.tf.label == "odom→base_footprint"  # settled on odometry after a second of /tf
    assert poses[-1].x_m == pytest.approx(2.0)
    named = McapFollowSource(live, pose_frames="odom,camera_link", sleep=lambda s: None)
    assert [f.pose.x_m for f in named if f.depth is None][:2] == pytest.approx([0.0, 0.05])
    with pytest.raises(BagError, match="expected PARENT,CHILD"):
        McapFollowSource(live, pose_frames="odom")
