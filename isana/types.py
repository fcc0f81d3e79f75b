"""Frozen values passed between the stages of the pipeline.

Units and frames are in the field names (see ``docs/ARCHITECTURE.md``):

* map frame: metres, x east, y north, yaw counter-clockwise from +x, plus ``level``;
* user frame (obstacles): gravity aligned, origin on the floor under the camera,
  ``x_m`` right, ``z_m`` forward, heights ``bottom_m``/``top_m`` above the floor;
* time: integer ``stamp_ns`` inside the engine.

Arrays inside frozen dataclasses are not copied; treat them as read-only.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "NS_PER_S",
    "WALK_ACTIONS",
    "Action",
    "Announcement",
    "Command",
    "DepthFrame",
    "Frame",
    "HapticCue",
    "Intrinsics",
    "Obstacle",
    "Pose",
    "Priority",
    "Route",
    "Track",
    "Waypoint",
    "ns_from_s",
    "s_from_ns",
]

NS_PER_S = 1_000_000_000


def ns_from_s(t_s: float) -> int:
    """Seconds (float) to integer nanoseconds, rounded to the nearest nanosecond."""
    return round(t_s * NS_PER_S)


def s_from_ns(stamp_ns: int) -> float:
    """Integer nanoseconds to seconds."""
    return stamp_ns / NS_PER_S


class Priority(enum.IntEnum):
    """Speech priorities; a larger value interrupts a smaller one."""

    INFO = 0
    LOCATION = 1
    GUIDANCE = 2
    WARNING = 3
    CRITICAL = 4

    @classmethod
    def parse(cls, name: str) -> Priority:
        """The priority named ``name`` (case-insensitive), e.g. ``"warning"``."""
        try:
            return cls[name.strip().upper()]
        except KeyError:
            names = ", ".join(p.name.lower() for p in sorted(cls, reverse=True))
            raise ValueError(f"unknown priority {name!r}; expected one of {names}") from None

    @property
    def label(self) -> str:
        """The lower-case name used in files and JSON."""
        return self.name.lower()


@dataclass(frozen=True, slots=True)
class Pose:
    """Where the user (the camera's floor point) is, in the map frame."""

    x_m: float
    y_m: float
    yaw_rad: float = 0.0
    level: int = 0
    stamp_ns: int = 0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0

    def distance_to(self, x_m: float, y_m: float) -> float:
        """Planar distance to a map point, metres."""
        return math.hypot(x_m - self.x_m, y_m - self.y_m)


@dataclass(frozen=True, slots=True)
class Intrinsics:
    """Pinhole intrinsics of a depth camera, in pixels."""

    width_px: int
    height_px: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True, slots=True, eq=False)
class DepthFrame:
    """One depth image; ``depth`` is 16-bit integers times ``depth_scale_m`` or float metres."""

    stamp_ns: int
    depth: np.ndarray
    intrinsics: Intrinsics
    depth_scale_m: float = 0.001


@dataclass(frozen=True, slots=True, eq=False)
class Frame:
    """What a source delivers at one instant: depth and/or pose."""

    stamp_ns: int
    depth: DepthFrame | None = None
    pose: Pose | None = None
    battery_fraction: float | None = None


@dataclass(frozen=True, slots=True)
class Obstacle:
    """An obstacle box in the user frame; ``map_x_m``/``map_y_m`` once the pose is known.

    ``truncated``: the box touches the edge of the camera's view, so only part of the object
    was seen and its centre is not known (a tracker must not read motion into it).
    """

    x_m: float
    z_m: float
    width_m: float
    length_m: float
    bottom_m: float
    top_m: float
    head_level: bool
    stamp_ns: int = 0
    map_x_m: float | None = None
    map_y_m: float | None = None
    truncated: bool = False

    @property
    def range_m(self) -> float:
        """Planar distance from the user to the footprint centre."""
        return math.hypot(self.x_m, self.z_m)

    @property
    def bearing_rad(self) -> float:
        """Bearing of the footprint centre, positive to the right of straight ahead."""
        return math.atan2(self.x_m, self.z_m)


@dataclass(frozen=True, slots=True)
class Track:
    """A tracked obstacle in a fixed world frame (the map frame in the pipeline)."""

    track_id: int
    confirmed: bool
    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    width_m: float
    length_m: float
    stamp_ns: int = 0
    hits: int = 1
    misses: int = 0


@dataclass(frozen=True, slots=True)
class Waypoint:
    """A point of a route in the map frame."""

    x_m: float
    y_m: float
    level: int = 0


