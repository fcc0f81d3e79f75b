"""Read a DXF floor plan into a :class:`~isana.mapping.plan.FloorPlan` (the only ezdxf importer).

Every entity a floor plan uses becomes polylines in metres in the map frame: LINE, LWPOLYLINE
(bulges too), POLYLINE, ARC, CIRCLE, ELLIPSE, SPLINE, SOLID/TRACE, HATCH boundaries, INSERT
(blocks exploded with their transforms, nested, MINSERT grids and ATTRIBs), TEXT and MTEXT
(formatting codes stripped). Object coordinate systems (extrusion (0, 0, -1) on mirrored
blocks) are resolved through ezdxf's OCS and block matrices before anything is kept.

A damaged file is read again with ``ezdxf.recover``; what it repaired becomes map issues.
"""

from __future__ import annotations

import hashlib
import math
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from isana.errors import MapError
from isana.mapping.model import MapIssue
from isana.mapping.plan import FloorPlan, PlanArc, PlanShape, PlanText

__all__ = [
    "UNIT_SCALES",
    "parse_layer_rules",
    "read_floorplan",
]

#: drawing unit name -> metres per unit
UNIT_SCALES: dict[str, float] = {"mm": 0.001, "cm": 0.01, "dm": 0.1, "m": 1.0, "in": 0.0254, "ft": 0.3048}

#: $INSUNITS code -> unit name (codes from the DXF reference)
_INSUNITS: dict[int, str] = {1: "in", 2: "ft", 4: "mm", 5: "cm", 6: "m", 14: "dm"}

#: categories a ``--layers`` rule may name
LAYER_CATEGORIES = ("wall", "door", "label", "furniture", "stairs", "elevator", "ignore")

_MAX_BLOCK_DEPTH = 16
_FLATTEN_TOL = 0.02  # metres of sagitta when flattening curves


def parse_layer_rules(text: str | Sequence[str] | None) -> tuple[tuple[str, str], ...]:
    """``"wall=A-WALL|Walls,door=Doors"`` -> ``(("wall", "A-WALL"), ("wall", "Walls"), ...)``.

    Patterns are case-insensitive shell globs (``A-WALL*``). MapError on an unknown category.
    """
    if text is None:
        return ()
    parts: list[str] = []
    for chunk in [text] if isinstance(text, str) else list(text):
        parts += [p for p in chunk.split(",") if p.strip()]
    rules: list[tuple[str, str]] = []
    for part in parts:
        if "=" not in part:
            raise MapError(
                f"--layers {part!r}: expected CATEGORY=LAYER (categories: {', '.join(LAYER_CATEGORIES)})"
            )
        cat, _, names = part.partition("=")
        cat = cat.strip().lower()
        if cat.endswith("s") and cat[:-1] in LAYER_CATEGORIES:
            cat = cat[:-1]
        if cat not in LAYER_CATEGORIES:
            raise MapError(
                f"--layers {part!r}: unknown category {cat!r}; use one of {', '.join(LAYER_CATEGORIES)}"
            )
        for name in names.split("|"):
            if name.strip():
                rules.append((cat, name.strip()))
    return tuple(rules)


@contextmanager
def map_errors(path: Path) -> Iterator[None]:
    """Turn ezdxf's and the OS's errors into one MapError naming the file."""
    import ezdxf

    try:
        yield
    except MapError:
        raise
    except OSError as err:
        raise MapError(f"{path}: cannot read the file ({err.strerror or err})") from None
    except (ezdxf.DXFError, UnicodeDecodeError, EOFError, ValueError, TypeError, KeyError, IndexError) as err:
        raise MapError(f"{path}: not a readable DXF file ({_short(err)}); export it again as DXF") from err


