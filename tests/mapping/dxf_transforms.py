"""Copies of a real plan changed the way other people's CAD differs (for the metamorphic tests).

Each function reads a DXF with ezdxf and writes a changed copy: the whole drawing moved by a
4 × 4 matrix (turned, shifted, scaled, mirrored), its header unit replaced, its layers renamed to
meaningless names, its blocks exploded or the whole plan wrapped in one block, its TEXT written as
MTEXT and back. Test-time only (into pytest's tmp_path); never used by the package.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ezdxf
from ezdxf.math import Matrix44

__all__ = ["CHANGES", "Change", "apply_change", "redrawn_in"]

_MTEXT_OF_TEXT = {  # (halign, valign) of a TEXT -> MTEXT attachment point
    (0, 0): 7, (1, 0): 8, (2, 0): 9, (0, 1): 7, (1, 1): 8, (2, 1): 9,
    (0, 2): 4, (1, 2): 5, (2, 2): 6, (0, 3): 1, (1, 3): 2, (2, 3): 3, (4, 0): 5,
}  # fmt: skip
_TEXT_OF_MTEXT = {1: (0, 3), 2: (1, 3), 3: (2, 3), 4: (0, 2), 5: (1, 2), 6: (2, 2),
                  7: (0, 1), 8: (1, 1), 9: (2, 1)}  # fmt: skip


@dataclass(frozen=True)
class Change:
    """One way of redrawing a plan: ``matrix`` maps old drawing units to new ones (or None)."""

    name: str
    edit: Callable[[Any], None]
    matrix: Matrix44 | None = None  # the geometry's transform in drawing units
    insunits: int | None = -1  # new $INSUNITS (0: none); -1 keeps the header
    same_layers: bool = True  # the layer names survive (rooms and doors must then agree)


def _move_all(doc: Any, m: Matrix44) -> None:
    msp = doc.modelspace()
    for e in list(msp):
        try:
            e.transform(m)
        except (NotImplementedError, ezdxf.DXFError, ValueError, ZeroDivisionError):
            # an entity ezdxf cannot transform is replaced by its drawn parts (rare)
            try:
                parts = list(e.virtual_entities())
            except Exception:  # noqa: BLE001 - an entity with no drawn parts is dropped
                parts = []
            for p in parts:
                p.transform(m)
                msp.add_entity(p)
            msp.delete_entity(e)


def _geometry(m: Matrix44) -> Callable[[Any], None]:
    return lambda doc: _move_all(doc, m)


def _rename_layers(doc: Any) -> None:
    keep = {"0", "defpoints"}
    names = [la.dxf.name for la in doc.layers if la.dxf.name.lower() not in keep]
    new = {old: f"L{i + 1:03d}" for i, old in enumerate(names)}
    for e in doc.entitydb.values():
        if e.dxf.hasattr("layer") and e.dxf.layer in new:
            e.dxf.layer = new[e.dxf.layer]
    for old, name in new.items():
        doc.layers.get(old).rename(name)


def _explode(doc: Any) -> None:
    msp = doc.modelspace()
    for _ in range(16):
        inserts = list(msp.query("INSERT"))
        if not inserts:
            return
        for ins in inserts:
            layer = ins.dxf.layer
            try:
                parts = ins.explode()
            except Exception:  # noqa: BLE001 - an XREF or a broken block stays
                continue
            for e in parts:  # as AutoCAD's BURST: what was on layer 0 keeps the reference's layer
                if e.dxf.hasattr("layer") and e.dxf.layer == "0":
                    e.dxf.layer = layer


def _wrap_in_block(doc: Any) -> None:
    """The converse of exploding: the whole plan one block, inserted once (a bound XREF)."""
    msp = doc.modelspace()
    blk = doc.blocks.new("WHOLE_PLAN")
    for e in list(msp):
        msp.move_to_layout(e, blk)
    msp.add_blockref("WHOLE_PLAN", (0, 0), dxfattribs={"layer": "0"})


def _text_to_mtext(doc: Any) -> None:
    msp = doc.modelspace()
    for t in list(msp.query("TEXT")):
        h, v = int(t.dxf.get("halign", 0)), int(t.dxf.get("valign", 0))
        at = t.dxf.align_point if (h or v) and t.dxf.hasattr("align_point") else t.dxf.insert
        mt = msp.add_mtext(t.plain_text(), dxfattribs={"layer": t.dxf.layer, "style": t.dxf.style})
        mt.dxf.insert = at
        mt.dxf.char_height = t.dxf.height
        mt.dxf.attachment_point = _MTEXT_OF_TEXT.get((h, v), 7)
        mt.dxf.rotation = t.dxf.get("rotation", 0.0)
        if t.dxf.hasattr("extrusion"):
            mt.dxf.extrusion = t.dxf.extrusion
        msp.delete_entity(t)


def _mtext_to_text(doc: Any) -> None:
    msp = doc.modelspace()
    for mt in list(msp.query("MTEXT")):
        words = " ".join(mt.plain_text().split())
        h, v = _TEXT_OF_MTEXT.get(int(mt.dxf.get("attachment_point", 1)), (0, 3))
        t = msp.add_text(
            words,
            height=mt.dxf.get("char_height", 1.0),
            rotation=mt.get_rotation(),
            dxfattribs={"layer": mt.dxf.layer, "style": mt.dxf.get("style", "Standard")},
        )
        t.dxf.halign, t.dxf.valign = h, v
        t.dxf.insert = mt.dxf.insert
        t.dxf.align_point = mt.dxf.insert
        msp.delete_entity(mt)


def _turn_shift(deg: float, dx: float, dy: float) -> Matrix44:
    return Matrix44.z_rotate(math.radians(deg)) @ Matrix44.translate(dx, dy, 0)


_TURN = _turn_shift(37.0, 1e6, -1e6)
_SHIFT = Matrix44.translate(1e7, 1e7, 0)
_MIRROR = Matrix44.scale(-1, 1, 1)
#: metres per unit of the units a plan is redrawn in
_UNIT_M = {"mm": 0.001, "cm": 0.01, "m": 1.0, "in": 0.0254, "ft": 0.3048}
_INSUNITS = {"in": 1, "ft": 2, "mm": 4, "cm": 5, "m": 6}

CHANGES: dict[str, Change] = {
    c.name: c
    for c in (
        Change("shift1e7", _geometry(_SHIFT), _SHIFT),
        Change("turn37_shift1e6", _geometry(_TURN), _TURN),
        Change("mirror_x", _geometry(_MIRROR), _MIRROR),
        Change("layers_renamed", _rename_layers, same_layers=False),
        Change("blocks_exploded", _explode),
        Change("one_block", _wrap_in_block),
        Change("text_as_mtext", _text_to_mtext),
        Change("mtext_as_text", _mtext_to_text),
        Change("turn37_mirrored", _geometry(_MIRROR @ _TURN), _MIRROR @ _TURN),
    )
}


def redrawn_in(unit: str, plan_unit: str, header: str | None) -> Change:
    """The plan drawn in ``unit`` (scaled by the ratio of the units); its header says
    ``header`` ("old": the plan's own unit, now wrong; None: no unit)."""
    k = _UNIT_M[plan_unit] / _UNIT_M[unit]
    m = Matrix44.scale(k, k, k)
    code = 0 if header is None else _INSUNITS[plan_unit]
    tag = "no_header" if header is None else f"header_{plan_unit}"
    return Change(f"in_{unit}_{tag}", _geometry(m), m, insunits=code)


def apply_change(src: Path, dst: Path, change: Change) -> Path:
    """Write ``src`` changed by ``change`` to ``dst`` (a DXF ezdxf can read back)."""
    doc = ezdxf.readfile(src)
    change.edit(doc)
    if change.insunits is not None and change.insunits >= 0:
        doc.header["$INSUNITS"] = change.insunits
    doc.saveas(dst)
    return dst