@dataclass(frozen=True, slots=True)
class Route:
    """A planned route: cognitive waypoints (start first, goal last) and its words."""

    waypoints: tuple[Waypoint, ...]
    length_m: float
    turns: int
    levels: tuple[int, ...] = ()
    instructions: tuple[str, ...] = ()
    reason: Literal["start", "replan", "reroute"] = "start"
    destination: str | None = None


class Action(enum.StrEnum):
    """Every command action: the grammar's intents, the SmartCane and trainer keys, and the
    walker's refusals. A ``StrEnum``, so ``Action("navigate") == "navigate"`` and logs keep the
    plain names."""

    # the voice grammar's intents (voices/<language>/commands.toml)
    NAVIGATE = "navigate"
    WHERE_AM_I = "where_am_i"
    WHATS_AROUND = "whats_around"
    HOW_FAR = "how_far"
    REPEAT = "repeat"
    STOP = "stop"
    CANCEL = "cancel"
    CONFIRM = "confirm"
    RESET = "reset"
    LOUDER = "louder"
    QUIETER = "quieter"
    HELP = "help"
    RIDE_UP = "ride_up"
    RIDE_DOWN = "ride_down"
    # keys of the SmartCane emulation and the app
    SELECT = "select"
    CONFIRM_ROTATION = "confirm_rotation"
    VERBOSITY_UP = "verbosity_up"
    VERBOSITY_DOWN = "verbosity_down"
    LIST_DESTINATIONS = "list_destinations"
    PUSH_TO_TALK = "push_to_talk"
    MARK = "mark"
    # the trainer's walking keys (they move the simulated walker)
    STEP_FORWARD = "step_forward"
    STEP_BACK = "step_back"
    TURN_LEFT = "turn_left"
    TURN_RIGHT = "turn_right"
    TURN_LEFT_90 = "turn_left_90"
    TURN_RIGHT_90 = "turn_right_90"
    # the simulated walker refused a step (a wall or a jamb): worded by the guidance
    BLOCKED_STEP = "blocked_step"

    @classmethod
    def parse(cls, name: str) -> Action:
        """The action named ``name``; a ``ValueError`` listing the known names otherwise."""
        try:
            return cls(name)
        except ValueError:
            raise ValueError(f"unknown command action {name!r}; expected one of "
                             f"{', '.join(a.value for a in cls)}") from None


#: actions that move the simulated walker rather than the engine
WALK_ACTIONS = frozenset({Action.STEP_FORWARD, Action.STEP_BACK, Action.TURN_LEFT,
                          Action.TURN_RIGHT, Action.TURN_LEFT_90, Action.TURN_RIGHT_90})


@dataclass(frozen=True, slots=True)
class Command:
    """An input from the user: a key of the SmartCane emulation or a voice intent.

    ``action`` is an :class:`Action` (a plain string is converted, an unknown one refused).
    ``confirm_first``: a destination that must be confirmed ("Room 409. Say yes or press
    Enter.") before the route starts, e.g. when the recognizer was unsure.
    """

    action: Action
    source: Literal["key", "voice", "script", "text"] = "key"
    stamp_ns: int = 0
    destination: str | None = None
    key: str | None = None
    value: int | None = None
    text: str | None = None
    confirm_first: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.action, Action):
            object.__setattr__(self, "action", Action.parse(str(self.action)))


@dataclass(frozen=True, slots=True)
class Announcement:
    """Something to say: one path for everything the user must know."""

    text: str
    priority: Priority
    key: str | None = None
    ttl_s: float | None = None
    stamp_ns: int = 0
    requested: bool = False
    """An answer to the user's own question or the confirmation of the user's own action: never
    filtered by verbosity, never cut by unsolicited talk (docs/SPEECH.md, timing policy)."""
    kind: str = ""
    """``"action"`` (the next thing to do), ``"overview"``, or ``""``: orders talk of one priority."""
    supersedes: tuple[str, ...] = ()
    """Keys of queued messages this one makes stale (they end ``replaced`` when it is offered)."""


@dataclass(frozen=True, slots=True)
class HapticCue:
    """The two vibration motors as a heading cue.

    ``side`` is the side to turn toward (``none`` inside the tolerance); ``intensity`` in
    [0, 1] falls as the heading error shrinks.
    """

    side: Literal["left", "right", "none"]
    intensity: float
    heading_error_rad: float = 0.0

    def as_text(self, width: int = 10) -> str:
        """A text bar a screen reader can read, e.g. ``"turn left  ######...."``."""
        if self.side == "none":
            return "on heading"
        filled = max(1, round(self.intensity * width))
        return f"turn {self.side} {'#' * filled}{'.' * (width - filled)} {self.intensity:.0%}"