def read_floorplan(
    path: str | Path,
    units: str | None = None,
    layers: str | Sequence[str] | Sequence[tuple[str, str]] | None = None,
    *,
    recover: bool = False,
) -> FloorPlan:
    """Read one DXF floor into a FloorPlan in metres.

    ``units`` overrides ``$INSUNITS`` (mm, cm, m, in, ft); ``layers`` are ``--layers`` rules
    (a string, or ``(category, pattern)`` pairs) stored for the classifier. A file ezdxf cannot
    read normally is read again with ``ezdxf.recover`` (or at once with ``recover=True``).

    Raises:
        MapError: the file is missing, empty, not DXF, or damaged beyond recovery.
    """
    p = Path(path)
    rules = _coerce_rules(layers)
    if units is not None and units not in UNIT_SCALES:
        raise MapError(f"--units {units!r}: expected one of {', '.join(UNIT_SCALES)}")
    data = _read_bytes(p)
    digest = hashlib.sha256(data).hexdigest()
    issues: list[MapIssue] = []
    with _captured_ezdxf_log() as log_lines:
        doc = _open_document(p, data, recover, issues)
        with map_errors(p):
            unit_name, scale = _drawing_units(doc, units, issues, p)
            reader = _EntityReader(doc, scale)
            reader.read_layout(doc.modelspace())
    issues += reader.issues
    if log_lines:
        issues.append(
            MapIssue("dxf_warnings", f"{p.name}: ezdxf reported {len(log_lines)} problems while reading")
        )
        issues += [MapIssue("dxf_warning", f"{p.name}: {_short(Exception(line))}") for line in log_lines[:20]]
    if not reader.shapes and not reader.texts:
        raise MapError(f"{p}: the drawing's modelspace holds no geometry; is this the right file?")
    return FloorPlan(
        source=str(p),
        shapes=tuple(reader.shapes),
        texts=tuple(reader.texts),
        units=unit_name,
        metres_per_unit=scale,
        sha256=digest,
        layers=tuple(sorted(reader.layers_used)),
        layer_rules=rules,
        entity_counts=dict(sorted(reader.counts.items())),
        issues=tuple(issues),
    )


@contextmanager
def _captured_ezdxf_log() -> Iterator[list[str]]:
    """Collect ezdxf's log messages (it warns while recovering) instead of letting them reach stderr:
    the command line prints one line, and the map lists them as issues."""
    import logging

    lines: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            if record.levelno >= logging.WARNING:
                lines.append(record.getMessage())

    logger = logging.getLogger("ezdxf")
    handler = _Collect()
    old_propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield lines
    finally:
        logger.removeHandler(handler)
        logger.propagate = old_propagate


def _coerce_rules(layers: Any) -> tuple[tuple[str, str], ...]:
    if layers is None:
        return ()
    if isinstance(layers, str):
        return parse_layer_rules(layers)
    items = list(layers)
    if all(isinstance(i, str) for i in items):
        return parse_layer_rules(items)
    out = []
    for item in items:
        cat, pat = item
        out += list(parse_layer_rules(f"{cat}={pat}"))
    return tuple(out)


def _short(err: BaseException) -> str:
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def _read_bytes(p: Path) -> bytes:
    if not p.exists():
        raise MapError(f"{p}: no such file; check the path")
    if not p.is_file():
        raise MapError(f"{p}: is not a file (expected a DXF floor plan)")
    try:
        data = p.read_bytes()
    except OSError as err:
        raise MapError(f"{p}: cannot read the file ({err.strerror or err})") from None
    if not data.strip():
        raise MapError(f"{p}: the file is empty; expected a DXF floor plan")
    return data


def _looks_like_dxf(data: bytes) -> bool:
    if data.startswith(b"AutoCAD Binary DXF"):
        return True
    head = data[:4096]
    if b"\x00" in head:
        return False
    text = head.decode("latin-1").upper()
    return "SECTION" in text or "EOF" in text.strip()[-8:]


def _open_document(p: Path, data: bytes, recover: bool, issues: list[MapIssue]) -> Any:
    import ezdxf
    from ezdxf import recover as dxf_recover

    if not _looks_like_dxf(data):
        raise MapError(f"{p}: not a DXF file (no SECTION header found); export the plan as DXF")
    if not recover:
        try:
            return ezdxf.readfile(str(p))
        except OSError as err:
            raise MapError(f"{p}: cannot read the file ({err.strerror or err})") from None
        except Exception:  # noqa: BLE001 - any damage: fall back to the recover module below
            pass
    try:
        doc, auditor = dxf_recover.readfile(str(p))
    except Exception as err:  # noqa: BLE001 - any failure of recovery means unusable input
        raise MapError(f"{p}: not a readable DXF file, even in recover mode ({_short(err)})") from None
    fixes = list(getattr(auditor, "fixes", []))
    errors = list(getattr(auditor, "errors", []))
    issues.append(
        MapIssue(
            "recovered",
            f"{p.name}: damaged DXF read in recover mode ({len(fixes)} fixes, {len(errors)} unfixed errors)",
        )
    )
    for entry in (fixes + errors)[:20]:
        issues.append(MapIssue("recover_fix", f"{p.name}: {_short(Exception(entry.message))}"))
    return doc


