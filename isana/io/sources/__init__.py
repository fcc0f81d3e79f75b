"""Frame sources behind one protocol: recorded bags, the simulator, and live cameras.

Every source yields :class:`isana.types.Frame` in stamp order, says what it is with
``describe()``, counts what it read and skipped in ``stats`` and releases its files or devices
with ``close()``. Bag names are loaded lazily so that importing this package does not import
``rosbags``.
"""

from __future__ import annotations

from typing import Any

from isana.io.sources.base import FrameSource, SourceStats
from isana.io.sources.scene_file import load_scene
from isana.io.sources.simulator import SimulatorSource
from isana.sim import PoseDrift, Scene, SceneBox, SimSettings, Walker, WalkResult

__all__ = [
    "LIVE_SOURCES",
    "BagRecorder",
    "BagSource",
    "FrameSource",
    "McapFollowSource",
    "PoseDrift",
    "RealSenseSource",
    "RosbridgeSource",
    "Scene",
    "SceneBox",
    "SimSettings",
    "SimulatorSource",
    "SourceStats",
    "WalkResult",
    "Walker",
    "load_scene",
    "open_bag_source",
    "open_live_source",
]

_LAZY = {
    "BagRecorder": ("isana.io.bags", "BagRecorder"),
    "BagSource": ("isana.io.bags", "BagSource"),
    "open_bag_source": ("isana.io.bags", "open_bag_source"),
    "McapFollowSource": ("isana.io.sources.ros2", "McapFollowSource"),
    "RealSenseSource": ("isana.io.sources.realsense", "RealSenseSource"),
    "RosbridgeSource": ("isana.io.sources.bridge", "RosbridgeSource"),
    "LIVE_SOURCES": ("isana.io.sources.live", "LIVE_SOURCES"),
    "open_live_source": ("isana.io.sources.live", "open_live_source"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
