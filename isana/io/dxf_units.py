"""Judge a drawing's unit from its geometry, with ``$INSUNITS`` as a hint.

About half of the real plans tried carry a header unit that disagrees with what is drawn. What
is drawn votes instead: door swings (quarter arcs, door blocks, bulges) are 0.55–1.5 m wide,
double wall lines 0.06–0.6 m apart, room labels 0.08–1.2 m high, dimensions 0.3–60 m long,
and a floor between 5 m and 1 km across. The unit that explains the most evidence wins; the
header adds a bonus, so it decides only when the geometry does not speak against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "INSUNITS",
    "PLAUSIBLE_EXTENT_M",
    "UNIT_SCALES",
    "UnitEvidence",
    "UnitJudgement",
    "gather_evidence",
    "judge_units",
]

#: drawing unit name -> metres per unit
UNIT_SCALES: dict[str, float] = {"mm": 0.001, "cm": 0.01, "dm": 0.1, "m": 1.0, "in": 0.0254, "ft": 0.3048}
#: $INSUNITS code -> unit name (codes from the DXF reference)
INSUNITS: dict[int, str] = {1: "in", 2: "ft", 4: "mm", 5: "cm", 6: "m", 14: "dm"}
#: a building's plan spans at least this and at most that (metres)
PLAUSIBLE_EXTENT_M = (3.0, 2000.0)

_CANDIDATES = ("mm", "cm", "m", "in", "ft")
_DOOR_M = (0.55, 1.5)
_WALL_GAP_M = (0.06, 0.6)
_TEXT_M = (0.08, 1.2)
_DIM_M = (0.3, 60.0)
_EXTENT_GOOD_M = (5.0, 1000.0)
_HEADER_BONUS = 1.5
_MIN_MARGIN = 0.5  # the geometry overrules the header only when it explains the drawing clearly better
_MAX_SAMPLES = 20_000
_SAMPLED = frozenset({"LINE", "POLYLINE", "CIRCLE", "HATCH", "SPLINE"})
_MAX_GAP_SEGMENTS = 6_000
_MAX_POINTS = 4 * _MAX_SAMPLES  # vertices kept for the extent
_ALIGNED = 2e-3  # a line within this slope of an axis runs along it (about 0.1°)
_FEW_POINTS = 32  # a modelspace with fewer points of its own than this holds its plan in blocks


@dataclass(frozen=True, slots=True)
class UnitEvidence:
    """What the drawing shows, in drawing units (no scale applied)."""

    door_radii: tuple[float, ...] = ()
    wall_gaps: tuple[float, ...] = ()
    text_heights: tuple[float, ...] = ()
    dim_lengths: tuple[float, ...] = ()
    extent: float = 0.0  # the bulk's larger side (1st..99th percentile of vertices)


@dataclass(frozen=True, slots=True)
class UnitJudgement:
    """The unit used, its scale, and one line saying why."""

    unit: str
    metres_per_unit: float
    reason: str
    header_unit: str | None
    extent_m: float
    disagrees: bool = False


def _frac(values: tuple[float, ...], scale: float, lo_hi: tuple[float, float]) -> float:
    if not values:
        return 0.0
    arr = np.asarray(values) * scale
    return float(np.count_nonzero((arr >= lo_hi[0]) & (arr <= lo_hi[1]))) / len(arr)


def _score(ev: UnitEvidence, unit: str, header: str | None) -> float:
    s = UNIT_SCALES[unit]
    score = 3.0 * _frac(ev.door_radii, s, _DOOR_M) * min(1.0, len(ev.door_radii) / 4)
    score += 0.5 * _frac(ev.wall_gaps, s, _WALL_GAP_M) * min(1.0, len(ev.wall_gaps) / 10)
    score += 1.0 * _frac(ev.text_heights, s, _TEXT_M) * min(1.0, len(ev.text_heights) / 3)
    score += 1.0 * _frac(ev.dim_lengths, s, _DIM_M) * min(1.0, len(ev.dim_lengths) / 3)
    ext = ev.extent * s
    if _EXTENT_GOOD_M[0] <= ext <= _EXTENT_GOOD_M[1]:
        score += 2.0
    elif PLAUSIBLE_EXTENT_M[0] <= ext <= PLAUSIBLE_EXTENT_M[1]:
        score += 1.0
    else:
        score -= 5.0
    if unit == header and not _contradicted(ev, unit):
        score += _HEADER_BONUS
    return score


def _kinds(ev: UnitEvidence) -> list[tuple[tuple[float, ...], tuple[float, float]]]:
    """The kinds of size evidence with enough samples to speak (values, plausible range in m)."""
    kinds = [(ev.door_radii, _DOOR_M, 3), (ev.wall_gaps, _WALL_GAP_M, 10)]
    kinds += [(ev.text_heights, _TEXT_M, 3), (ev.dim_lengths, _DIM_M, 3)]
    return [(v, rng) for v, rng, n in kinds if len(v) >= n]


def _contradicted(ev: UnitEvidence, unit: str) -> bool:
    """Whether the geometry speaks against ``unit``: in it, at most a quarter of every kind of
    evidence is of plausible size, while another unit makes most of one kind plausible (a
    header that explains nothing drawn gets no say)."""
    kinds = _kinds(ev)
    if not kinds or any(_frac(v, UNIT_SCALES[unit], rng) > 0.25 for v, rng in kinds):
        return False
    others = [u for u in _CANDIDATES if u != unit]
    return any(_frac(v, UNIT_SCALES[u], rng) >= 0.6 for v, rng in kinds for u in others)


def judge_units(ev: UnitEvidence, header: str | None, forced: str | None = None) -> UnitJudgement:
    """The drawing unit: ``forced`` (``--units``) if given, else the best-explained candidate."""
    if forced is not None:
        s = UNIT_SCALES[forced]
        return UnitJudgement(forced, s, f"{forced} as --units says", header, ev.extent * s, False)
    candidates = list(_CANDIDATES) + ([header] if header and header not in _CANDIDATES else [])
    scores = {u: _score(ev, u, header) for u in candidates}
    best = max(candidates, key=lambda u: (scores[u], u == header, u == "m"))
    close = header is not None and scores[best] - scores.get(header, -math.inf) < _MIN_MARGIN
    if header is not None and best != header and close and not _contradicted(ev, header):
        best = header  # the geometry cannot tell the header's unit from the best: keep the header
    s = UNIT_SCALES[best]
    facts = _facts(ev, s)
    if header is None:
        why = f"{best} from the geometry ({facts}); $INSUNITS names no unit"
    elif best == header:
        why = f"{best} as $INSUNITS says, and the geometry agrees ({facts})"
    else:
        hs = UNIT_SCALES[header]
        why = (
            f"{best} from the geometry ({facts}); $INSUNITS says {header}, "
            f"which would make the plan {ev.extent * hs:.3g} m across"
        )
    return UnitJudgement(best, s, why, header, ev.extent * s, header is not None and best != header)


def _facts(ev: UnitEvidence, s: float) -> str:
    parts = []
    if ev.door_radii:
        n_ok = round(_frac(ev.door_radii, s, _DOOR_M) * len(ev.door_radii))
        med = float(np.median(ev.door_radii)) * s
        parts.append(f"{n_ok} of {len(ev.door_radii)} door swings door-sized, median {med:.2f} m")
    if ev.wall_gaps and _frac(ev.wall_gaps, s, _WALL_GAP_M) > 0.3:
        parts.append(f"walls about {float(np.median(ev.wall_gaps)) * s:.2f} m thick")
    if ev.text_heights:
        parts.append(f"text {float(np.median(ev.text_heights)) * s:.2g} m high")
    if ev.dim_lengths:
        parts.append(f"dimensions {float(np.median(ev.dim_lengths)) * s:.3g} m")
    parts.append(f"{ev.extent * s:.3g} m across")
    return ", ".join(parts)


# ------------------------------------------------------------------------------------------
# gathering (one cheap pass over modelspace: dxf attributes only, nothing flattened)


def gather_evidence(doc: Any) -> UnitEvidence:
    """Door radii, wall-line gaps, text heights, dimension lengths and extent from modelspace."""
    doors: list[float] = []
    texts: list[float] = []
    dims: list[float] = []
    pts: list[tuple[float, float]] = []
    segs: list[tuple[float, float, float, float]] = []
    block_radii: dict[tuple[str, float], list[float]] = {}
    msp = doc.modelspace()
    # straight lines are sampled (every step-th) in big drawings: their evidence (extent, wall
    # gaps) is statistical; swings, blocks, texts and dimensions are rare and all looked at
    step = max(1, len(msp) // (_MAX_SAMPLES // 4))
    for n, e in enumerate(msp):
        if step > 1 and n % step:
            t = e.dxftype()
            if t in _SAMPLED or (t == "LWPOLYLINE" and len(e) > 4):
                continue
        try:
            _gather_one(doc, e, doors, texts, dims, pts, segs, block_radii)
        except Exception:  # noqa: BLE001 - evidence is a heuristic; an odd entity adds none
            continue
    if len(pts) - len(block_radii) < _FEW_POINTS:
        # modelspace holds hardly anything but block references: the plan is in the blocks
        # (bound from an XREF, pasted as one block); their contents vote, at their scale
        for (name, scale), _ in list(block_radii.items())[:4]:
            _gather_block(doc, name, scale, (doors, texts, dims, pts, segs))
    turn = _main_direction(segs)  # walls drawn at an angle are measured in their own frame
    return UnitEvidence(
        tuple(doors[:_MAX_SAMPLES]),
        tuple(_wall_gaps(_turned(segs, turn))),
        tuple(texts[:_MAX_SAMPLES]),
        tuple(dims[:_MAX_SAMPLES]),
        _extent(_turned(pts, turn)),
    )


def _main_direction(segs: list[tuple[float, float, float, float]]) -> float:
    """The walls' main direction modulo 90° (radians): the length-weighted peak of the straight
    lines' directions, refined to the median direction of the lines near it (0 for none)."""
    if not segs:
        return 0.0
    arr = np.asarray(segs[:_MAX_GAP_SEGMENTS], dtype=np.float64)
    dx, dy = arr[:, 2] - arr[:, 0], arr[:, 3] - arr[:, 1]
    length = np.hypot(dx, dy)
    ok = length > 0
    if not ok.any():
        return 0.0
    ang = np.mod(np.degrees(np.arctan2(dy[ok], dx[ok])), 90.0)
    hist, _ = np.histogram(ang, bins=90, range=(0.0, 90.0), weights=length[ok])
    peak = float(np.argmax(hist)) + 0.5
    near = np.abs((ang - peak + 45.0) % 90.0 - 45.0) <= 1.0
    turn = peak + float(np.median((ang[near] - peak + 45.0) % 90.0 - 45.0))
    return 0.0 if abs(turn) < 1e-9 or abs(turn - 90.0) < 1e-9 else math.radians(turn)


