"""Walk a DXF layout into PlanShapes and PlanTexts in metres (blocks exploded, OCS resolved)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Sized
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from isana.errors import MapError
from isana.io.dxf_batch import ArcTemplates, ShapeBatch, StackedBlock, plain_insert_matrix
from isana.io.dxf_shapes import (
    Local,
    LocalText,
    apply_matrix,
    arc_like,
    bulged,
    hatch,
    insert_matrix,
    is_grid,
    mtext_entity,
    spline,
    text_entity,
    via_path,
)
from isana.mapping.model import MapIssue
from isana.mapping.plan import PlanShape, PlanText

__all__ = ["EntityReader", "MAX_BLOCK_DEPTH", "PROGRESS_STEP", "repair_text", "short_error"]

MAX_BLOCK_DEPTH = 16
PROGRESS_STEP = 25_000  # entities between progress reports
FLATTEN_TOL_M = 0.02  # metres of sagitta when flattening curves
#: a block reference at least this large (metres), and at least half the drawing's bulk, is a
#: part of the plan (a bound XREF, a floor pasted as one block), not an object in it
PLAN_BLOCK_M = 10.0


def repair_text(text: str, encodings: tuple[str, ...] = ("gb18030", "cp1252")) -> str:
    """A name read in the wrong code page (its bad bytes kept as surrogates) decoded again.

    The raw bytes are tried in the drawing's declared code page and then common ones; what
    none decodes becomes U+FFFD, so every name can be written as UTF-8.
    """
    if not any("\udc80" <= ch <= "\udcff" for ch in text):
        return text
    raw = text.encode("utf-8", "surrogateescape")
    for enc in ("utf-8", *encodings):
        try:
            return raw.decode(enc)
        except (UnicodeDecodeError, LookupError):
            continue
    return raw.decode("utf-8", "replace")


def short_error(err: BaseException) -> str:
    """An exception as one line of at most 160 characters."""
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= 160 else text[:157] + "..."


@dataclass
class EntityReader:
    doc: Any
    scale: float
    shapes: list[PlanShape] = field(default_factory=list)
    texts: list[PlanText] = field(default_factory=list)
    issues: list[MapIssue] = field(default_factory=list)
    counts: Counter[str] = field(default_factory=Counter)
    layers_used: set[str] = field(default_factory=set)
    _blocks: dict[str, tuple[list[Local], list[LocalText]]] = field(default_factory=dict)
    _hidden_layers: set[str] = field(default_factory=set)
    _in_progress: set[str] = field(default_factory=set)
    _skipped: Counter[str] = field(default_factory=Counter)
    _bases: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    _encodings: tuple[str, ...] = ("gb18030", "cp1252")
    _fixed: dict[str, str] = field(default_factory=dict)
    _batch: ShapeBatch = field(default_factory=ShapeBatch)
    _arcs: ArcTemplates | None = None
    _stacks: dict[str, StackedBlock] = field(default_factory=dict)
    plan_extent_m: float = 0.0  # the drawing's bulk across (the unit evidence's extent)
    _plan_blocks: dict[tuple[str, float], float] = field(default_factory=dict)
    _big_blocks: dict[str, bool] = field(default_factory=dict)
    _layout_size: int = 0

    def __post_init__(self) -> None:
        try:  # the code page the header declares is the first guess for undecodable names
            from ezdxf.tools.codepage import toencoding

            declared = toencoding(str(self.doc.header.get("$DWGCODEPAGE", "ANSI_1252")))
            self._encodings = tuple(dict.fromkeys((declared, "gb18030", "cp1252")))
        except Exception:  # noqa: BLE001 - an odd header keeps the defaults
            pass
        for layer in self.doc.layers:
            try:
                if layer.is_frozen() or not layer.is_on():
                    self._hidden_layers.add(layer.dxf.name)
            except Exception:  # noqa: BLE001 - a damaged layer table entry: treat as visible
                continue

    # top level ---------------------------------------------------------------------------
    def read_layout(self, layout: Iterable[Any], progress: Callable[[int], None] | None = None) -> None:
        """Read every entity of a layout; ``progress(n)`` is called every PROGRESS_STEP entities."""
        tol = FLATTEN_TOL_M / max(self.scale, 1e-9)
        self._arcs = ArcTemplates(tol)
        self._layout_size = len(layout) if isinstance(layout, Sized) else 0
        batch = self._batch
        for n, entity in enumerate(layout, start=1):
            if progress is not None and n % PROGRESS_STEP == 0:
                progress(n)
            dxftype = entity.dxftype()
            self.counts[dxftype] += 1
            handle = str(vars(entity.dxf).get("handle", "") or "")
            try:
                if dxftype == "INSERT" and self._plan_block(entity, tol):
                    self._read_plan_block(entity, tol, handle)
                    continue
                locals_, texts = self._read_entity(entity, tol, depth=0)
            except MapError:
                raise
            except Exception as err:  # noqa: BLE001 - one broken entity must not sink the plan
                self.issues.append(
                    MapIssue("bad_entity", f"{dxftype} {handle}: skipped, unreadable ({short_error(err)})")
                )
                continue
            for loc in locals_:
                batch.add(loc, handle)
            for t in texts:
                self._emit_text(t, handle)
        self.shapes += batch.finish(
            self.scale, self._hidden_layers, self._fix, self._skipped, self.layers_used
        )
        if self._skipped:
            names = ", ".join(f"{k} ×{v}" for k, v in sorted(self._skipped.items()))
            self.issues.append(MapIssue("entities_skipped", f"entities not used for the map: {names}"))

    def _fix(self, name: str) -> str:
        fixed = self._fixed.get(name)
        if fixed is None:
            fixed = self._fixed[name] = repair_text(name, self._encodings) if name else name
        return fixed

    def _emit_text(self, t: LocalText, handle: str) -> None:
        if t.layer in self._hidden_layers:
            return
        text = " ".join(t.text.split())
        if not text:
            return
        pos = t.pos[:2] * self.scale
        if not np.all(np.isfinite(pos)):
            return
        layer = self._fix(t.layer)
        self.layers_used.add(layer)
        self.texts.append(
            PlanText(
                text=self._fix(text),
                x_m=float(pos[0]),
                y_m=float(pos[1]),
                height_m=float(np.hypot(*t.height_vec[:2])) * self.scale,
                layer=layer,
                dxftype=t.dxftype,
                handle=handle,
                block=self._fix(t.block),
            )
        )

    # one entity, in its own coordinates ------------------------------------------------------
    def _read_entity(self, e: Any, tol: float, depth: int) -> tuple[list[Local], list[LocalText]]:
        t = e.dxftype()
        layer = str(vars(e.dxf).get("layer", "0") or "0")
        if t == "LINE":
            s, en = e.dxf.start, e.dxf.end
            return [Local(np.array(((s.x, s.y, s.z), (en.x, en.y, en.z))), False, layer, t)], []
        if t == "LWPOLYLINE":
            return self._lwpolyline(e, layer, tol), []
        if t == "POLYLINE":
            return self._polyline(e, layer, tol), []
        if t in ("ARC", "CIRCLE") and self._arcs is not None and ArcTemplates.plain(e):
            return [self._arcs.local(e, layer, t)], []
        if t in ("ARC", "CIRCLE", "ELLIPSE"):
            return [arc_like(e, layer, tol)], []
        if t == "SPLINE":
            return [spline(e, layer, tol)], []
        if t in ("SOLID", "TRACE", "3DFACE"):
            pts = [e.dxf.get(f"vtx{i}") for i in range(4)]
            pts = [p for p in pts if p is not None]
            if t != "3DFACE" and len(pts) == 4:
                pts = [pts[0], pts[1], pts[3], pts[2]]  # SOLID vertex order is zig-zag
                ocs = e.ocs()
                pts = [ocs.to_wcs(p) for p in pts]
            return [Local(np.array([[p[0], p[1], p[2]] for p in pts]), True, layer, t)], []
        if t == "HATCH":
            return hatch(e, layer, tol), []
        if t in ("INSERT", "MINSERT"):
            return self._insert(e, layer, tol, depth)
        if t in ("TEXT", "ATTRIB", "ATTDEF"):
            if t == "ATTDEF":
                return [], []
            return [], [text_entity(e, layer)]
        if t == "MTEXT":
            return [], [mtext_entity(e, layer)]
        self._skipped[t] += 1
        return [], []

    def _lwpolyline(self, e: Any, layer: str, tol: float) -> list[Local]:
        pts = np.array(e.lwpoints.values, dtype=np.float64).reshape(-1, 5)[:, (0, 1, 4)]
        closed = bool(e.closed)
        dxf = vars(e.dxf)
        extrusion = dxf.get("extrusion", (0.0, 0.0, 1.0))
        if len(pts) and not pts[:, 2].any() and tuple(extrusion) == (0.0, 0.0, 1.0):
            pts[:, 2] = float(dxf.get("elevation", 0.0) or 0.0)  # the bulge column becomes z
            return [Local(pts, closed, layer, "LWPOLYLINE")]
        return bulged(e, pts, closed, layer, tol)

    def _polyline(self, e: Any, layer: str, tol: float) -> list[Local]:
        if e.is_polygon_mesh or e.is_poly_face_mesh:
            self._skipped["POLYLINE mesh"] += 1
            return []
        return via_path(e, layer, tol, bool(e.is_closed), "POLYLINE")

    # blocks ---------------------------------------------------------------------------------
    def _insert(self, e: Any, layer: str, tol: float, depth: int) -> tuple[list[Local], list[LocalText]]:
        name = str(e.dxf.name)
        if depth >= MAX_BLOCK_DEPTH:
            self.issues.append(
                MapIssue("deep_blocks", f"block {name!r}: nested deeper than {MAX_BLOCK_DEPTH}; cut")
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
        stacked = self._stacked(name, prims)
        out: list[Local] = []
        out_t: list[LocalText] = []
        inserts = list(e.multi_insert()) if e.dxftype() == "MINSERT" or is_grid(e) else [e]
        base = self._base_point(name, block)
        for ins in inserts:
            m = plain_insert_matrix(vars(ins.dxf), base)
            if m is None:
                m = insert_matrix(ins, base)
            if stacked is not None:
                out += stacked.place(m, layer)
            for t in texts:
                out_t.append(
                    LocalText(
                        t.text,
                        apply_matrix(m, t.pos[None, :])[0],
                        apply_matrix(m, t.height_vec[None, :], translate=False)[0],
                        layer if t.layer == "0" else t.layer,
                        t.dxftype,
                        name if not t.block else f"{name}/{t.block}",
                    )
                )
        for attrib in getattr(e, "attribs", []):
            if not attrib.is_invisible:
                out_t.append(text_entity(attrib, str(attrib.dxf.get("layer", layer) or layer)))
        return out, out_t

    def _plan_block(self, e: Any, tol: float) -> bool:
        """Whether a modelspace block reference is a part of the plan rather than an object: the
        block holds more entities than the rest of modelspace and spans at least PLAN_BLOCK_M
        and half the drawing's bulk (a plan bound from an XREF or pasted as one block). Its
        contents are then read as modelspace entities."""
        name = str(e.dxf.name)
        big = self._big_blocks.get(name)
        if big is None:  # once per block: most are small (chairs, doors) and end here
            block = self.doc.blocks.get(name)
            big = self._big_blocks[name] = (
                block is not None
                and len(block) >= max(self._layout_size, 1)
                and not (block.block is not None and block.block.is_xref)
            )
        if not big or is_grid(e):
            return False
        key = (name, _reference_scale(e))
        if key not in self._plan_blocks:
            across = _across(self._block_contents(name, tol, 0)[0])
            self._plan_blocks[key] = across * key[1] * self.scale
        return self._plan_blocks[key] >= max(PLAN_BLOCK_M, 0.5 * self.plan_extent_m)

    def _read_plan_block(self, e: Any, tol: float, handle: str) -> None:
        """A block that is part of the plan: each entity in it as if drawn in modelspace."""
        name = str(e.dxf.name)
        block = self.doc.blocks.get(name)
        layer = str(vars(e.dxf).get("layer", "0") or "0")
        m = plain_insert_matrix(vars(e.dxf), self._base_point(name, block))
        if m is None:
            m = insert_matrix(e, self._base_point(name, block))
        self.issues.append(
            MapIssue(
                "plan_block",
                f"block {name!r} spans {self._plan_blocks[(name, _reference_scale(e))]:.0f} m: "
                "read as part of the plan, not as an object",
            )
        )
        for n, sub in enumerate(block):
            if sub.dxftype() == "ATTDEF":
                continue
            sub_handle = f"{handle}/{vars(sub.dxf).get('handle', '') or n}"
            locals_, texts = self._read_entity(sub, tol, depth=1)
            for loc in locals_:
                self._batch.add(_placed(loc, m, layer), sub_handle)
            for t in texts:
                pos = apply_matrix(m, t.pos[None, :])[0]
                hv = apply_matrix(m, t.height_vec[None, :], translate=False)[0]
                sub_layer = layer if t.layer == "0" else t.layer
                self._emit_text(LocalText(t.text, pos, hv, sub_layer, t.dxftype, t.block), sub_handle)

    def _stacked(self, name: str, prims: list[Local]) -> StackedBlock | None:
        if not prims:
            return None
        cached = self._stacks.get(name)
        if cached is None or cached.prims is not prims:
            cached = self._stacks[name] = StackedBlock(name, prims)
        return cached

    def _base_point(self, name: str, block: Any) -> tuple[float, float, float]:
        cached = self._bases.get(name)
        if cached is None:
            bp = block.block.dxf.get("base_point", (0.0, 0.0, 0.0)) if block.block is not None else (0, 0, 0)
            cached = self._bases[name] = (float(bp[0]), float(bp[1]), float(bp[2]))
        return cached

    def _block_contents(self, name: str, tol: float, depth: int) -> tuple[list[Local], list[LocalText]]:
        cached = self._blocks.get(name)
        if cached is not None:
            return cached
        if name in self._in_progress:
            self.issues.append(
                MapIssue("block_cycle", f"block {name!r} contains itself; the inner copy is skipped")
            )
            return [], []
        self._in_progress.add(name)
        prims: list[Local] = []
        texts: list[LocalText] = []
        for sub in self.doc.blocks.get(name):
            t = sub.dxftype()
            if t in ("ATTDEF",):
                continue
            try:
                p, tx = self._read_entity(sub, tol, depth + 1)
            except MapError:
                raise
            except Exception as err:  # noqa: BLE001 - a broken entity inside a block: skip it
                self.issues.append(
                    MapIssue("bad_entity", f"{t} in block {name!r}: skipped ({short_error(err)})")
                )
                continue
            prims += p
            texts += tx
        self._in_progress.discard(name)
        self._blocks[name] = (prims, texts)
        return prims, texts


def _reference_scale(e: Any) -> float:
    """A block reference's larger scale factor (absolute, rounded: a cache key)."""
    dxf = vars(e.dxf)
    return round(max(abs(float(dxf.get(k, 1.0) or 1.0)) for k in ("xscale", "yscale")), 6)


def _across(prims: list[Local]) -> float:
    """The larger side of the primitives' bounding box (their own units; 0 for none)."""
    pts = [p.pts[:, :2] for p in prims if p.pts.ndim == 2 and len(p.pts)]
    if not pts:
        return 0.0
    arr = np.vstack(pts)
    return float((arr.max(axis=0) - arr.min(axis=0)).max())


def _placed(loc: Local, m: np.ndarray, layer: str) -> Local:
    """A primitive of a block under its reference's matrix (layer "0" takes the reference's)."""
    arc = None if loc.arc is None else apply_matrix(m, loc.arc)
    pts = apply_matrix(m, loc.pts) if loc.pts.ndim == 2 and len(loc.pts) else loc.pts
    sub_layer = layer if loc.layer == "0" else loc.layer
    return Local(pts, loc.closed, sub_layer, loc.dxftype, arc, loc.arc_full, loc.ratio, loc.block)
