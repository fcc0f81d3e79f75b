"""A live ROS system over the network through rosbridge (``rosbridge_server``'s websocket, JSON).

On the robot: ``ros2 launch rosbridge_server rosbridge_websocket_launch.xml`` (ROS 1:
``roslaunch rosbridge_server rosbridge_websocket.launch``); here: ``--source
live:bridge:ws://ROBOT:9090``. The source subscribes to the depth image, its camera info and a
pose topic, turns the JSON messages (ROS 2 ``sec``/``nanosec`` or ROS 1 ``secs``/``nsecs`` stamps,
base64 image data) into the same decoders the bags use, and yields frames in stamp order through
the re-order window of :class:`FrameSynchroniser`. Needs ``websockets`` (``pip install
'isana[bridge]'``).
"""

from __future__ import annotations

import base64
import json
from collections.abc import Callable, Iterator
from contextlib import ExitStack, suppress
from types import SimpleNamespace
from typing import Any

import numpy as np

from isana.errors import BackendUnavailable, SensorLost
from isana.io.sources.base import CAMERA_INFO_TYPE, IMAGE_TYPE, POSE_TYPES, SourceStats
from isana.io.sources.sync import FrameSynchroniser
from isana.types import Frame

__all__ = ["RosbridgeSource", "message_from_json"]

_IMAGE = IMAGE_TYPE
_CAMERA_INFO = CAMERA_INFO_TYPE
_POSE_TYPES = POSE_TYPES


def _namespace(value: Any) -> Any:
    if isinstance(value, dict):
        if set(value) in ({"secs", "nsecs"}, {"sec", "nsec"}):  # ROS 1 time
            sec = value["secs"] if "secs" in value else value["sec"]
            nsec = value["nsecs"] if "nsecs" in value else value["nsec"]
            return SimpleNamespace(sec=int(sec), nanosec=int(nsec))
        return SimpleNamespace(**{k: _namespace(v) for k, v in value.items()})
    if isinstance(value, list):
        return [_namespace(v) for v in value]
    return value


def message_from_json(obj: dict[str, Any], msgtype: str) -> Any:
    """A rosbridge JSON message as an object the bag decoders read (attributes, numpy image data)."""
    msg = _namespace(obj)
    if msgtype == _IMAGE:
        data = obj.get("data", "")
        raw = base64.b64decode(data) if isinstance(data, str) else bytes(bytearray(data))
        msg.data = np.frombuffer(raw, dtype=np.uint8)
        msg.is_bigendian = int(obj.get("is_bigendian", 0))
    if msgtype == _CAMERA_INFO and not hasattr(msg, "k") and hasattr(msg, "K"):
        msg.k = msg.K
    return msg


