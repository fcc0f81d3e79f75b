"""Bad recordings for ``isana replay``: exit 2 and one line naming the bag and what to do."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK


def _file(name: str, data: bytes) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / name
        p.write_bytes(data)
        return p
    return make


def _folder(files: dict[str, str]) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / "ros2_bag"
        p.mkdir()
        for name, text in files.items():
            (p / name).write_text(text.replace("{d}", str(d)), encoding="utf-8")
        return p
    return make


def _cut(fraction: float) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / "cut.bag"
        data = good.read_bytes()
        p.write_bytes(data[: int(len(data) * fraction)])
        return p
    return make


CASES = {
    "empty .bag": (_file("walk.bag", b""), "is empty"),
    "binary junk .bag": (_file("walk.bag", JUNK), "not a readable bag"),
    "binary junk .mcap": (_file("walk.mcap", JUNK), "not a readable bag"),
    "only a ROS1 magic line": (_file("walk.bag", b"#ROSBAG V2.0\n"), "not a readable bag"),
    "a folder without metadata.yaml": (_folder({}), "not a ROS 2 bag"),
    "metadata.yaml that is junk": (_folder({"metadata.yaml": "::: [ not yaml"}), "not a readable bag"),
    "a ROS1 bag cut off while recording": (_cut(0.5), "rosbag reindex"),
    "a ROS1 bag cut off in its header": (_cut(0.0005), "not a readable bag|rosbag reindex"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_bag_is_refused_in_one_line(case: str, tmp_path: Path,
                                          sim_session: tuple[Path, Path]) -> None:
    make, match = CASES[case]
    bag = make(tmp_path, sim_session[1])  # type: ignore[operator]
    log = tmp_path / "replay.jsonl"
    assert_bad_input(run_cli("replay", bag, "--headless", "--log", log), bag.name, match=match)
    assert not log.exists(), "a refused replay must not leave an empty session log"


def test_yaml_tags_in_a_bag_folder_are_never_executed(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    bag = tmp_path / "evil_bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text(
        f"!!python/object/apply:os.system ['touch {marker}']\n", encoding="utf-8")
    assert_bad_input(run_cli("replay", bag, "--headless", "--log", tmp_path / "r.jsonl"), "evil_bag")
    assert not marker.exists(), "a YAML tag in metadata.yaml ran a command"


@pytest.mark.parametrize(("flags", "match"), [
    (("--pose-frames", "map"), "pose frames .map.: expected PARENT,CHILD"),
    (("--speed", "-1"), "--speed"),
    (("--depth-topic", "/no/such/topic"), "/no/such/topic"),
])
def test_a_bad_replay_flag_is_refused_in_one_line(flags: tuple[str, ...], match: str, tmp_path: Path,
                                                  sim_session: tuple[Path, Path]) -> None:
    log = tmp_path / "r.jsonl"
    assert_bad_input(run_cli("replay", sim_session[1], *flags, "--headless", "--log", log), match=match)
    assert not log.exists(), "a refused replay must not leave an empty session log"


def _ros1_bag(path: Path, connections: list[tuple[str, str, str | None]]) -> Path:
    """A ROS1 bag with one message per (topic, type, custom definition) connection."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    with Writer(path) as writer:
        for i, (topic, msgtype, msgdef) in enumerate(connections):
            if msgdef is None:
                conn = writer.add_connection(topic, msgtype, typestore=store)
                types = store.types
                stamp = types["builtin_interfaces/msg/Time"](sec=1, nanosec=i)
                header = types["std_msgs/msg/Header"](seq=i, stamp=stamp, frame_id="map")
                point = types["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=0.0)
                quat = types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
                msg = types["geometry_msgs/msg/PoseStamped"](
                    header=header, pose=types["geometry_msgs/msg/Pose"](position=point, orientation=quat))
                writer.write(conn, 1_000_000_000 + i, bytes(store.serialize_ros1(msg, msgtype)))
            else:  # a definition that does not match the type's name: one uint8 field
                conn = writer.add_connection(topic, msgtype, msgdef=msgdef, md5sum="0" * 32)
                writer.write(conn, 1_000_000_000 + i, b"\x07")
    return path


def test_a_topic_mixing_two_message_types_is_read_by_its_first_type(tmp_path: Path) -> None:
    """Issue 22: mismatched connections on one topic raised AttributeError (exit 1)."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    from isana.io.bags import open_bag_source

    bag = _ros1_bag(tmp_path / "one.bag", [("/pose", "geometry_msgs/msg/PoseStamped", None)])
    store = get_typestore(Stores.ROS1_NOETIC)
    from isana.io.bags.salvage import salvage_ros1

    with bag.open("rb") as fh:
        (pose_msg,) = salvage_ros1(fh).messages
    bag = tmp_path / "mixed.bag"
    with Writer(bag) as writer:
        pose = writer.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=store)
        other = writer.add_connection("/pose", "std_msgs/msg/UInt8", typestore=store)
        writer.write(other, 900_000_000, b"\x07")
        writer.write(pose, 1_000_000_000, pose_msg[2])

    with open_bag_source(bag) as source:
        frames = list(source)
        assert [f.pose.x_m for f in frames if f.pose] == [1.0]
        assert any("also carries std_msgs/msg/UInt8" in w for w in source.stats.warnings)


@pytest.mark.parametrize("msgtype", ["sensor_msgs/msg/Image", "geometry_msgs/msg/PoseStamped",
                                     "sensor_msgs/msg/CameraInfo", "tf2_msgs/msg/TFMessage"])
def test_a_message_whose_definition_does_not_match_its_type_is_refused_in_one_line(
        msgtype: str, tmp_path: Path) -> None:
    """Issue 22: a connection named Image (or PoseStamped ...) whose definition has other fields."""
    topic = {"sensor_msgs/msg/Image": "/camera/depth/image_rect_raw",
             "sensor_msgs/msg/CameraInfo": "/camera/depth/camera_info",
             "tf2_msgs/msg/TFMessage": "/tf"}.get(msgtype, "/pose")
    bag = _ros1_bag(tmp_path / "odd.bag", [(topic, msgtype, "uint8 data")])
    result = run_cli("replay", bag, "--headless", "--log", tmp_path / "r.jsonl")
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    assert result.code == 2, result.stderr
