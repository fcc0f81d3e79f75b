"""The engine's snapshot after a step: what screens, tests and the next step read.

The stages own their memory (tracker, place hysteresis, route guide); this frozen value is the
part the outside world sees, passed back into the next ``Engine.step``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from isana.mapping.places import PlaceRef
    from isana.types import HapticCue, Obstacle, Pose, Route, Track

__all__ = ["EngineState", "Mode"]

Mode = Literal["idle", "navi"]


@dataclass(frozen=True, slots=True)
class EngineState:
    """What the engine knows after a step: a snapshot for screens, tests and the next step."""

    stamp_ns: int = 0
    mode: Mode = "idle"
    pose: Pose | None = None
    place_text: str | None = None
    destination: PlaceRef | None = None
    route: Route | None = None
    selection: int | None = None
    page: int = 0
    obstacles: tuple[Obstacle, ...] = ()
    tracks: tuple[Track, ...] = ()
    haptic: HapticCue | None = None
    arrived: bool = False
    heading_ref_rad: float | None = None
    last_pose_ns: int | None = None
    localization_lost: bool = False
    battery_warned: bool = False
    frames: int = 0
    depth_frames: int = 0
    replans: int = 0
    free_directions_deg: tuple[float, ...] = ()
    #: a destination said back and waiting for "yes"/Enter or "no"/Escape (Command.confirm_first)
    pending: PlaceRef | None = None