def _turned(rows: list[Any], turn: float) -> list[Any]:
    """Points (x, y) or segments (x0, y0, x1, y1) turned by -turn about the first point."""
    if not turn or not rows:
        return rows
    arr = np.asarray(rows, dtype=np.float64)
    c, s = math.cos(turn), math.sin(turn)
    x0, y0 = arr[0, 0], arr[0, 1]
    out = arr.copy()
    for i in range(0, arr.shape[1], 2):
        x, y = arr[:, i] - x0, arr[:, i + 1] - y0
        out[:, i], out[:, i + 1] = c * x + s * y, -s * x + c * y
    return [tuple(r) for r in out.tolist()]


def _gather_one(  # noqa: PLR0917 - the collectors of one pass
    doc: Any,
    e: Any,
    doors: list[float],
    texts: list[float],
    dims: list[float],
    pts: list[tuple[float, float]],
    segs: list[tuple[float, float, float, float]],
    block_radii: dict[tuple[str, float], list[float]],
) -> None:
    t = e.dxftype()
    if t == "LINE":
        s, en = e.dxf.start, e.dxf.end
        if len(pts) < _MAX_POINTS:
            pts += [(s[0], s[1]), (en[0], en[1])]
        if len(segs) < _MAX_GAP_SEGMENTS:
            segs.append((s[0], s[1], en[0], en[1]))
    elif t == "LWPOLYLINE":
        arr = np.asarray(e.lwpoints.values, dtype=np.float64).reshape(-1, 5)  # x, y, sw, ew, bulge
        if _mirrored_ocs(e):  # drawn in an OCS with extrusion (0, 0, -1): x runs the other way
            arr = arr * np.array([-1.0, 1.0, 1.0, 1.0, 1.0])  # a copy: the entity's own points stay
        vs = list(zip(arr[:, 0].tolist(), arr[:, 1].tolist(), arr[:, 4].tolist(), strict=True))
        if len(pts) < _MAX_POINTS:
            pts += [(v[0], v[1]) for v in vs[:: max(1, len(vs) // 64)]]
        if len(segs) >= _MAX_GAP_SEGMENTS and len(vs) > 4:
            return  # no more wall gaps are looked at, and a long outline holds no door bulge
        for a, b in zip(vs, vs[1:] + (vs[:1] if e.closed else []), strict=False):
            if abs(a[2]) < 1e-9:
                segs.append((a[0], a[1], b[0], b[1]))
            elif len(vs) <= 4 and 0.27 < abs(a[2]) < 0.58:
                # a 60°..120° bulge in a small symbol (leaf and swing); a bulge in a room's
                # outline is a rounded corner, not a door
                theta = 4 * math.atan(abs(a[2]))
                chord = math.hypot(b[0] - a[0], b[1] - a[1])
                if chord > 0:
                    doors.append(chord / (2 * math.sin(theta / 2)))
    elif t == "ARC":
        sweep = (float(e.dxf.end_angle) - float(e.dxf.start_angle)) % 360
        c = e.dxf.center
        pts.append((-c[0] if _mirrored_ocs(e) else c[0], c[1]))
        if 60 <= sweep <= 120:
            doors.append(float(e.dxf.radius))
    elif t in ("TEXT", "MTEXT"):
        h = float(e.dxf.get("height" if t == "TEXT" else "char_height", 0.0) or 0.0)
        if h > 0:
            texts.append(h)
    elif t == "DIMENSION":
        m = float(e.get_measurement())
        if math.isfinite(m) and m > 0:
            dims.append(m)
    elif t == "INSERT":
        # a block's swings count once per block and scale: 40 copies of one chair block
        # are one piece of evidence, not forty
        dxf = e.dxf
        ip = dxf.insert
        pts.append((-ip[0] if _mirrored_ocs(e) else ip[0], ip[1]))
        scale = abs(float(vars(dxf).get("xscale", 1.0)))
        key = (str(dxf.name), round(scale, 4))
        if key not in block_radii:
            block_radii[key] = _block_door_radii(doc, str(e.dxf.name))
            doors += [r * scale for r in block_radii[key]]
    elif t == "POLYLINE":
        pts += [(v.dxf.location[0], v.dxf.location[1]) for v in e.vertices]


def _gather_block(doc: Any, name: str, scale: float, into: tuple[list[Any], ...]) -> None:
    """The evidence of one block's contents, scaled by its reference's scale, added to ``into``
    (door radii, text heights, dimension lengths, points, segments)."""
    block = doc.blocks.get(name)
    if block is None or (block.block is not None and block.block.is_xref):
        return
    got: tuple[list[Any], ...] = ([], [], [], [], [])
    nested: dict[tuple[str, float], list[float]] = {}
    for i, e in enumerate(block):
        if i >= 4 * _MAX_SAMPLES:
            break
        try:
            _gather_one(doc, e, got[0], got[1], got[2], got[3], got[4], nested)
        except Exception:  # noqa: BLE001 - evidence is a heuristic; an odd entity adds none
            continue
    for k in range(3):
        into[k].extend(v * scale for v in got[k])
    into[3].extend((x * scale, y * scale) for x, y in got[3])
    into[4].extend(tuple(v * scale for v in sg) for sg in got[4])


def _mirrored_ocs(e: Any) -> bool:
    """An entity in the OCS of extrusion (0, 0, -1) (how CAD mirrors arcs and polylines):
    its x is the world's -x. Other tilted extrusions are too rare in plans to matter here."""
    ex = vars(e.dxf).get("extrusion")
    return ex is not None and ex[2] < 0 and abs(ex[0]) < 1e-9 and abs(ex[1]) < 1e-9


def _block_door_radii(doc: Any, name: str) -> list[float]:
    block = doc.blocks.get(name)
    if block is None or (block.block is not None and block.block.is_xref):
        return []
    out = []
    for i, e in enumerate(block):
        if i > 200:
            break
        if e.dxftype() == "ARC":
            sweep = (float(e.dxf.end_angle) - float(e.dxf.start_angle)) % 360
            if 60 <= sweep <= 120:
                out.append(float(e.dxf.radius))
    return out[:2]  # a double door has two leaves; more is a pattern, not doors


def _extent(pts: list[tuple[float, float]]) -> float:
    if not pts:
        return 0.0
    arr = np.asarray(pts[:_MAX_POINTS], dtype=np.float64)
    arr = arr[np.isfinite(arr).all(axis=1)]
    if not len(arr):
        return 0.0
    # the bulk: points further than the 10..90 % range's own width beyond it are strays
    # (a title block, a slip at 1e7) and do not widen it
    widths = []
    for axis in (0, 1):
        v = arr[:, axis]
        q10, q90 = np.percentile(v, [10, 90])
        r = q90 - q10
        kept = v[(v >= q10 - r) & (v <= q90 + r)]
        widths.append(float(kept.max() - kept.min()) if len(kept) else 0.0)
    return max(widths)


def _wall_gaps(segs: list[tuple[float, float, float, float]]) -> list[float]:
    """Distances between nearby parallel axis-aligned segments that overlap (double wall lines):
    for each segment (sorted by offset, then extent), the first of the next 11 that lies
    further on, overlaps it by more than half the shorter one and by more than twice the gap."""
    if not segs:
        return []
    arr = np.asarray(segs[:_MAX_GAP_SEGMENTS], dtype=np.float64)
    out: list[float] = []
    for axis in (0, 1):
        a0, b0, a1, b1 = (arr[:, i] for i in ((0, 1, 2, 3) if axis == 0 else (1, 0, 3, 2)))
        length = np.abs(a1 - a0)
        # in line with the axis within about 0.1° (walls drawn at an angle, turned to the axis
        # by their main direction, keep the CAD's rounding); each at its middle's offset
        keep = (length > 0) & (np.abs(b1 - b0) <= _ALIGNED * np.maximum(length, 1e-9))
        b, lo, hi = (0.5 * (b0 + b1))[keep], np.minimum(a0, a1)[keep], np.maximum(a0, a1)[keep]
        order = np.lexsort((hi, lo, b))
        b, lo, hi = b[order], lo[order], hi[order]
        gaps = np.zeros(len(b))
        done = np.zeros(len(b), dtype=bool)
        for k in range(1, min(12, len(b))):
            gap = b[k:] - b[:-k]
            overlap = np.minimum(hi[:-k], hi[k:]) - np.maximum(lo[:-k], lo[k:])
            ok = (
                (gap > 1e-6 * np.maximum(hi[:-k] - lo[:-k], hi[k:] - lo[k:]))  # not float noise
                & (overlap > 0.5 * np.minimum(hi[:-k] - lo[:-k], hi[k:] - lo[k:]))
                & (overlap > 2 * gap)
            )
            first = ok & ~done[:-k]
            gaps[:-k][first] = gap[first]
            done[:-k] |= ok
        out += gaps[done].tolist()
    return out[:_MAX_SAMPLES]