def _drawing_units(doc: Any, units: str | None, issues: list[MapIssue], p: Path) -> tuple[str, float]:
    if units is not None:
        return units, UNIT_SCALES[units]
    code = doc.header.get("$INSUNITS", 0)
    try:
        name = _INSUNITS.get(int(code))
    except (TypeError, ValueError):
        name = None
    if name is not None:
        return name, UNIT_SCALES[name]
    # unitless drawing: guess from its size (a floor is 5 m .. 500 m across)
    size = _extent_size(doc)
    if size > 5000:
        guess = "mm"
    elif size > 800:
        guess = "cm"
    else:
        guess = "m"
    issues.append(
        MapIssue(
            "units_guessed",
            f"{p.name}: $INSUNITS={code} says no unit; assumed {guess} from the drawing's size "
            f"({size:.0f} units across); pass --units to be sure",
        )
    )
    return guess, UNIT_SCALES[guess]


def _extent_size(doc: Any) -> float:
    xs: list[float] = []
    ys: list[float] = []
    for e in doc.modelspace().query("LINE LWPOLYLINE"):
        try:
            if e.dxftype() == "LINE":
                pts = [e.dxf.start, e.dxf.end]
            else:
                pts = list(e.get_points("xy"))
        except Exception:  # noqa: BLE001 - sizing is a heuristic; skip odd entities
            continue
        for pt in pts:
            xs.append(pt[0])
            ys.append(pt[1])
        if len(xs) > 20000:
            break
    if not xs:
        return 0.0
    return max(
        float(np.percentile(xs, 99) - np.percentile(xs, 1)),
        float(np.percentile(ys, 99) - np.percentile(ys, 1)),
    )


# --------------------------------------------------------------------------------------------
# entity reading


@dataclass(slots=True)
class _Local:
    """A primitive in some block's coordinates (3-D, drawing units) before the final scale."""

    pts: np.ndarray  # (N, 3)
    closed: bool
    layer: str  # "0" means: inherit the reference's layer
    dxftype: str
    arc: np.ndarray | None = None  # rows: centre, start, end, mid (3-D), for arc-like curves
    arc_full: bool = False
    ratio: float = 1.0
    block: str = ""


@dataclass(slots=True)
class _LocalText:
    text: str
    pos: np.ndarray  # (3,)
    height_vec: np.ndarray  # (3,) a vector of text height length, to scale with transforms
    layer: str
    dxftype: str
    block: str = ""


