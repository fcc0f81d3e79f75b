"""The pure simulator of the trainer: settings, scripted scenes, the walker and the depth renderer.

Nothing here touches a clock, a file or a device: the same map, scene, settings and inputs give the
same frames. :class:`isana.io.sources.SimulatorSource` wraps it as a frame source; scene files
are read by :func:`isana.io.sources.load_scene`.
"""

from __future__ import annotations

from isana.sim.render import DepthRenderer
from isana.sim.scene import Scene, SceneBox, ScriptedObstacle, scene_from_dict
from isana.sim.settings import PoseDrift, SimSettings
from isana.sim.walker import Walker, WalkResult

__all__ = [
    "DepthRenderer",
    "PoseDrift",
    "Scene",
    "SceneBox",
    "ScriptedObstacle",
    "SimSettings",
    "WalkResult",
    "Walker",
    "scene_from_dict",
]
