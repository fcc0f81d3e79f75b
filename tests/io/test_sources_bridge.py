"""The rosbridge source against a real local websocket server speaking rosbridge's JSON."""

from __future__ import annotations

import base64
import json
import math
import threading
from collections.abc import Iterator

import numpy as np
import pytest

from isana.errors import BackendUnavailable, SensorLost
from isana.io.sources import FrameSource
from isana.io.sources.bridge import RosbridgeSource, message_from_json

NS = 1_000_000_000
websockets_server = pytest.importorskip("websockets.sync.server")


def stamp(t_ns: int, ros1: bool) -> dict[str, int]:
    return {"secs": t_ns // NS, "nsecs": t_ns % NS} if ros1 else {"sec": t_ns // NS, "nanosec": t_ns % NS}


def publications(ros1: bool = False) -> Iterator[dict[str, object]]:
    """Camera info, then 30 Hz poses walking x = t and 5 Hz depth images arriving late."""
    k = [50.0, 0, 31.5, 0, 50.0, 23.5, 0, 0, 1]
    yield {
        "op": "publish",
        "topic": "/camera/depth/camera_info",
        "msg": {
            "header": {"stamp": stamp(NS, ros1), "frame_id": "cam"},
            "height": 48,
            "width": 64,
            ("K" if ros1 else "k"): k,
        },
    }
    depth_due = []
    for i in range(31):
        t = NS + round(i * NS / 30)
        yield {
            "op": "publish",
            "topic": "/pose",
            "msg": {
                "header": {"stamp": stamp(t, ros1), "frame_id": "map"},
                "pose": {
                    "position": {"x": (t - NS) / NS, "y": 1.0, "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(0.25), "w": math.cos(0.25)},
                },
            },
        }
        if i % 6 == 0:
            depth_due.append(t + 10_000_000)
        if i % 6 == 3 and depth_due:  # a depth image arrives after the poses that follow its stamp
            td = depth_due.pop(0)
            img = np.full((48, 64), 1000 + i, np.uint16)
            yield {
                "op": "publish",
                "topic": "/camera/depth/image_rect_raw",
                "msg": {
                    "header": {"stamp": stamp(td, ros1), "frame_id": "cam"},
                    "height": 48,
                    "width": 64,
                    "encoding": "16UC1",
                    "is_bigendian": 0,
                    "step": 128,
                    "data": base64.b64encode(img.tobytes()).decode(),
                },
            }
    yield {"op": "publish", "topic": "/camera/depth/image_rect_raw", "msg": "garbage"}
    yield {"op": "status", "level": "info", "msg": "ignored"}


class Bridge:
    """A rosbridge stand-in: waits for the three subscriptions, publishes, then hangs up (or stalls)."""

    def __init__(self, messages: list[dict[str, object]], stall: bool = False) -> None:
        self.messages, self.stall, self.subscribed = messages, stall, []
        self.server = websockets_server.serve(self.handle, "127.0.0.1", 0)
        self.url = f"ws://127.0.0.1:{self.server.socket.getsockname()[1]}"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()
        self.done = threading.Event()

    def handle(self, ws) -> None:
        for _ in range(3):
            self.subscribed.append(json.loads(ws.recv()))
        for m in self.messages:
            ws.send(json.dumps(m))
        if self.stall:
            self.done.wait(5)

    def stop(self) -> None:
        self.done.set()
        self.server.shutdown()
        self.thread.join(5)


@pytest.mark.parametrize("ros1", [False, True])
def test_frames_from_a_rosbridge_stream_are_in_stamp_order_with_interpolated_poses(ros1: bool) -> None:
    bridge = Bridge(list(publications(ros1)))
    try:
        source = RosbridgeSource(bridge.url, timeout_s=3.0)
        assert isinstance(source, FrameSource)
        frames = list(source)
    finally:
        bridge.stop()
    assert [m["topic"] for m in bridge.subscribed] == [
        "/camera/depth/image_rect_raw",
        "/camera/depth/camera_info",
        "/pose",
    ]
    assert all(m["op"] == "subscribe" for m in bridge.subscribed)
    depth = [f for f in frames if f.depth is not None]
    assert len(depth) == 5
    first = depth[0]
    assert first.depth.intrinsics.fx == 50.0 and first.depth.depth[3, 3] == 1003
    assert first.pose.x_m == pytest.approx(0.010, abs=1e-6) and first.pose.yaw_rad == pytest.approx(0.5)
    stamps = [f.stamp_ns for f in frames]
    assert stamps == sorted(stamps) and len(stamps) == 31 + 5
    assert source.stats.skipped["rosbridge message without a body"] == 1


def test_a_silent_bridge_is_sensor_lost_and_an_absent_one_unavailable() -> None:
    bridge = Bridge([], stall=True)
    try:
        with pytest.raises(SensorLost, match=r"no message for 0\.3 s"):
            list(RosbridgeSource(bridge.url, timeout_s=0.3))
    finally:
        bridge.stop()
    with pytest.raises(BackendUnavailable, match="cannot be reached"):
        list(RosbridgeSource("ws://127.0.0.1:9", timeout_s=1.0))


def test_ros1_and_ros2_json_images_and_camera_infos_convert() -> None:
    msg = message_from_json(
        {"header": {"stamp": {"secs": 3, "nsecs": 5}}, "data": [1, 2, 3, 4]}, "sensor_msgs/msg/Image"
    )
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 5)
    assert msg.data.tolist() == [1, 2, 3, 4] and msg.is_bigendian == 0
    info = message_from_json({"K": [1, 2, 3]}, "sensor_msgs/msg/CameraInfo")
    assert info.k == [1, 2, 3]
