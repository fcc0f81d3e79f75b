"""Scoring detections against ground truth (ray-cast scenes): recall, precision, errors.

The head-level flag is scored against the object's geometry (hanging or standing), except
for an object whose lower part is cut off by the bottom of the image and whose visible part
starts above 1 m: from that frame nobody can tell, so it is counted apart.

A detection and a visible object match when the detection's footprint box, widened by
``match_margin_m``, overlaps the object's visible footprint; pairs are taken one to one,
closest centres first. An object counts for recall when at least ``min_pixels`` of its
detectable points are seen and its visible centre lies within ``max_range_m - edge_m``;
a detection counts for precision when its centre is within ``max_range_m``, and is true when
it overlaps a visible part of an object (a second box on an object split by occlusion is a fragment:
true, counted apart; a detection of an object just past the edge is true as well).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from isana.perception.synthetic import ObjectTruth
from isana.types import Obstacle

__all__ = [
    "MatchScore",
    "score_obstacles",
]


@dataclass(slots=True)
class MatchScore:
    """Counts and errors accumulated over frames."""

    truths: int = 0
    found: int = 0
    detections: int = 0
    true_detections: int = 0
    fragments: int = 0
    head_level_wrong: int = 0
    head_level_unknowable: int = 0
    head_level_unknowable_flagged: int = 0
    top_errors_m: list[float] = field(default_factory=list)
    lateral_errors_m: list[float] = field(default_factory=list)
    missed: list[str] = field(default_factory=list)
    false: list[str] = field(default_factory=list)

    @property
    def recall(self) -> float:
        """Found / visible objects (1.0 when there were none)."""
        return self.found / self.truths if self.truths else 1.0

    @property
    def precision(self) -> float:
        """True / all detections within range (1.0 when there were none)."""
        return self.true_detections / self.detections if self.detections else 1.0

    def merge(self, other: MatchScore) -> None:
        """Add another score's counts to this one."""
        self.truths += other.truths
        self.found += other.found
        self.detections += other.detections
        self.true_detections += other.true_detections
        self.fragments += other.fragments
        self.head_level_wrong += other.head_level_wrong
        self.head_level_unknowable += other.head_level_unknowable
        self.head_level_unknowable_flagged += other.head_level_unknowable_flagged
        self.top_errors_m += other.top_errors_m
        self.lateral_errors_m += other.lateral_errors_m
        self.missed += other.missed
        self.false += other.false


def _overlap_box(o: Obstacle, box: tuple[float, float, float, float], margin: float) -> bool:
    x_min, x_max, z_min, z_max = box
    return (o.x_m - o.width_m / 2 - margin <= x_max and x_min <= o.x_m + o.width_m / 2 + margin
            and o.z_m - o.length_m / 2 - margin <= z_max and z_min <= o.z_m + o.length_m / 2 + margin)


def _overlap(o: Obstacle, t: ObjectTruth, margin: float) -> bool:
    return _overlap_box(o, (t.x_min_m, t.x_max_m, t.z_min_m, t.z_max_m), margin)


def _overlap_any_part(o: Obstacle, t: ObjectTruth, margin: float) -> bool:
    return _overlap(o, t, margin) or any(_overlap_box(o, part, margin) for part in t.parts)


def score_obstacles(obstacles: Sequence[Obstacle], truths: Iterable[ObjectTruth], *,
                    max_range_m: float = 5.0, edge_m: float = 0.25, min_pixels: int = 150,
                    match_margin_m: float = 0.15, tag: str = "") -> MatchScore:
    """Match one frame's obstacles to its visible objects and score them."""
    truths = list(truths)
    score = MatchScore()
    dets = [o for o in obstacles if o.range_m <= max_range_m]
    pairs = sorted(
        ((math.hypot(o.x_m - t.x_centre_m, o.z_m - t.z_centre_m), i, j)
         for i, o in enumerate(dets) for j, t in enumerate(truths) if _overlap(o, t, match_margin_m)),
    )
    det_of: dict[int, int] = {}
    used: set[int] = set()
    for _, i, j in pairs:
        if i in used or j in det_of:
            continue
        used.add(i)
        det_of[j] = i
    score.detections = len(dets)
    score.true_detections = len(used)
    for i, o in enumerate(dets):
        if i in used:
            continue
        if any(_overlap_any_part(o, t, match_margin_m) for t in truths):
            score.true_detections += 1
            score.fragments += 1
        else:
            score.false.append(f"{tag} false box x={o.x_m:.2f} z={o.z_m:.2f} "
                               f"{o.bottom_m:.1f}-{o.top_m:.1f} m")
    for j, t in enumerate(truths):
        countable = t.pixels >= min_pixels and math.hypot(t.x_centre_m, t.z_centre_m) <= max_range_m - edge_m
        if not countable:
            continue
        score.truths += 1
        if j not in det_of:
            score.missed.append(f"{tag} missed {t.kind} x={t.x_centre_m:.2f} z={t.z_centre_m:.2f} "
                                f"({t.pixels} px)")
            continue
        o = dets[det_of[j]]
        score.found += 1
        if t.cut_below and t.bottom_m >= 1.0:
            # Its lower part is below the image: whether anything of it is under 1 m cannot be
            # seen, so the flag is not scored (counted apart; a detector sees it as head level).
            score.head_level_unknowable += 1
            score.head_level_unknowable_flagged += int(o.head_level)
        else:
            score.head_level_wrong += int(o.head_level != t.head_level)
        score.top_errors_m.append(abs(o.top_m - t.top_m))
        score.lateral_errors_m.append(abs(o.x_m - t.x_centre_m))
    return score