@dataclass
class _EntityReader:
    doc: Any
    scale: float
    shapes: list[PlanShape] = field(default_factory=list)
    texts: list[PlanText] = field(default_factory=list)
    issues: list[MapIssue] = field(default_factory=list)
    counts: Counter[str] = field(default_factory=Counter)
    layers_used: set[str] = field(default_factory=set)
    _blocks: dict[str, tuple[list[_Local], list[_LocalText]]] = field(default_factory=dict)
    _hidden_layers: set[str] = field(default_factory=set)
    _in_progress: set[str] = field(default_factory=set)
    _skipped: Counter[str] = field(default_factory=Counter)
    _bases: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for layer in self.doc.layers:
            try:
                if layer.is_frozen() or not layer.is_on():
                    self._hidden_layers.add(layer.dxf.name)
            except Exception:  # noqa: BLE001 - a damaged layer table entry: treat as visible
                continue

    # top level ---------------------------------------------------------------------------
    def read_layout(self, layout: Iterable[Any]) -> None:
        tol = _FLATTEN_TOL / max(self.scale, 1e-9)
        for entity in layout:
            dxftype = entity.dxftype()
            self.counts[dxftype] += 1
            handle = str(getattr(entity.dxf, "handle", "") or "")
            try:
                locals_, texts = self._read_entity(entity, tol, depth=0)
            except MapError:
                raise
            except Exception as err:  # noqa: BLE001 - one broken entity must not sink the plan
                self.issues.append(
                    MapIssue("bad_entity", f"{dxftype} {handle}: skipped, could not be read ({_short(err)})")
                )
                continue
            for loc in locals_:
                self._emit_shape(loc, handle)
            for t in texts:
                self._emit_text(t, handle)
        if self._skipped:
            names = ", ".join(f"{k} ×{v}" for k, v in sorted(self._skipped.items()))
            self.issues.append(MapIssue("entities_skipped", f"entities not used for the map: {names}"))

    def _emit_shape(self, loc: _Local, handle: str) -> None:
        if loc.layer in self._hidden_layers:
            self._skipped["on hidden layers"] += 1
            return
        pts = loc.pts[:, :2] * self.scale  # a new contiguous (N, 2) array
        if len(pts) == 0 or not math.isfinite(float(pts.sum())):
            self._skipped["non-finite geometry"] += 1
            return
        arc = None
        if loc.arc is not None:
            (cx, cy), (sx, sy), (ex, ey), (mx, my) = (loc.arc[:, :2] * self.scale).tolist()
            arc = PlanArc(
                centre_x_m=cx,
                centre_y_m=cy,
                radius_m=math.hypot(sx - cx, sy - cy),
                start_x_m=sx,
                start_y_m=sy,
                end_x_m=ex,
                end_y_m=ey,
                sweep_deg=360.0 if loc.arc_full else _sweep_deg((cx, cy), (sx, sy), (mx, my), (ex, ey)),
                full=loc.arc_full,
                ratio=loc.ratio,
            )
        self.layers_used.add(loc.layer)
        self.shapes.append(PlanShape(pts, loc.closed, loc.layer, loc.dxftype, handle, loc.block, arc))

    def _emit_text(self, t: _LocalText, handle: str) -> None:
        if t.layer in self._hidden_layers:
            return
        text = " ".join(t.text.split())
        if not text:
            return
        pos = t.pos[:2] * self.scale
        if not np.all(np.isfinite(pos)):
            return
        self.layers_used.add(t.layer)
        self.texts.append(
            PlanText(
                text=text,
                x_m=float(pos[0]),
                y_m=float(pos[1]),
                height_m=float(np.hypot(*t.height_vec[:2])) * self.scale,
                layer=t.layer,
                dxftype=t.dxftype,
                handle=handle,
                block=t.block,
            )
        )

    # one entity, in its own coordinates ------------------------------------------------------
    def _read_entity(self, e: Any, tol: float, depth: int) -> tuple[list[_Local], list[_LocalText]]:
        t = e.dxftype()
        layer = str(e.dxf.get("layer", "0") or "0")
        if t == "LINE":
            s, en = e.dxf.start, e.dxf.end
            return [_Local(np.array([[s.x, s.y, s.z], [en.x, en.y, en.z]]), False, layer, t)], []
        if t == "LWPOLYLINE":
            return self._lwpolyline(e, layer, tol), []
        if t == "POLYLINE":
            return self._polyline(e, layer, tol), []
        if t in ("ARC", "CIRCLE", "ELLIPSE"):
            return [self._arc_like(e, layer, tol)], []
        if t == "SPLINE":
            return [self._spline(e, layer, tol)], []
        if t in ("SOLID", "TRACE", "3DFACE"):
            pts = [e.dxf.get(f"vtx{i}") for i in range(4)]
            pts = [p for p in pts if p is not None]
            if t != "3DFACE" and len(pts) == 4:
                pts = [pts[0], pts[1], pts[3], pts[2]]  # SOLID vertex order is zig-zag
                ocs = e.ocs()
                pts = [ocs.to_wcs(p) for p in pts]
            return [_Local(np.array([[p[0], p[1], p[2]] for p in pts]), True, layer, t)], []
        if t == "HATCH":
            return self._hatch(e, layer, tol), []
        if t in ("INSERT", "MINSERT"):
            return self._insert(e, layer, tol, depth)
        if t in ("TEXT", "ATTRIB", "ATTDEF"):
            if t == "ATTDEF":
                return [], []
            return [], [self._text(e, layer)]
        if t == "MTEXT":
            return [], [self._mtext(e, layer)]
        self._skipped[t] += 1
        return [], []

    def _lwpolyline(self, e: Any, layer: str, tol: float) -> list[_Local]:
        pts = np.array(e.lwpoints.values, dtype=np.float64).reshape(-1, 5)[:, (0, 1, 4)]
        closed = bool(e.closed)
        extrusion = e.dxf.get("extrusion", (0.0, 0.0, 1.0))
        if len(pts) and not np.any(pts[:, 2]) and tuple(extrusion) == (0.0, 0.0, 1.0):
            pts[:, 2] = float(e.dxf.get("elevation", 0.0) or 0.0)  # the bulge column becomes z
            return [_Local(pts, closed, layer, "LWPOLYLINE")]
        return self._bulged(e, pts, closed, layer, tol)

    def _bulged(self, e: Any, pts: np.ndarray, closed: bool, layer: str, tol: float) -> list[_Local]:
        """Straight runs as polylines and every bulged segment as an arc (door swings drawn so)."""
        from ezdxf.math import Vec2, bulge_to_arc

        ocs = e.ocs()
        elev = float(e.dxf.get("elevation", 0.0) or 0.0)

        def wcs(x: float, y: float) -> list[float]:
            v = ocs.to_wcs((x, y, elev))
            return [v.x, v.y, v.z]

        out: list[_Local] = []
        run: list[list[float]] = []
        n = len(pts)
        last = n if closed else n - 1
        for i in range(last):
            x0, y0, b = pts[i]
            x1, y1, _ = pts[(i + 1) % n]
            if not run:
                run.append(wcs(x0, y0))
            if abs(b) < 1e-12:
                run.append(wcs(x1, y1))
                continue
            if len(run) >= 2:
                out.append(_Local(np.array(run), False, layer, "LWPOLYLINE"))
            run = []
            centre, a0, a1, r = bulge_to_arc(Vec2(x0, y0), Vec2(x1, y1), b)
            span = (a1 - a0) % (2 * math.pi)
            steps = max(
                2, math.ceil(span / (2 * math.acos(max(-1.0, min(1.0, 1 - tol / max(r, 1e-12)))) + 1e-12))
            )
            steps = min(steps, 256)
            angles = [a0 + span * k / steps for k in range(steps + 1)]
            arc_pts = [wcs(centre.x + r * math.cos(a), centre.y + r * math.sin(a)) for a in angles]
            if b < 0:  # drawn clockwise: keep the drawing's direction
                arc_pts.reverse()
            am = a0 + span / 2
            arc = np.array(
                [
                    wcs(centre.x, centre.y),
                    arc_pts[0],
                    arc_pts[-1],
                    wcs(centre.x + r * math.cos(am), centre.y + r * math.sin(am)),
                ]
            )
            out.append(_Local(np.array(arc_pts), False, layer, "LWPOLYLINE", arc=arc))
        if len(run) >= 2:
            out.append(_Local(np.array(run), closed and not out, layer, "LWPOLYLINE"))
        return out

    def _polyline(self, e: Any, layer: str, tol: float) -> list[_Local]:
        if e.is_polygon_mesh or e.is_poly_face_mesh:
            self._skipped["POLYLINE mesh"] += 1
            return []
        return self._via_path(e, layer, tol, bool(e.is_closed), "POLYLINE")

    def _via_path(self, e: Any, layer: str, tol: float, closed: bool, t: str) -> list[_Local]:
        from ezdxf import path as dxf_path

        p = dxf_path.make_path(e)
        out: list[_Local] = []
        for sub in p.sub_paths() if p.has_sub_paths else [p]:
            verts = list(sub.flattening(tol))
            if len(verts) >= 1:
                out.append(_Local(np.array([[v.x, v.y, v.z] for v in verts]), closed, layer, t))
        return out

    def _arc_like(self, e: Any, layer: str, tol: float) -> _Local:
        from ezdxf.math import Vec3

        t = e.dxftype()
        if t == "ELLIPSE":
            ce = e.construction_tool()
            verts = list(e.flattening(tol))
            centre = ce.center
            full = abs(abs(ce.end_param - ce.start_param) - 2 * math.pi) < 1e-6 or math.isclose(
                ce.start_param % (2 * math.pi), ce.end_param % (2 * math.pi), abs_tol=1e-9
            )
            span = (ce.end_param - ce.start_param) % (2 * math.pi) or 2 * math.pi
            mid_param = ce.start_param + span / 2
            mid = next(iter(ce.vertices([mid_param])))
            start, end = ce.start_point, ce.end_point
            ratio = float(ce.ratio)
        elif tuple(e.dxf.get("extrusion", (0.0, 0.0, 1.0))) == (0.0, 0.0, 1.0):
            return _plain_arc(e, layer, t, tol)  # the common case, without ezdxf's per-vertex objects
        else:
            ocs = e.ocs()
            centre = ocs.to_wcs(e.dxf.center)
            r = float(e.dxf.radius)
            if t == "CIRCLE":
                verts = list(e.flattening(max(tol, r * 1e-3)))
                start = end = ocs.to_wcs(Vec3(e.dxf.center) + Vec3(r, 0, 0))
                mid = ocs.to_wcs(Vec3(e.dxf.center) - Vec3(r, 0, 0))
                full = True
            else:
                verts = list(e.flattening(max(tol, r * 1e-4) if r > 0 else tol))
                a0 = math.radians(e.dxf.start_angle)
                a1 = math.radians(e.dxf.end_angle)
                span = (a1 - a0) % (2 * math.pi)
                am = a0 + span / 2
                c = e.dxf.center
                start = ocs.to_wcs((c.x + r * math.cos(a0), c.y + r * math.sin(a0), c.z))
                end = ocs.to_wcs((c.x + r * math.cos(a1), c.y + r * math.sin(a1), c.z))
                mid = ocs.to_wcs((c.x + r * math.cos(am), c.y + r * math.sin(am), c.z))
                full = False
            ratio = 1.0
        pts = (
            np.array([[v.x, v.y, v.z] for v in verts])
            if verts
            else np.array([[centre.x, centre.y, centre.z]])
        )
        arc = np.array([[p[0], p[1], p[2]] for p in (centre, start, end, mid)], dtype=np.float64)
        return _Local(pts, full, layer, t, arc=arc, arc_full=full, ratio=ratio)

    def _spline(self, e: Any, layer: str, tol: float) -> _Local:
        verts = list(e.flattening(tol))
        pts = np.array([[v.x, v.y, v.z] for v in verts], dtype=np.float64)
        closed = bool(e.closed) or (len(pts) > 2 and np.allclose(pts[0], pts[-1]))
        arc = _fit_arc(pts) if len(pts) >= 3 and not closed else None
        return _Local(pts, closed, layer, "SPLINE", arc=arc)

    def _hatch(self, e: Any, layer: str, tol: float) -> list[_Local]:
        from ezdxf import path as dxf_path

        out = []
        for p in dxf_path.from_hatch(e):
            verts = list(p.flattening(tol))
            if len(verts) >= 2:
                out.append(_Local(np.array([[v.x, v.y, v.z] for v in verts]), True, layer, "HATCH"))
        return out

    def _text(self, e: Any, layer: str) -> _LocalText:
        ocs = e.ocs()
        halign = int(e.dxf.get("halign", 0) or 0)
        valign = int(e.dxf.get("valign", 0) or 0)
        height = float(e.dxf.get("height", 1.0) or 1.0)
        rot = math.radians(float(e.dxf.get("rotation", 0.0) or 0.0))
        text = e.plain_text()
        width = 0.6 * height * max(len(text), 1) * float(e.dxf.get("width", 1.0) or 1.0)
        if (halign or valign) and e.dxf.hasattr("align_point"):
            base = e.dxf.align_point
        else:
            base = e.dxf.insert
        # offset from the anchor to the visual centre, in the text's own direction
        dx = {0: 0.5, 1: 0.0, 2: -0.5, 3: 0.0, 4: 0.0, 5: 0.0}.get(halign, 0.0) * width
        dy = {0: 0.5, 1: 0.5, 2: 0.0, 3: -0.5}.get(valign, 0.5) * height
        if halign == 4:  # middle: centre in both directions
            dy = 0.0
        cx = base[0] + dx * math.cos(rot) - dy * math.sin(rot)
        cy = base[1] + dx * math.sin(rot) + dy * math.cos(rot)
        pos = ocs.to_wcs((cx, cy, base[2] if len(base) > 2 else 0.0))
        hv = ocs.to_wcs((0.0, height, 0.0)) if ocs.uz != (0, 0, 1) else (0.0, height, 0.0)
        return _LocalText(
            text, np.array([pos[0], pos[1], pos[2]]), np.array([hv[0], hv[1], hv[2]]), layer, e.dxftype()
        )

    def _mtext(self, e: Any, layer: str) -> _LocalText:
        text = e.plain_text(split=False)
        height = float(e.dxf.get("char_height", 1.0) or 1.0)
        lines = [ln for ln in text.splitlines() if ln.strip()] or [""]
        width = float(e.dxf.get("width", 0.0) or 0.0) or 0.6 * height * max(len(ln) for ln in lines)
        tot_h = height * 1.6 * len(lines)
        att = int(e.dxf.get("attachment_point", 1) or 1)
        col = (att - 1) % 3  # 0 left, 1 centre, 2 right
        row = (att - 1) // 3  # 0 top, 1 middle, 2 bottom
        dx = (0.5 - 0.5 * col) * width
        dy = (-0.5 + 0.5 * row) * tot_h
        ins = e.dxf.insert
        direction = e.dxf.get("text_direction", None)
        if direction is not None and (direction[0] or direction[1]):
            rot = math.atan2(direction[1], direction[0])
        else:
            rot = math.radians(float(e.dxf.get("rotation", 0.0) or 0.0))
        cx = ins[0] + dx * math.cos(rot) - dy * math.sin(rot)
        cy = ins[1] + dx * math.sin(rot) + dy * math.cos(rot)
        return _LocalText(
            " ".join(text.split()), np.array([cx, cy, ins[2]]), np.array([0.0, height, 0.0]), layer, "MTEXT"
        )

    # blocks ---------------------------------------------------------------------------------
    def _insert(self, e: Any, layer: str, tol: float, depth: int) -> tuple[list[_Local], list[_LocalText]]:
        name = str(e.dxf.name)
        if depth >= _MAX_BLOCK_DEPTH:
            self.issues.append(
                MapIssue("deep_blocks", f"block {name!r}: nested deeper than {_MAX_BLOCK_DEPTH}; cut")
            )
            return [], []
        block = self.doc.blocks.get(name)
        if block is None:
            self.issues.append(MapIssue("missing_block", f"INSERT of undefined block {name!r}: skipped"))
            return [], []
        if block.block is not None and (block.block.is_xref or block.block.is_xref_overlay):
            self._skipped["external reference"] += 1
            return [], []
        prims, texts = self._block_contents(name, tol, depth)
        out: list[_Local] = []
        out_t: list[_LocalText] = []
        inserts = list(e.multi_insert()) if e.dxftype() == "MINSERT" or _is_grid(e) else [e]
        base = self._base_point(name, block)
        for ins in inserts:
            m = insert_matrix(ins, base)
            for loc in prims:
                out.append(
                    _Local(
                        _apply(m, loc.pts),
                        loc.closed,
                        layer if loc.layer == "0" else loc.layer,
                        loc.dxftype,
                        None if loc.arc is None else _apply(m, loc.arc),
                        loc.arc_full,
                        loc.ratio,
                        name if not loc.block else f"{name}/{loc.block}",
                    )
                )
            for t in texts:
                out_t.append(
                    _LocalText(
                        t.text,
                        _apply(m, t.pos[None, :])[0],
                        _apply(m, t.height_vec[None, :], translate=False)[0],
                        layer if t.layer == "0" else t.layer,
                        t.dxftype,
                        name if not t.block else f"{name}/{t.block}",
                    )
                )
        for attrib in getattr(e, "attribs", []):
            if not attrib.is_invisible:
                out_t.append(self._text(attrib, str(attrib.dxf.get("layer", layer) or layer)))
        return out, out_t

    def _base_point(self, name: str, block: Any) -> tuple[float, float, float]:
        cached = self._bases.get(name)
        if cached is None:
            bp = block.block.dxf.get("base_point", (0.0, 0.0, 0.0)) if block.block is not None else (0, 0, 0)
            cached = self._bases[name] = (float(bp[0]), float(bp[1]), float(bp[2]))
        return cached

    def _block_contents(self, name: str, tol: float, depth: int) -> tuple[list[_Local], list[_LocalText]]:
        cached = self._blocks.get(name)
        if cached is not None:
            return cached
        if name in self._in_progress:
            self.issues.append(
                MapIssue("block_cycle", f"block {name!r} contains itself; the inner copy is skipped")
            )
            return [], []
        self._in_progress.add(name)
        prims: list[_Local] = []
        texts: list[_LocalText] = []
        for sub in self.doc.blocks.get(name):
            t = sub.dxftype()
            if t in ("ATTDEF",):
                continue
            try:
                p, tx = self._read_entity(sub, tol, depth + 1)
            except MapError:
                raise
            except Exception as err:  # noqa: BLE001 - a broken entity inside a block: skip it
                self.issues.append(MapIssue("bad_entity", f"{t} in block {name!r}: skipped ({_short(err)})"))
                continue
            prims += p
            texts += tx
        self._in_progress.discard(name)
        self._blocks[name] = (prims, texts)
        return prims, texts


