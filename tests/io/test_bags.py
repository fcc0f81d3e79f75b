"""Reading and writing bags: real bags written into tmp_path with rosbags' own writers."""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from isana.errors import BagError
from isana.io.bags import (
    BagRecorder,
    decode_depth,
    open_bag_source,
    pose_from_transform,
)
from isana.types import DepthFrame, Frame, Intrinsics, Pose

NS = 1_000_000_000
K = Intrinsics(64, 48, 50.0, 50.0, 31.5, 23.5)

# --------------------------------------------------------------------------- bag writing helpers


class BagBuilder:
    """Messages for a bag of one flavour (ROS1 .bag, ROS 2 sqlite3 folder, ROS 2 MCAP folder or file)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.ros1 = path.suffix == ".bag"
        self.store = get_typestore(Stores.ROS1_NOETIC if self.ros1 else Stores.ROS2_HUMBLE)
        if "tf2_msgs/msg/TFMessage" not in self.store.types:  # noetic's store lacks tf2_msgs
            self.store.register(
                get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
            )
        self.messages: list[tuple[str, str, int, Any]] = []

    def t(self, name: str) -> Any:
        return self.store.types[name]

    def header(self, stamp_ns: int, frame_id: str) -> Any:
        stamp = self.t("builtin_interfaces/msg/Time")(sec=stamp_ns // NS, nanosec=stamp_ns % NS)
        if self.ros1:
            return self.t("std_msgs/msg/Header")(seq=0, stamp=stamp, frame_id=frame_id)
        return self.t("std_msgs/msg/Header")(stamp=stamp, frame_id=frame_id)

    def add(self, topic: str, msgtype: str, log_ns: int, msg: Any) -> None:
        self.messages.append((topic, msgtype, log_ns, msg))

    def image(
        self,
        topic: str,
        stamp_ns: int,
        array: np.ndarray,
        encoding: str,
        *,
        log_ns: int | None = None,
        bigendian: bool = False,
        data: np.ndarray | None = None,
    ) -> None:
        arr = np.ascontiguousarray(array)
        if bigendian:
            arr = arr.astype(arr.dtype.newbyteorder(">"))
        raw = np.frombuffer(arr.tobytes(), dtype=np.uint8) if data is None else data
        msg = self.t("sensor_msgs/msg/Image")(
            header=self.header(stamp_ns, "camera_depth_optical_frame"),
            height=arr.shape[0],
            width=arr.shape[1],
            encoding=encoding,
            is_bigendian=int(bigendian),
            step=arr.shape[1] * arr.dtype.itemsize,
            data=raw,
        )
        self.add(topic, "sensor_msgs/msg/Image", stamp_ns if log_ns is None else log_ns, msg)

    def compressed(self, topic: str, stamp_ns: int, payload: bytes, fmt: str) -> None:
        msg = self.t("sensor_msgs/msg/CompressedImage")(
            header=self.header(stamp_ns, "camera_depth_optical_frame"),
            format=fmt,
            data=np.frombuffer(payload, dtype=np.uint8),
        )
        self.add(topic, "sensor_msgs/msg/CompressedImage", stamp_ns, msg)

    def camera_info(self, topic: str, stamp_ns: int, intr: Intrinsics = K) -> None:
        k = np.array([intr.fx, 0, intr.cx, 0, intr.fy, intr.cy, 0, 0, 1], dtype=np.float64)
        p = np.array([intr.fx, 0, intr.cx, 0, 0, intr.fy, intr.cy, 0, 0, 0, 1, 0], dtype=np.float64)
        roi = self.t("sensor_msgs/msg/RegionOfInterest")(
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        mats = (
            {"D": np.zeros(5), "K": k, "R": np.eye(3).ravel(), "P": p}
            if self.ros1
            else {"d": np.zeros(5), "k": k, "r": np.eye(3).ravel(), "p": p}
        )
        msg = self.t("sensor_msgs/msg/CameraInfo")(
            header=self.header(stamp_ns, "camera_depth_optical_frame"),
            height=intr.height_px,
            width=intr.width_px,
            distortion_model="plumb_bob",
            binning_x=0,
            binning_y=0,
            roi=roi,
            **mats,
        )
        self.add(topic, "sensor_msgs/msg/CameraInfo", stamp_ns, msg)

    def _pose(self, x: float, y: float, yaw: float, z: float = 0.0) -> Any:
        return self.t("geometry_msgs/msg/Pose")(
            position=self.t("geometry_msgs/msg/Point")(x=x, y=y, z=z),
            orientation=self.t("geometry_msgs/msg/Quaternion")(
                x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
            ),
        )

    def pose_stamped(  # noqa: PLR0917 - a message's fields, in order
        self,
        topic: str,
        stamp_ns: int,
        x: float,
        y: float,
        yaw: float = 0.0,
        frame_id: str = "map",
        log_ns: int | None = None,
    ) -> None:
        msg = self.t("geometry_msgs/msg/PoseStamped")(
            header=self.header(stamp_ns, frame_id), pose=self._pose(x, y, yaw)
        )
        self.add(topic, "geometry_msgs/msg/PoseStamped", stamp_ns if log_ns is None else log_ns, msg)

    def odometry(self, topic: str, stamp_ns: int, x: float, y: float, yaw: float = 0.0) -> None:
        pwc = self.t("geometry_msgs/msg/PoseWithCovariance")(
            pose=self._pose(x, y, yaw), covariance=np.zeros(36)
        )
        twist = self.t("geometry_msgs/msg/TwistWithCovariance")(
            twist=self.t("geometry_msgs/msg/Twist")(
                linear=self.t("geometry_msgs/msg/Vector3")(x=0.0, y=0.0, z=0.0),
                angular=self.t("geometry_msgs/msg/Vector3")(x=0.0, y=0.0, z=0.0),
            ),
            covariance=np.zeros(36),
        )
        msg = self.t("nav_msgs/msg/Odometry")(
            header=self.header(stamp_ns, "odom"), child_frame_id="base_link", pose=pwc, twist=twist
        )
        self.add(topic, "nav_msgs/msg/Odometry", stamp_ns, msg)

    def tf(
        self, stamp_ns: int, links: Iterable[tuple[str, str, float, float, float]], static: bool = False
    ) -> None:
        transforms = []
        for parent, child, x, y, yaw in links:
            transforms.append(
                self.t("geometry_msgs/msg/TransformStamped")(
                    header=self.header(stamp_ns, parent),
                    child_frame_id=child,
                    transform=self.t("geometry_msgs/msg/Transform")(
                        translation=self.t("geometry_msgs/msg/Vector3")(x=x, y=y, z=0.0),
                        rotation=self.t("geometry_msgs/msg/Quaternion")(
                            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
                        ),
                    ),
                )
            )
        msg = self.t("tf2_msgs/msg/TFMessage")(transforms=transforms)
        self.add("/tf_static" if static else "/tf", "tf2_msgs/msg/TFMessage", stamp_ns, msg)

    def write(self) -> Path:
        types = {}
        for topic, msgtype, _, _ in self.messages:
            types.setdefault(topic, msgtype)
        ordered = sorted(self.messages, key=lambda m: m[2])
        if self.ros1:
            with Writer1(self.path) as writer:
                conns = {t: writer.add_connection(t, m, typestore=self.store) for t, m in types.items()}
                for topic, msgtype, log_ns, msg in ordered:
                    writer.write(conns[topic], log_ns, self.store.serialize_ros1(msg, msgtype))
            return self.path
        single = self.path.suffix == ".mcap"
        plugin = StoragePlugin.MCAP if single or self.path.name.endswith("_mcap") else StoragePlugin.SQLITE3
        target = self.path.with_name(self.path.stem + "_dir") if single else self.path
        with Writer2(target, version=8, storage_plugin=plugin) as writer:
            conns = {t: writer.add_connection(t, m, typestore=self.store) for t, m in types.items()}
            for topic, msgtype, log_ns, msg in ordered:
                writer.write(conns[topic], log_ns, self.store.serialize_cdr(msg, msgtype))
        if single:
            (target / f"{target.name}.mcap").rename(self.path)
        return self.path


def depth_image(value_mm: int, shape: tuple[int, int] = (48, 64)) -> np.ndarray:
    img = np.full(shape, value_mm, dtype=np.uint16)
    img[0, 0] = 0
    return img


def walking_bag(
    path: Path, *, seconds: float = 2.0, depth_hz: float = 5.0, pose_hz: float = 30.0, start_ns: int = 10 * NS
) -> Path:
    """Depth at 5 Hz, camera info, PoseStamped at 30 Hz in frame 'map' walking x = t at 1 m/s."""
    b = BagBuilder(path)
    n_pose = int(seconds * pose_hz) + 1
    for i in range(n_pose):
        t = start_ns + round(i * NS / pose_hz)
        b.pose_stamped("/pose", t, (t - start_ns) / NS, 2.0, 0.5)
    n_depth = int(seconds * depth_hz)
    for i in range(n_depth):
        # depth stamps fall between pose stamps (offset 10 ms) so interpolation matters
        t = start_ns + round(i * NS / depth_hz) + 10_000_000
        b.image("/camera/depth/image_rect_raw", t, depth_image(1000 + i), "16UC1")
        b.camera_info("/camera/depth/camera_info", t)
    return b.write()


FLAVOURS = ["walk.bag", "walk_db3", "walk_mcap", "walk.mcap"]

# --------------------------------------------------------------------------- reading


@pytest.mark.parametrize("name", FLAVOURS)
def test_depth_and_pose_are_read_from_every_bag_flavour(tmp_path: Path, name: str) -> None:
    bag = walking_bag(tmp_path / name)
    with open_bag_source(bag) as source:
        frames = list(source)
        text = source.describe()
    depth_frames = [f for f in frames if f.depth is not None]
    assert len(depth_frames) == 10
    assert "depth from /camera/depth/image_rect_raw" in text and "pose from /pose" in text
    first = depth_frames[0]
    assert first.depth.intrinsics == K
    assert first.depth.depth_scale_m == 0.001
    assert first.depth.depth.dtype == np.uint16 and first.depth.depth[5, 5] == 1000
    # pose interpolated at the depth stamp: x = t since start at 1 m/s
    assert first.pose is not None
    assert first.pose.x_m == pytest.approx(0.010, abs=1e-6)
    assert first.pose.yaw_rad == pytest.approx(0.5)
    stamps = [f.stamp_ns for f in frames]
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
    assert sum(1 for f in frames if f.depth is None) == 61  # every pose message as a pose-only frame
    assert source.expected_frames == 10 + 61 == len(frames)


def test_depth_only_frames_when_pose_frames_are_not_wanted(tmp_path: Path) -> None:
    bag = walking_bag(tmp_path / "walk.bag")
    with open_bag_source(bag, include_pose_frames=False) as source:
        frames = list(source)
    assert len(frames) == 10 and all(f.depth is not None and f.pose is not None for f in frames)


@pytest.mark.parametrize(
    ("encoding", "dtype", "scale"),
    [("16UC1", np.uint16, 0.001), ("mono16", np.uint16, 0.001), ("32FC1", np.float32, 1.0)],
)
@pytest.mark.parametrize("bigendian", [False, True])
def test_depth_encodings_decode_to_metres_per_unit(
    tmp_path: Path, encoding: str, dtype: type, scale: float, bigendian: bool
) -> None:
    b = BagBuilder(tmp_path / "enc.bag")
    value = 1.5 if dtype is np.float32 else 1500
    img = np.full((48, 64), value, dtype=dtype)
    if dtype is np.float32:
        img[0, 0] = np.nan
    b.image("/depth", NS, img, encoding, bigendian=bigendian)
    b.camera_info("/camera_info", NS)
    with open_bag_source(b.write()) as source:
        (frame,) = list(source)
    assert frame.depth.depth_scale_m == scale
    assert frame.depth.depth.dtype == dtype
    assert float(frame.depth.depth[10, 10]) * scale == pytest.approx(1.5)
    if dtype is np.float32:
        assert frame.depth.depth[0, 0] == 0.0  # NaN = no return
    assert frame.pose is None


def test_png_compressed_depth_plain_and_compressed_depth_transport(tmp_path: Path) -> None:
    img = depth_image(2345)
    ok, png = cv2.imencode(".png", img)
    assert ok
    b = BagBuilder(tmp_path / "png.bag")
    b.compressed(
        "/camera/depth/image_raw/compressedDepth",
        NS,
        struct.pack("<iff", 0, 0.0, 0.0) + png.tobytes(),
        "16UC1; compressedDepth png",
    )
    b.compressed("/camera/depth/image_raw/compressed", 2 * NS, png.tobytes(), "16UC1; png compressed")
    b.camera_info("/camera/depth/camera_info", NS)
    bag = b.write()
    for topic in ("/camera/depth/image_raw/compressedDepth", "/camera/depth/image_raw/compressed"):
        with open_bag_source(bag, depth_topic=topic) as source:
            (frame,) = list(source)
        assert np.array_equal(frame.depth.depth, img)
        assert frame.depth.depth_scale_m == 0.001


def test_camera_info_of_another_size_scales_the_intrinsics(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "half.bag")
    b.image("/depth", NS, np.full((24, 32), 900, np.uint16), "16UC1")
    b.camera_info("/camera_info", NS)
    with open_bag_source(b.write()) as source:
        (frame,) = list(source)
    assert frame.depth.intrinsics == Intrinsics(32, 24, 25.0, 25.0, 15.75, 11.75)


def test_colour_image_topics_are_not_taken_for_depth(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "rgb.bag")
    b.image("/camera/color/image_raw", NS, np.zeros((48, 64), np.uint8), "mono8")
    b.pose_stamped("/pose", NS, 1.0, 2.0)
    with open_bag_source(b.write()) as source:
        assert source.depth_topic is None
        assert [f.pose.x_m for f in source] == [1.0]


def test_a_named_topic_with_an_unknown_encoding_is_a_clear_error(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "rgb.bag")
    b.image("/camera/color/image_raw", NS, np.zeros((48, 64), np.uint8), "mono8")
    bag = b.write()
    with pytest.raises(BagError, match="unknown encoding 'mono8'; expected 16UC1, mono16, 32FC1"):
        open_bag_source(bag, depth_topic="/camera/color/image_raw")


def test_missing_topics_are_named_with_the_topics_present(tmp_path: Path) -> None:
    bag = walking_bag(tmp_path / "walk.bag", seconds=0.4)
    with pytest.raises(
        BagError,
        match=r"depth topic '/nope' is not in the bag; image topics: "
        r"/camera/depth/image_rect_raw \(sensor_msgs/msg/Image\)",
    ):
        open_bag_source(bag, depth_topic="/nope")
    with pytest.raises(BagError, match=r"pose topic '/odom' is not in the bag; pose topics: /pose"):
        open_bag_source(bag, pose_topic="/odom")
    with pytest.raises(
        BagError, match=r"pose topic '/camera/depth/camera_info' is sensor_msgs/msg/CameraInfo"
    ):
        open_bag_source(bag, pose_topic="/camera/depth/camera_info")
    with pytest.raises(BagError, match="no /tf messages"):
        open_bag_source(bag, pose_frames="map,base_link")


def test_a_bag_with_neither_depth_nor_pose_lists_its_topics(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "info.bag")
    b.camera_info("/camera_info", NS)
    with pytest.raises(
        BagError, match=r"no depth image and no pose topic found; topics present: /camera_info"
    ):
        open_bag_source(b.write())


def test_depth_without_camera_info_is_refused(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "noinfo.bag")
    b.image("/depth", NS, depth_image(1000), "16UC1")
    with pytest.raises(BagError, match="has no sensor_msgs/msg/CameraInfo topic"):
        open_bag_source(b.write())


def test_bad_paths_and_corrupt_files_are_clear_bag_errors(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="no such bag"):
        open_bag_source(tmp_path / "missing.bag")
    folder = tmp_path / "not_a_bag"
    folder.mkdir()
    (folder / "notes.txt").write_text("hello")
    with pytest.raises(BagError, match=r"is a folder but not a ROS 2 bag \(no metadata.yaml inside\)"):
        open_bag_source(folder)
    (tmp_path / "x.txt").write_text("hello")
    with pytest.raises(BagError, match=r"unknown bag file type '\.txt'"):
        open_bag_source(tmp_path / "x.txt")
    (tmp_path / "empty.bag").write_bytes(b"")
    with pytest.raises(BagError, match="the file is empty"):
        open_bag_source(tmp_path / "empty.bag")
    (tmp_path / "junk.bag").write_bytes(b"this is not a bag at all" * 100)
    with pytest.raises(BagError, match="not a readable bag"):
        open_bag_source(tmp_path / "junk.bag")
    (tmp_path / "junk.mcap").write_bytes(b"\x00" * 500)
    with pytest.raises(BagError, match="not a readable bag"):
        open_bag_source(tmp_path / "junk.mcap")


@pytest.mark.parametrize(
    ("name", "hint"), [("cut.bag", "isana record recover .*cut.bag"),
                       ("cut.mcap", "isana record recover .*cut.mcap")]
)
@pytest.mark.parametrize("keep", [0.3, 0.9])
def test_a_bag_cut_off_while_recording_is_refused_with_the_repair_command(
    tmp_path: Path, name: str, hint: str, keep: float
) -> None:
    bag = walking_bag(tmp_path / name)
    data = bag.read_bytes()
    bag.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(BagError, match=f"not a readable bag .*; .*{hint}"):
        open_bag_source(bag)


@pytest.mark.parametrize("name", ["cut.bag", "cut.mcap"])
@pytest.mark.parametrize("keep", [0.3, 0.9])
def test_a_recording_cut_anywhere_recovers_to_what_came_before_the_cut(
    tmp_path: Path, name: str, keep: float
) -> None:
    from isana.io.bags.recover import recover_bag

    bag = tmp_path / name
    with BagRecorder(bag) as rec:
        for i in range(10):
            ns = 10 * NS + i * NS // 5
            rec.write(Frame(stamp_ns=ns, depth=DepthFrame(ns, depth_image(1000 + i), K, 0.001),
                            pose=Pose(i * 0.2, 2.0, 0.5, 0, ns)))
    with open_bag_source(bag) as source:
        whole = [(f.stamp_ns, f.pose) for f in source]
    data = bag.read_bytes()
    bag.write_bytes(data[: int(len(data) * keep)])
    assert recover_bag(bag).recovered
    with open_bag_source(bag) as source:
        kept = [(f.stamp_ns, f.pose) for f in source]
    assert len(kept) >= int(keep * 10) - 1  # at most the frame being written is lost
    assert kept == whole[: len(kept)]  # what came before the cut, nothing invented


def test_a_ros2_database_cut_at_the_end_keeps_the_frames_before_the_cut(tmp_path: Path) -> None:
    bag = walking_bag(tmp_path / "cut_db3", seconds=4.0)
    db = bag / "cut_db3.db3"
    data = db.read_bytes()
    db.write_bytes(data[: int(len(data) * 0.999)])
    try:
        source = open_bag_source(bag)
    except BagError as err:  # the cut hit the pages read first
        assert "ros2 bag reindex cut_db3" in str(err)
        return
    with source:
        frames = list(source)
    assert source.stats.truncated and 0 < len(frames) < 141
    assert "reading stopped early, the bag is truncated or corrupt" in source.stats.warnings[0]


def test_corrupt_depth_messages_are_skipped_and_counted(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "bad.bag")
    b.image("/depth", NS, depth_image(1000), "16UC1")
    b.image("/depth", 2 * NS, depth_image(1000), "16UC1", data=np.zeros(10, np.uint8))
    b.image("/depth", 3 * NS, depth_image(1200), "16UC1")
    b.camera_info("/camera_info", NS)
    with open_bag_source(b.write()) as source:
        frames = list(source)
    assert [f.stamp_ns for f in frames] == [NS, 3 * NS]
    assert source.stats.skipped["depth image data too short"] == 1
    assert source.stats.as_dict()["frames_skipped"] == 1


def test_depth_frames_without_a_pose_nearby_are_skipped_and_counted(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "late.bag")
    for i in range(3):
        b.image("/depth", NS + i * NS, depth_image(1000), "16UC1")
    b.camera_info("/camera_info", NS)
    for i in range(10):
        b.pose_stamped("/pose", 3 * NS + i * 100_000_000, 1.0, 0.0)
    with open_bag_source(b.write()) as source:
        frames = list(source)
    assert sum(f.depth is not None for f in frames) == 1  # only the one at 3 s has a pose
    assert source.stats.skipped["depth frame without a pose"] == 2


def test_non_monotonic_stamps_are_sorted_for_poses_and_skipped_for_depth(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "order.bag")
    stamps = [1, 3, 2, 4, 5]
    for k, s in enumerate(stamps):
        b.pose_stamped("/pose", s * NS, float(s), 0.0, log_ns=(k + 1) * NS)
    for k, s in enumerate([1, 3, 2, 4]):
        b.image("/depth", s * NS, depth_image(1000 + s), "16UC1", log_ns=(k + 1) * NS + 1)
    b.camera_info("/camera_info", NS)
    with open_bag_source(b.write()) as source:
        frames = list(source)
    out = [f.stamp_ns for f in frames]
    assert out == sorted(out) and len(out) == len(set(out))
    assert [f.pose.x_m for f in frames] == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert source.stats.skipped["depth stamp not after the previous frame"] == 1
    assert any("not in order" in w for w in source.stats.warnings)


def test_zero_header_stamps_fall_back_to_record_times(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "nostamp.bag")
    for i in range(3):
        b.pose_stamped("/pose", 0, float(i), 0.0, log_ns=(i + 1) * NS)
    with open_bag_source(b.write()) as source:
        frames = list(source)
        assert "record times" in source.describe()
    assert [f.stamp_ns for f in frames] == [NS, 2 * NS, 3 * NS]


# --------------------------------------------------------------------------- choosing the pose source


def test_a_map_frame_pose_is_preferred_to_odometry_and_tf(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "choice.bag")
    for i in range(5):
        t = NS + i * 100_000_000
        b.odometry("/odom", t, 10.0 + i, 0.0)
        b.pose_stamped("/localized", t, 20.0 + i, 0.0, frame_id="map")
        b.tf(t, [("odom", "base_link", 30.0 + i, 0.0, 0.0)])
    with open_bag_source(b.write()) as source:
        text = source.describe()
        xs = [f.pose.x_m for f in source]
    assert source.pose_source.startswith("/localized")
    assert xs[0] == 20.0
    assert "other pose sources: /odom (odometry in frame 'odom'); /tf odom→base_link" in text


def test_odometry_is_preferred_to_a_tf_chain_and_a_chain_can_be_named(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "odom_mcap")
    b.tf(NS, [("base_footprint", "base_link", 0.1, 0.0, 0.0)], static=True)
    for i in range(5):
        t = NS + i * 100_000_000
        b.odometry("/odom", t, 10.0 + i, 0.0)
        b.tf(t, [("odom", "base_footprint", 30.0 + i, 0.0, math.pi / 2)])
    bag = b.write()
    with open_bag_source(bag) as source:
        assert source.pose_source.startswith("/odom")
        assert [f.pose.x_m for f in source][:2] == [10.0, 11.0]
    with open_bag_source(bag, pose_frames=("odom", "base_link")) as source:
        frames = list(source)
    # the static 0.1 m offset along base_footprint's x, which faces +y in odom
    assert frames[0].pose.x_m == pytest.approx(30.0)
    assert frames[0].pose.y_m == pytest.approx(0.1)
    assert frames[0].pose.yaw_rad == pytest.approx(math.pi / 2)
    assert len(frames) == 5
    with pytest.raises(
        BagError,
        match="no /tf chain from 'map' to 'base_link'; frames in /tf: base_footprint, base_link, odom",
    ):
        open_bag_source(bag, pose_frames="map,base_link")
    with pytest.raises(BagError, match="is static only"):
        open_bag_source(bag, pose_frames="base_footprint,base_link")


def test_the_longest_tf_chain_composes_a_slow_map_link_with_fast_odometry(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "chain_db3")
    for i in range(21):
        t = NS + i * 50_000_000
        b.tf(t, [("odom", "base_link", 0.05 * i, 0.0, 0.0)])
        if i % 10 == 0:
            b.tf(t, [("map", "odom", 5.0, 1.0, math.pi)])
    with open_bag_source(b.write()) as source:
        frames = list(source)
        assert source.pose_source == "/tf map→odom→base_link"
    assert len(frames) == 21
    last = frames[-1].pose
    assert last.x_m == pytest.approx(5.0 - 1.0) and last.y_m == pytest.approx(1.0)
    assert abs(last.yaw_rad) == pytest.approx(math.pi)


def test_ground_truth_is_preferred_among_equal_pose_topics(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "gt.bag")
    for i in range(3):
        b.pose_stamped("ORB-SLAM", NS + i * NS, 1.0, 0.0, frame_id="world")
        b.pose_stamped("groundtruth", NS + i * NS, 2.0, 0.0, frame_id="world")
    with open_bag_source(b.write()) as source:
        assert source.pose_source.startswith("groundtruth")
        assert "ORB-SLAM" in source.describe()


def test_a_level_in_the_map_frame_name_becomes_the_pose_level(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "level.bag")
    b.pose_stamped("/pose", NS, 1.0, 0.0, frame_id="map_level_6")
    with open_bag_source(b.write()) as source:
        (frame,) = list(source)
    assert frame.pose.level == 6


# --------------------------------------------------------------------------- the public bags


@pytest.mark.parametrize(
    ("name", "topic", "expected"),
    [
        ("evo_tf_example.bag", "/tf odom→base_footprint→base_link", 517),
        ("evo_tf_example_ros2", "/tf odom→base_footprint→base_link", 517),
        ("evo_nav2_turtlebot.mcap", "/amcl_pose (pose in frame 'map')", 135),
        ("evo_ROS_example.bag", "groundtruth (pose in frame 'groundtruth')", 12765),
    ],
)
def test_the_public_bags_read_pose_only_with_a_pose_per_message(
    shared_data: Path, name: str, topic: str, expected: int
) -> None:
    with open_bag_source(shared_data / "rosbags" / name) as source:
        frames = list(source)
        assert source.pose_source == topic
        assert source.stats.frames_skipped == 0
    assert len(frames) == expected
    assert all(f.depth is None and f.pose is not None for f in frames)
    stamps = [f.stamp_ns for f in frames]
    assert stamps == sorted(stamps)


def test_ros1_and_ros2_copies_of_the_tf_example_give_the_same_poses(shared_data: Path) -> None:
    with (
        open_bag_source(shared_data / "rosbags" / "evo_tf_example.bag") as a,
        open_bag_source(shared_data / "rosbags" / "evo_tf_example_ros2") as b,
    ):
        pa, pb = [f.pose for f in a], [f.pose for f in b]
    assert pa == pb


def test_the_nav2_bag_reads_odometry_and_the_map_chain_on_request(shared_data: Path) -> None:
    bag = shared_data / "rosbags" / "evo_nav2_turtlebot.mcap"
    with open_bag_source(bag, pose_topic="/odom") as source:
        odom = list(source)
    assert len(odom) == 2639
    assert odom[0].pose.x_m == pytest.approx(-2.80, abs=0.01) and odom[-1].pose.x_m == pytest.approx(
        0.21, abs=0.01
    )
    with open_bag_source(bag, pose_frames="map,base_footprint") as source:
        chain = list(source)
    assert len(chain) >= 0.95 * 2639


# --------------------------------------------------------------------------- recording


def sim_like_frames(n: int = 31) -> list[Frame]:
    frames = []
    for i in range(n):
        stamp = round(i * NS / 30)
        pose = Pose(0.1 * i, -2.0, 0.3, 2, stamp, 0.0, math.radians(10))
        depth = None
        if i % 6 == 0:
            img = np.arange(48 * 64, dtype=np.uint16).reshape(48, 64) + i
            depth = DepthFrame(stamp, img, K, 0.001)
        frames.append(Frame(stamp, depth, pose))
    return frames


@pytest.mark.parametrize("name", ["rec.bag", "rec.mcap", "rec_folder"])
def test_a_recording_reads_back_as_the_frames_that_were_written(tmp_path: Path, name: str) -> None:
    frames = sim_like_frames()
    with BagRecorder(tmp_path / name) as rec:
        for f in frames:
            rec.write(f)
    assert (rec.depth_written, rec.poses_written) == (6, 31)
    with open_bag_source(tmp_path / name) as source:
        back = list(source)
        assert source.pose_source == "/pose (pose in frame 'map_level_2')"
    assert [f.stamp_ns for f in back] == [f.stamp_ns for f in frames]
    for a, b in zip(frames, back):
        assert (a.depth is None) == (b.depth is None)
        if a.depth is not None:
            assert np.array_equal(a.depth.depth, b.depth.depth)
            assert b.depth.intrinsics == K
        assert b.pose.x_m == pytest.approx(a.pose.x_m) and b.pose.y_m == pytest.approx(a.pose.y_m)
        assert b.pose.yaw_rad == pytest.approx(a.pose.yaw_rad)
        assert b.pose.pitch_rad == pytest.approx(a.pose.pitch_rad)
        assert b.pose.level == 2


def test_float_depth_is_recorded_as_millimetres(tmp_path: Path) -> None:
    img = np.full((48, 64), 1.2345, np.float32)
    img[0, 0] = np.nan
    with BagRecorder(tmp_path / "f.bag") as rec:
        rec.write(Frame(NS, DepthFrame(NS, img, K, 1.0)))
    with open_bag_source(tmp_path / "f.bag") as source:
        (frame,) = list(source)
    assert frame.depth.depth[5, 5] == 1234 or frame.depth.depth[5, 5] == 1235
    assert frame.depth.depth[0, 0] == 0


def test_the_recorder_refuses_to_overwrite(tmp_path: Path) -> None:
    (tmp_path / "x.bag").write_bytes(b"old")
    with pytest.raises(BagError, match="exists already; choose a new name"):
        BagRecorder(tmp_path / "x.bag").open()
    with pytest.raises(BagError, match="does not exist"):
        BagRecorder(tmp_path / "no" / "x.bag").open()


# --------------------------------------------------------------------------- invariants


@settings(max_examples=60, deadline=None)
@given(yaw=st.floats(-math.pi + 1e-6, math.pi - 1e-6), pitch=st.floats(-1.2, 1.2), roll=st.floats(-1.2, 1.2))
def test_pose_angles_survive_the_quaternion_round_trip(yaw: float, pitch: float, roll: float) -> None:
    from isana.io.bags.messages import _quat_from_euler

    q = _quat_from_euler(roll, pitch, yaw)
    pose = pose_from_transform((1.0, 2.0, 0.0), q, 5)
    assert pose.yaw_rad == pytest.approx(yaw, abs=1e-9)
    assert pose.pitch_rad == pytest.approx(pitch, abs=1e-9)
    assert pose.roll_rad == pytest.approx(roll, abs=1e-9)


def test_decode_depth_names_what_is_wrong() -> None:
    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id="")
    msg = t["sensor_msgs/msg/Image"](
        header=header, height=2, width=2, encoding="bgr8", is_bigendian=0, step=6, data=np.zeros(12, np.uint8)
    )
    with pytest.raises(ValueError, match="unknown depth encoding 'bgr8'"):
        decode_depth(msg, "sensor_msgs/msg/Image")


@settings(max_examples=50, deadline=None)
@given(
    steps=st.lists(st.integers(1, 400_000_000), min_size=2, max_size=20),
    xs=st.lists(st.floats(-50, 50), min_size=20, max_size=20),
    query=st.floats(0, 1),
)
def test_interpolated_positions_lie_between_the_bracketing_poses(
    steps: list[int], xs: list[float], query: float
) -> None:
    from isana.io.bags.interpolation import MAX_POSE_GAP_NS, _make_track, _sample_track

    stamps = np.cumsum(steps)
    samples = [
        (int(t), np.array([xs[i], 0.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0])) for i, t in enumerate(stamps)
    ]
    track = _make_track(samples, None, "test")
    q = int(stamps[0] + query * (stamps[-1] - stamps[0]))
    xyz, _, ok = _sample_track(track, np.array([q]), MAX_POSE_GAP_NS, 0)
    assert ok[0]
    i = int(np.searchsorted(stamps, q))
    lo, hi = (i, i) if stamps[min(i, len(stamps) - 1)] == q else (i - 1, i)
    bracket = sorted([xs[lo], xs[hi]])
    assert bracket[0] - 1e-9 <= xyz[0, 0] <= bracket[1] + 1e-9


def test_motion_capture_transforms_and_old_ros1_tf_messages_give_poses(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "mocap.bag")
    b.store.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf/msg/tfMessage"))
    for i in range(3):
        t = NS + i * NS
        msg = b.t("geometry_msgs/msg/TransformStamped")(
            header=b.header(t, "world"),
            child_frame_id="helmet",
            transform=b.t("geometry_msgs/msg/Transform")(
                translation=b.t("geometry_msgs/msg/Vector3")(x=1.0 + i, y=2.0, z=1.5),
                rotation=b.t("geometry_msgs/msg/Quaternion")(x=0.0, y=0.0, z=0.0, w=1.0),
            ),
        )
        b.add("/vicon/helmet", "geometry_msgs/msg/TransformStamped", t, msg)
        old = b.t("tf/msg/tfMessage")(
            transforms=[
                b.t("geometry_msgs/msg/TransformStamped")(
                    header=b.header(t, "odom"),
                    child_frame_id="base_link",
                    transform=b.t("geometry_msgs/msg/Transform")(
                        translation=b.t("geometry_msgs/msg/Vector3")(x=5.0 + i, y=0.0, z=0.0),
                        rotation=b.t("geometry_msgs/msg/Quaternion")(x=0.0, y=0.0, z=0.0, w=1.0),
                    ),
                )
            ]
        )
        b.add("/tf", "tf/msg/tfMessage", t, old)
    bag = b.write()
    with open_bag_source(bag, pose_topic="/vicon/helmet") as source:
        assert [f.pose.x_m for f in source] == [1.0, 2.0, 3.0]
    with open_bag_source(bag, pose_frames="odom,base_link") as source:
        assert [f.pose.x_m for f in source] == [5.0, 6.0, 7.0]


@pytest.mark.parametrize(
    ("name", "depth_format", "compression"),
    [
        ("c.bag", "png", "none"),
        ("c.bag", "raw", "lz4"),
        ("c.bag", "png", "bz2"),
        ("c_dir", "raw", "zstd"),
        ("c_dir", "png", "zstd"),
        ("c.mcap", "png", "none"),
    ],
)
def test_compressed_recordings_read_back_exactly_and_smaller(
    tmp_path: Path, name: str, depth_format: str, compression: str
) -> None:
    frames = sim_like_frames()
    with BagRecorder(tmp_path / name, depth_format=depth_format, compression=compression) as rec:
        for f in frames:
            rec.write(f)
    with BagRecorder(tmp_path / ("plain" + Path(name).suffix)) as plain:
        for f in frames:
            plain.write(f)

    def size(p: Path) -> int:
        return sum(x.stat().st_size for x in p.rglob("*")) if p.is_dir() else p.stat().st_size

    assert size(tmp_path / name) < size(tmp_path / ("plain" + Path(name).suffix))
    with open_bag_source(tmp_path / name) as source:
        back = list(source)
        if depth_format == "png":
            assert source.depth_topic == "/camera/depth/image_rect_raw/compressedDepth"
    depth_in = [f.depth.depth for f in frames if f.depth is not None]
    depth_out = [f.depth.depth for f in back if f.depth is not None]
    assert len(depth_out) == len(depth_in) and all(np.array_equal(a, b) for a, b in zip(depth_in, depth_out))
    assert [f.stamp_ns for f in back] == [f.stamp_ns for f in frames]


def test_compression_that_the_bag_kind_cannot_hold_is_refused(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="compression 'zstd' is not available for this kind of bag"):
        BagRecorder(tmp_path / "x.bag", compression="zstd")
    with pytest.raises(BagError, match="compression 'lz4' is not available"):
        BagRecorder(tmp_path / "x.mcap", compression="lz4")
    with pytest.raises(BagError, match="depth format 'jpeg'"):
        BagRecorder(tmp_path / "x.bag", depth_format="jpeg")


def test_a_pose_of_an_optical_frame_is_turned_to_body_axes(tmp_path: Path) -> None:
    b = BagBuilder(tmp_path / "optical.bag")
    # an optical frame (x right, y down, z forward) looking along the world's +y
    yaw = math.pi / 2
    r_opt = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)  # looking along +x
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    from isana.io.bags.messages import _quat_from_matrix

    qx, qy, qz, qw = _quat_from_matrix(rz @ r_opt)
    msg = b.t("geometry_msgs/msg/TransformStamped")(
        header=b.header(NS, "map"),
        child_frame_id="camera_color_optical_frame",
        transform=b.t("geometry_msgs/msg/Transform")(
            translation=b.t("geometry_msgs/msg/Vector3")(x=1.0, y=2.0, z=1.2),
            rotation=b.t("geometry_msgs/msg/Quaternion")(x=qx, y=qy, z=qz, w=qw),
        ),
    )
    b.add("/camera_pose", "geometry_msgs/msg/TransformStamped", NS, msg)
    with open_bag_source(b.write()) as source:
        (frame,) = list(source)
    assert frame.pose.yaw_rad == pytest.approx(yaw)
    assert frame.pose.pitch_rad == pytest.approx(0.0, abs=1e-9)
    assert frame.pose.roll_rad == pytest.approx(0.0, abs=1e-9)
