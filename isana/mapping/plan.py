"""A floor plan as drawn: shapes and texts in metres, before any classification.

:func:`isana.io.floorplan.read_floorplan` produces a :class:`FloorPlan` from a DXF file (blocks
exploded, OCS resolved, units converted); the builders in :mod:`isana.mapping` only read it, so
they never need ezdxf and tests can build plans in code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from isana.mapping.model import MapIssue

if TYPE_CHECKING:
    import numpy as np

__all__ = ["FloorPlan", "PlanArc", "PlanShape", "PlanText"]


@dataclass(frozen=True, slots=True)
class PlanArc:
    """A circular (or near-circular) arc in the map frame, kept for door-swing recognition.

    Start and end are the drawn end points in the map frame (mirroring and OCS already applied);
    ``sweep_deg`` is the unsigned angle the arc turns through; ``full`` marks circles and
    closed ellipses. ``ratio`` is minor/major for ellipses (1 for circles and arcs).
    """

    centre_x_m: float
    centre_y_m: float
    radius_m: float
    start_x_m: float
    start_y_m: float
    end_x_m: float
    end_y_m: float
    sweep_deg: float
    full: bool = False
    ratio: float = 1.0

    @property
    def centre(self) -> tuple[float, float]:
        """The arc's centre (a door's hinge)."""
        return (self.centre_x_m, self.centre_y_m)

    @property
    def chord_m(self) -> float:
        """Distance between the end points."""
        return math.hypot(self.end_x_m - self.start_x_m, self.end_y_m - self.start_y_m)


@dataclass(frozen=True, slots=True, eq=False)
class PlanShape:
    """One drawn curve: a polyline in metres (curves already flattened).

    ``layer`` is the effective layer (an entity on layer "0" inside a block takes the block
    reference's layer, as CAD draws it); ``block`` is the chain of block names it came from
    ("" for modelspace); ``handle`` the DXF handle of the top-level entity.
    """

    points_m: np.ndarray
    closed: bool
    layer: str
    dxftype: str
    handle: str = ""
    block: str = ""
    arc: PlanArc | None = None

    @property
    def length_m(self) -> float:
        """Length of the polyline (closing edge included when closed)."""
        import numpy as np

        pts = self.points_m
        if len(pts) < 2:
            return 0.0
        seg = np.diff(pts, axis=0)
        total = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        if self.closed:
            total += float(np.hypot(*(pts[0] - pts[-1])))
        return total


@dataclass(frozen=True, slots=True)
class PlanText:
    """A TEXT, MTEXT or ATTRIB string (formatting stripped) at its visual centre, in metres."""

    text: str
    x_m: float
    y_m: float
    height_m: float
    layer: str
    dxftype: str
    handle: str = ""
    block: str = ""


@dataclass(frozen=True, slots=True, eq=False)
class FloorPlan:
    """Everything a floor's drawing holds that a map needs, in the map frame (metres).

    ``units`` names the drawing unit (``"mm"``, ``"cm"``, ``"m"``, ``"in"``, ``"ft"``) and
    ``metres_per_unit`` its scale and ``unit_reason`` why that unit was used (the header, the
    geometry's door openings and wall thicknesses, or ``--units``); ``layer_rules`` are user
    overrides ``(category, pattern)`` from ``--layers``;
    ``issues`` hold what reading repaired or had to guess.
    """

    source: str
    shapes: tuple[PlanShape, ...]
    texts: tuple[PlanText, ...]
    units: str = "m"
    metres_per_unit: float = 1.0
    sha256: str = ""
    layers: tuple[str, ...] = ()
    layer_rules: tuple[tuple[str, str], ...] = ()
    entity_counts: dict[str, int] = field(default_factory=dict)
    issues: tuple[MapIssue, ...] = ()
    unit_reason: str = ""
    offset_m: tuple[float, float] = (0.0, 0.0)  # added to align this floor with the others

    @property
    def bounds_m(self) -> tuple[float, float, float, float] | None:
        """(min_x, min_y, max_x, max_y) of every shape and text, or None when empty."""
        import numpy as np

        xs: list[float] = []
        ys: list[float] = []
        for s in self.shapes:
            if len(s.points_m):
                lo = np.min(s.points_m, axis=0)
                hi = np.max(s.points_m, axis=0)
                xs += [float(lo[0]), float(hi[0])]
                ys += [float(lo[1]), float(hi[1])]
        for t in self.texts:
            xs.append(t.x_m)
            ys.append(t.y_m)
        if not xs:
            return None
        return (min(xs), min(ys), max(xs), max(ys))