def insert_matrix(ins: Any, base: tuple[float, float, float]) -> np.ndarray:
    """The 4 × 4 row-vector matrix of a block reference (as ezdxf's ``Insert.matrix44()``).

    Computed directly for the usual extrusion (0, 0, 1); any other extrusion goes through ezdxf.
    """
    dxf = ins.dxf
    if tuple(dxf.get("extrusion", (0.0, 0.0, 1.0))) != (0.0, 0.0, 1.0):
        mat = ins.matrix44()
        return np.array([list(mat.get_row(i)) for i in range(4)], dtype=np.float64)
    sx = float(dxf.get("xscale", 1.0))
    sy = float(dxf.get("yscale", 1.0))
    sz = float(dxf.get("zscale", 1.0))
    a = math.radians(float(dxf.get("rotation", 0.0)))
    c, s = math.cos(a), math.sin(a)
    m = np.zeros((4, 4))
    m[0, :3] = (sx * c, sx * s, 0.0)
    m[1, :3] = (-sy * s, sy * c, 0.0)
    m[2, :3] = (0.0, 0.0, sz)
    ip = dxf.get("insert", (0.0, 0.0, 0.0))
    m[3, :3] = np.array([ip[0], ip[1], ip[2]], dtype=np.float64) - np.array(base) @ m[:3, :3]
    m[3, 3] = 1.0
    return m