class RosbridgeSource:
    """Frames from a rosbridge websocket: depth, camera info and pose topics."""

    def __init__(
        self,
        url: str = "ws://localhost:9090",
        *,
        depth_topic: str = "/camera/depth/image_rect_raw",
        camera_info_topic: str | None = None,
        pose_topic: str = "/pose",
        pose_type: str = "geometry_msgs/msg/PoseStamped",
        latency_s: float = 0.3,
        timeout_s: float = 5.0,
        connect: Callable[[str], Any] | None = None,
    ) -> None:
        if pose_type not in _POSE_TYPES:
            raise ValueError(f"pose type {pose_type!r}: expected one of {', '.join(_POSE_TYPES)}")
        self.url = url
        self.depth_topic = depth_topic
        self.camera_info_topic = camera_info_topic or depth_topic.rsplit("/", 1)[0] + "/camera_info"
        self.pose_topic = pose_topic
        self.pose_type = pose_type
        self.timeout_s = timeout_s
        self.stats = SourceStats()
        self._connect = connect
        self._ws: Any = None
        self._closed = False
        self._sync = FrameSynchroniser(self.stats, int(latency_s * 1e9))

    def describe(self) -> str:
        """What is followed, in one line."""
        return (
            f"rosbridge {self.url}: depth from {self.depth_topic} (intrinsics from "
            f"{self.camera_info_topic}), pose from {self.pose_topic} ({self.pose_type})"
        )

    def _open(self) -> Any:
        if self._connect is not None:
            return self._connect(self.url)
        try:
            from websockets.sync.client import connect
        except ImportError:
            raise BackendUnavailable(
                "websockets is not installed: pip install 'isana[bridge]', or record "
                "with 'ros2 bag record -s mcap' and use live:ros2:FILE.mcap"
            ) from None
        return connect(self.url, open_timeout=self.timeout_s, max_size=None)

    def _subscribe(self, ws: Any) -> None:
        for topic, msgtype in (
            (self.depth_topic, _IMAGE),
            (self.camera_info_topic, _CAMERA_INFO),
            (self.pose_topic, self.pose_type),
        ):
            ws.send(json.dumps({"op": "subscribe", "topic": topic, "type": msgtype, "queue_length": 10}))

    def _handle(self, text: str | bytes) -> None:
        from isana.io.bags import decode_depth, intrinsics_from_camera_info, pose_from_message

        try:
            envelope = json.loads(text)
        except (ValueError, UnicodeDecodeError):
            self.stats.skip("not a JSON rosbridge message")
            return
        if not isinstance(envelope, dict) or envelope.get("op") != "publish":
            return
        topic, body = envelope.get("topic"), envelope.get("msg")
        if not isinstance(body, dict):
            self.stats.skip("rosbridge message without a body", str(topic))
            return
        msgtype = (
            _IMAGE
            if topic == self.depth_topic
            else _CAMERA_INFO
            if topic == self.camera_info_topic
            else self.pose_type
            if topic == self.pose_topic
            else None
        )
        if msgtype is None:
            return
        try:
            msg = message_from_json(body, msgtype)
            stamp = msg.header.stamp
            stamp_ns = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
            if msgtype == _CAMERA_INFO:
                intr = intrinsics_from_camera_info(msg)
                if intr is not None:
                    self._sync.intrinsics = intr
            elif msgtype == _IMAGE:
                depth, scale = decode_depth(msg, msgtype)
                self._sync.add_depth(stamp_ns, depth, scale)
            else:
                pose = pose_from_message(msg, msgtype, stamp_ns)
                if pose is None:
                    self.stats.skip("invalid pose (NaN or zero quaternion)", str(topic))
                else:
                    self._sync.add_pose(pose)
        except (AttributeError, TypeError, ValueError, KeyError) as err:
            self.stats.skip(f"{topic}: message cannot be read", f"{type(err).__name__}: {err}")

    def __iter__(self) -> Iterator[Frame]:
        with ExitStack() as stack:
            try:
                ws = self._ws = stack.enter_context(self._open())
            except (OSError, TimeoutError) as err:
                raise BackendUnavailable(
                    f"rosbridge at {self.url} cannot be reached ({err}); start rosbridge_server on the robot "
                    "and check the address"
                ) from None
            yield from self._frames(ws)

    def _frames(self, ws: Any) -> Iterator[Frame]:
        try:
            self._subscribe(ws)
            while not self._closed:
                try:
                    text = ws.recv(timeout=self.timeout_s)
                except TimeoutError:
                    raise SensorLost(
                        f"rosbridge {self.url}: no message for {self.timeout_s:g} s; check that "
                        f"{self.depth_topic} and {self.pose_topic} are published"
                    ) from None
                except Exception as err:  # websockets' ConnectionClosed*: the bridge went away
                    if type(err).__name__.startswith("ConnectionClosed"):
                        break
                    raise
                self._handle(text)
                yield from self._sync.ready(flush=False)
            yield from self._sync.ready(flush=True)
        finally:
            self.close()

    def close(self) -> None:
        """Close the websocket; safe to call twice."""
        self._closed = True
        ws, self._ws = self._ws, None
        if ws is not None:
            with suppress(Exception):  # closing a broken socket
                ws.close()
