"""The simulated trainee: a position and heading on one level that cannot walk through walls.

Keys of the trainer move it in steps (forward 0.7 m, turn 15°, shift-turn 90°); ``follow`` walks it
toward a target at 1.0 m/s for the guidance-following mode. A body of ``radius_m`` must fit in
cells that are not ``LevelMap.blocked`` (walls and furniture); outside the grid is blocked too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isana.errors import UsageError
from isana.geometry import wrap_angle_rad
from isana.mapping.model import LevelMap
from isana.sim.scene import SceneBox
from isana.types import Command, Pose

__all__ = ["KEY_ACTIONS", "WalkResult", "Walker"]

#: key names and action names -> (metres forward, degrees to the left)
KEY_ACTIONS: dict[str, tuple[str, float, float]] = {
    "up": ("step_forward", 1.0, 0.0),
    "step_forward": ("step_forward", 1.0, 0.0),
    "forward": ("step_forward", 1.0, 0.0),
    "down": ("step_back", -1.0, 0.0),
    "step_back": ("step_back", -1.0, 0.0),
    "left": ("turn_left", 0.0, 1.0),
    "turn_left": ("turn_left", 0.0, 1.0),
    "right": ("turn_right", 0.0, -1.0),
    "turn_right": ("turn_right", 0.0, -1.0),
    "shift+left": ("turn_left_90", 0.0, 90.0),
    "turn_left_90": ("turn_left_90", 0.0, 90.0),
    "shift+right": ("turn_right_90", 0.0, -90.0),
    "turn_right_90": ("turn_right_90", 0.0, -90.0),
}
_SAMPLE_M = 0.05
_FOLLOW_DIRECT_RAD = math.radians(45.0)


@dataclass(frozen=True, slots=True)
class WalkResult:
    """What one walking key did: ``bumped`` when a wall (or ``obstacle``) stopped the step short."""

    action: str
    moved_m: float
    turned_rad: float
    bumped: bool
    obstacle: str | None = None


class Walker:
    """Position (map metres), heading (rad, CCW from +x) and level of the simulated trainee."""

    def __init__(
        self,
        level_map: LevelMap,
        x_m: float,
        y_m: float,
        yaw_rad: float = 0.0,
        *,
        radius_m: float = 0.2,
        step_m: float = 0.7,
        turn_deg: float = 15.0,
        speed_mps: float = 1.0,
        turn_rate_deg_s: float = 180.0,
        snap_m: float = 1.5,
        height_m: float = 1.8,
    ) -> None:
        self.radius_m = radius_m
        self.step_m = step_m
        self.turn_rad = math.radians(turn_deg)
        self.speed_mps = speed_mps
        self.turn_rate_rad_s = math.radians(turn_rate_deg_s)
        self.distance_m = 0.0
        self.bumps = 0
        self.height_m = height_m
        #: scene obstacles that block walking (set by the simulator each frame when enabled)
        self.blockers: tuple[SceneBox, ...] = ()
        self.last_obstacle: str | None = None
        self.level_map = level_map
        self._blocked_for: LevelMap | None = None
        self._blocked = np.zeros((0, 0), dtype=bool)
        self.x_m = 0.0
        self.y_m = 0.0
        self.yaw_rad = 0.0
        self.place(x_m, y_m, yaw_rad, level_map, snap_m=snap_m)

    @property
    def level(self) -> int:
        """The level the walker is on."""
        return self.level_map.level

    def pose(self, stamp_ns: int = 0, pitch_rad: float = 0.0, roll_rad: float = 0.0) -> Pose:
        """The true pose (map frame)."""
        return Pose(self.x_m, self.y_m, self.yaw_rad, self.level, stamp_ns, roll_rad, pitch_rad)

    # ---------------------------------------------------------------- collision

    def obstacle_at(self, x_m: float, y_m: float) -> SceneBox | None:
        """The blocking scene obstacle a body of ``radius_m`` at a point would touch, if any.

        Only boxes on the walker's level that reach below ``height_m`` block (a sign hung
        above a person's head does not); ``blockers`` is set by the simulator each frame.
        """
        r = self.radius_m
        for box in self.blockers:
            if box.level != self.level or box.bottom_m >= self.height_m:
                continue
            c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
            dx, dy = x_m - box.x_m, y_m - box.y_m
            along, across = dx * c + dy * s, -dx * s + dy * c
            ex = max(0.0, abs(along) - box.length_m / 2)
            ey = max(0.0, abs(across) - box.width_m / 2)
            if math.hypot(ex, ey) < r:
                return box
        return None

    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether a body of ``radius_m`` fits at a point without touching a blocked cell."""
        lm = self.level_map
        if self._blocked_for is not lm:
            self._blocked = np.asarray(lm.blocked, dtype=bool)
            self._blocked_for = lm
        blocked = self._blocked
        rows, cols = lm.shape
        r = self.radius_m
        for dx, dy in (
            (0.0, 0.0),
            (r, 0.0),
            (-r, 0.0),
            (0.0, r),
            (0.0, -r),
            (0.7 * r, 0.7 * r),
            (0.7 * r, -0.7 * r),
            (-0.7 * r, 0.7 * r),
            (-0.7 * r, -0.7 * r),
        ):
            row, col = lm.cell_of(x_m + dx, y_m + dy)
            if not (0 <= row < rows and 0 <= col < cols) or blocked[row, col]:
                return False
        return True

    def _nearest_free(self, x_m: float, y_m: float, snap_m: float) -> tuple[float, float] | None:
        if self.is_free(x_m, y_m):
            return (x_m, y_m)
        res = self.level_map.resolution_m
        best: tuple[float, float, float] | None = None
        n = math.ceil(snap_m / res)
        for i in range(-n, n + 1):
            for j in range(-n, n + 1):
                d = math.hypot(i * res, j * res)
                if d > snap_m or (best is not None and d >= best[0]):
                    continue
                if self.is_free(x_m + i * res, y_m + j * res):
                    best = (d, x_m + i * res, y_m + j * res)
        return None if best is None else (best[1], best[2])

    def place(
        self,
        x_m: float,
        y_m: float,
        yaw_rad: float | None = None,
        level_map: LevelMap | None = None,
        *,
        snap_m: float = 1.5,
    ) -> None:
        """Put the walker somewhere (start, elevator); snaps to free floor within ``snap_m``."""
        old = self.level_map
        if level_map is not None:
            self.level_map = level_map
        spot = self._nearest_free(x_m, y_m, snap_m)
        if spot is None:
            self.level_map = old
            raise UsageError(
                f"({x_m:.2f}, {y_m:.2f}) on level {(level_map or old).level} is inside walls or "
                f"furniture with no free floor within {snap_m} m; start somewhere else"
            )
        self.x_m, self.y_m = spot
        if yaw_rad is not None:
            self.yaw_rad = wrap_angle_rad(yaw_rad)

    def _move(self, dx_m: float, dy_m: float) -> tuple[float, bool]:
        """Move as far as the walls (and blocking obstacles) allow along (dx, dy); (metres moved, bumped)."""
        dist = math.hypot(dx_m, dy_m)
        self.last_obstacle = None
        if dist == 0:
            return 0.0, False
        n = max(1, math.ceil(dist / _SAMPLE_M))
        ux, uy = dx_m / n, dy_m / n
        moved = 0
        # someone who walked into the trainee does not pin them: only new contact stops a move
        check_boxes = bool(self.blockers) and self.obstacle_at(self.x_m, self.y_m) is None
        for k in range(1, n + 1):
            px, py = self.x_m + ux * k, self.y_m + uy * k
            if not self.is_free(px, py):
                break
            if check_boxes:
                box = self.obstacle_at(px, py)
                if box is not None:
                    self.last_obstacle = box.name
                    break
            moved = k
        self.x_m += ux * moved
        self.y_m += uy * moved
        travelled = dist * moved / n
        self.distance_m += travelled
        return travelled, moved < n

    # ---------------------------------------------------------------- keys and following

    def apply(self, command: Command | str) -> WalkResult | None:
        """Do one walking key (``up``, ``left``, ``shift+right`` or the action name); None for others."""
        if isinstance(command, Command):
            # the key tells a 15° turn from a 90° one ("left" vs "shift+left"); else the action
            key = (command.key or "").strip().lower()
            name = key if key in KEY_ACTIONS else command.action
        else:
            name = command
        entry = KEY_ACTIONS.get(name.strip().lower())
        if entry is None:
            return None
        action, forward, turn = entry
        if forward:
            step = self.step_m * forward
            moved, bumped = self._move(step * math.cos(self.yaw_rad), step * math.sin(self.yaw_rad))
            if bumped:
                self.bumps += 1
            return WalkResult(action, moved, 0.0, bumped, self.last_obstacle if bumped else None)
        turn_rad = math.radians(turn) if abs(turn) == 90.0 else self.turn_rad * turn
        self.yaw_rad = wrap_angle_rad(self.yaw_rad + turn_rad)
        return WalkResult(action, 0.0, turn_rad, False)

    def follow(self, x_m: float, y_m: float, dt_s: float) -> float:
        """Turn toward a target and walk to it at ``speed_mps`` for ``dt_s``; metres moved.

        The heading turns at most ``turn_rate`` per second; the walker moves straight toward the
        target once it faces within 45° of it, sliding along a wall when one is in the way.
        """
        if dt_s <= 0:
            return 0.0
        dx, dy = x_m - self.x_m, y_m - self.y_m
        dist = math.hypot(dx, dy)
        if dist < 1e-3:
            return 0.0
        error = wrap_angle_rad(math.atan2(dy, dx) - self.yaw_rad)
        max_turn = self.turn_rate_rad_s * dt_s
        turn = float(np.clip(error, -max_turn, max_turn))
        self.yaw_rad = wrap_angle_rad(self.yaw_rad + turn)
        if abs(error - turn) > _FOLLOW_DIRECT_RAD:
            return 0.0
        step = min(self.speed_mps * dt_s, dist)
        mx, my = dx / dist * step, dy / dist * step
        moved, bumped = self._move(mx, my)
        if bumped:
            left = step - moved
            # slide along the wall: try the larger remaining component first
            parts = [(mx / step * left, 0.0), (0.0, my / step * left)]
            parts.sort(key=lambda p: -abs(p[0] + p[1]))
            for px, py in parts:
                extra, _ = self._move(px, py)
                moved += extra
                if extra > 0:
                    break
        return moved