def _plain_arc(e: Any, layer: str, t: str, tol: float) -> _Local:
    """ARC or CIRCLE in the WCS plane: points from numpy, end points exact."""
    c = e.dxf.center
    cx, cy, cz = float(c[0]), float(c[1]), float(c[2])
    r = float(e.dxf.radius)
    full = t == "CIRCLE"
    if full:
        a0, span = 0.0, 2 * math.pi
    else:
        a0 = math.radians(float(e.dxf.start_angle))
        span = (math.radians(float(e.dxf.end_angle)) - a0) % (2 * math.pi) or 2 * math.pi
    if r > tol > 0:
        step = 2 * math.acos(1 - tol / r)
        n = max(2, min(512, math.ceil(span / step)))
    else:
        n = 8
    n = max(n, 8 if full else 2)
    k = np.arange(n) if full else np.arange(n + 1)
    ang = a0 + span * k / n
    pts = np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang), np.full(len(ang), cz)])
    a1 = a0 + span
    am = a0 + span / 2
    arc = np.array(
        [
            [cx, cy, cz],
            [cx + r * math.cos(a0), cy + r * math.sin(a0), cz],
            [cx + r * math.cos(a1), cy + r * math.sin(a1), cz],
            [cx + r * math.cos(am), cy + r * math.sin(am), cz],
        ]
    )
    if full:
        arc[3] = (cx - r, cy, cz)
    return _Local(pts, full, layer, t, arc=arc, arc_full=full)


def _is_grid(e: Any) -> bool:
    return int(e.dxf.get("row_count", 1) or 1) > 1 or int(e.dxf.get("column_count", 1) or 1) > 1


def _apply(m: np.ndarray, pts: np.ndarray, translate: bool = True) -> np.ndarray:
    """Row vectors times an ezdxf Matrix44 (row-major, translation in the last row)."""
    out = pts @ m[:3, :3]
    if translate:
        out = out + m[3, :3]
    return out


def _sweep_deg(c: Sequence[float], s: Sequence[float], m: Sequence[float], e: Sequence[float]) -> float:
    """Unsigned angle from start through mid to end around the centre."""
    a_s = math.atan2(s[1] - c[1], s[0] - c[0])
    a_m = math.atan2(m[1] - c[1], m[0] - c[0])
    a_e = math.atan2(e[1] - c[1], e[0] - c[0])
    ccw_total = (a_e - a_s) % (2 * math.pi)
    ccw_mid = (a_m - a_s) % (2 * math.pi)
    total = ccw_total if ccw_mid <= ccw_total else 2 * math.pi - ccw_total
    return math.degrees(total)


def _fit_arc(pts: np.ndarray) -> np.ndarray | None:
    """Centre/start/end/mid rows when a flattened curve is a circular arc (door swings as SPLINE)."""
    s, e = pts[0], pts[-1]
    m = pts[len(pts) // 2]
    ax, ay = s[0], s[1]
    bx, by = m[0], m[1]
    cx, cy = e[0], e[1]
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    if abs(d) < 1e-12:
        return None
    ux = (
        (ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)
    ) / d
    uy = (
        (ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)
    ) / d
    r = math.hypot(ax - ux, ay - uy)
    if r <= 0:
        return None
    dev = np.abs(np.hypot(pts[:, 0] - ux, pts[:, 1] - uy) - r)
    if float(dev.max()) > 0.03 * r:
        return None
    return np.array([[ux, uy, s[2]], s, e, m], dtype=np.float64)
