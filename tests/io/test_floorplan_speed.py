"""The fast paths of DXF reading give what ezdxf's own gives (issue 18, build speed).

``isana.io.dxf_load`` compiles tags itself and ``isana.io.dxf_batch`` scales shapes in one pass,
draws plain arcs from templates and stacks block contents; here each is compared with ezdxf's
tag compiler and with the per-entity reading on plans written by ezdxf in the test.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf.lldxf.tagger import ascii_tags_loader, tag_compiler

from isana.io import dxf_load, floorplan
from isana.io.floorplan import read_floorplan
from tests.mapping.plangen import PlanSpec, write_plan


def _ezdxf_tags(text: str) -> list[tuple[type, int, object]] | str:
    try:
        return [(type(t), t.code, t.value) for t in tag_compiler(ascii_tags_loader(io.StringIO(text)))]
    except Exception as err:  # noqa: BLE001 - the error class is what is compared
        return type(err).__name__


def _ours(text: str) -> list[tuple[type, int, object]] | str:
    try:
        return [(type(t), t.code, t.value) for t in dxf_load.compile_tags(text)]
    except Exception as err:  # noqa: BLE001
        return type(err).__name__


@pytest.mark.parametrize(
    "text",
    [
        "0\nSECTION\n2\nENTITIES\n0\nLINE\n8\nA\n10\n1.5\n20\n2\n30\n0\n11\n3\n21\n4\n0\nENDSEC\n0\nEOF\n",
        "999\na comment\n0\nSECTION\n  0\nLINE \n70\n1.0\n62\n7\n0\nEOF\n0\nafter EOF\n",
        "0\nLINE\n10\n1\n20\n2\n",  # a point at the end: ezdxf drops it
        "0\nLINE\n10\n1\n",  # x without y at the end
        "0\nLINE\n10\n1\n30\n2\n",  # y missing: a structure error
        "0\nLINE\n70\nabc\n",  # not an int
        "0\nLINE\n10\nx\n20\n1\n30\n0\n",  # not a float
        "0\nLINE\n310\n0A0B\n1\n\n0\nEOF\n",  # binary data and an empty value
        "0\nLINE\n310\nZZ\n",  # bad hex
        "0\nLINE\n\n8\n",  # an empty group code
        "0\nLINE\n1\ntext without newline at the end",
        "0\nLINE\n1\n",  # a code without its value
    ],
)
def test_tags_are_compiled_as_ezdxf_compiles_them(text: str) -> None:
    assert _ours(text) == _ezdxf_tags(text)


def test_tags_of_a_generated_plan_match_ezdxf(tmp_path: Path) -> None:
    p = tmp_path / "g.dxf"
    write_plan(PlanSpec(door_style="mixed", label_entity="mixed", units="mm"), p)
    text = p.read_text(encoding="utf-8", errors="surrogateescape")
    assert _ours(text) == _ezdxf_tags(text)


def _plan_key(path: Path) -> list[object]:
    fp = read_floorplan(path)
    key: list[object] = [fp.units, fp.layers, fp.entity_counts, [i.message for i in fp.issues]]
    for s in fp.shapes:
        key.append((s.points_m.tobytes(), s.closed, s.layer, s.dxftype, s.handle, s.block, s.arc))
    key += list(fp.texts)
    return key


def _rich_plan(path: Path) -> None:
    """Every fast path: repeated furniture blocks (rotated, scaled, mirrored), plain and OCS arcs
    and circles, nested blocks, a hidden layer, a block on layer 0, a MINSERT grid."""
    write_plan(PlanSpec(door_style="mixed", label_entity="mixed", double_walls=True), path)
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    doc.layers.add("HIDDEN").off()
    chair = doc.blocks.new("CHAIR")
    chair.add_circle((0, 0), 0.22)
    chair.add_arc((0, 0), 0.3, 10, 170)
    chair.add_line((-0.2, -0.22), (0.2, -0.22), dxfattribs={"layer": "I-FURN"})
    table = doc.blocks.new("TABLE")
    table.add_lwpolyline([(0, 0), (1, 0), (1, 0.6), (0, 0.6)], close=True)
    table.add_blockref("CHAIR", (0.5, -0.3))
    rng = np.random.default_rng(5)
    for k in range(60):
        x, y = float(rng.uniform(0.5, 20)), float(rng.uniform(0.5, 4.5))
        attribs = {"layer": "I-FURN", "rotation": float(rng.uniform(0, 360))}
        if k % 3 == 0:
            attribs["xscale"] = -1.0
        msp.add_blockref("TABLE" if k % 2 else "CHAIR", (x, y), dxfattribs=attribs)
        msp.add_circle((x, y), 0.05 * (1 + k % 3), dxfattribs={"layer": "HIDDEN" if k % 7 == 0 else "I-FURN"})
        msp.add_arc(
            (x, y), 0.4, 30 * (k % 5), 90, dxfattribs={"extrusion": (0, 0, -1) if k % 4 == 0 else (0, 0, 1)}
        )
    grid = msp.add_blockref("CHAIR", (30, 30), dxfattribs={"layer": "I-FURN"})
    grid.grid(size=(2, 3), spacing=(1.0, 1.5))
    doc.saveas(path)


def test_a_plan_reads_the_same_through_the_fast_paths_and_ezdxf(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "rich.dxf"
    _rich_plan(p)
    fast = _plan_key(p)
    monkeypatch.setattr(floorplan.dxf_load, "readfile", lambda path: ezdxf.readfile(str(path)))
    assert _plan_key(p) == fast


def test_binary_dxf_is_read_by_ezdxf_itself(tmp_path: Path) -> None:
    p = tmp_path / "plan.dxf"
    write_plan(PlanSpec(), p)
    b = tmp_path / "plan_bin.dxf"
    ezdxf.readfile(p).saveas(b, fmt="bin")
    assert b.read_bytes().startswith(b"AutoCAD Binary DXF")
    a, c = read_floorplan(p), read_floorplan(b)
    assert len(a.shapes) == len(c.shapes) and len(a.texts) == len(c.texts)
    assert all(np.allclose(s.points_m, t.points_m) for s, t in zip(a.shapes, c.shapes, strict=True))


def test_same_arcs_as_before_from_templates(tmp_path: Path) -> None:
    """Arcs and circles drawn from cached templates lie where their DXF puts them."""
    p = tmp_path / "arcs.dxf"
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((0, 0), (20, 0))
    for k in range(5):
        msp.add_circle((k * 3.0, 2.0), 0.5)
        msp.add_arc((k * 3.0, 6.0), 0.9, 0, 90)
    doc.saveas(p)
    fp = read_floorplan(p, units="m")
    circles = [s for s in fp.shapes if s.dxftype == "CIRCLE"]
    arcs = [s for s in fp.shapes if s.dxftype == "ARC"]
    assert len(circles) == 5 and len(arcs) == 5
    for k, s in enumerate(circles):
        d = np.hypot(s.points_m[:, 0] - k * 3.0, s.points_m[:, 1] - 2.0)
        assert np.allclose(d, 0.5) and s.arc is not None and s.arc.full
    for k, s in enumerate(arcs):
        assert s.arc is not None and math.isclose(s.arc.sweep_deg, 90.0)
        assert (s.arc.start_x_m, s.arc.start_y_m) == pytest.approx((k * 3.0 + 0.9, 6.0))


def _wall_gaps_loop(segs: list[tuple[float, float, float, float]]) -> list[float]:
    """The per-segment loop the unit evidence used before it was vectorised (the reference)."""
    out: list[float] = []
    for axis in (0, 1):
        rows = []
        for x0, y0, x1, y1 in segs[:6000]:
            a0, b0, a1, b1 = (x0, y0, x1, y1) if axis == 0 else (y0, x0, y1, x1)
            length = abs(a1 - a0)
            if length > 0 and abs(b1 - b0) <= 1e-6 * max(length, 1.0):
                rows.append((b0, min(a0, a1), max(a0, a1)))
        rows.sort()
        for i, (b, lo, hi) in enumerate(rows):
            for b2, lo2, hi2 in rows[i + 1 : i + 12]:
                gap = b2 - b
                overlap = min(hi, hi2) - max(lo, lo2)
                if gap > 0 and overlap > 0.5 * min(hi - lo, hi2 - lo2) and overlap > 2 * gap:
                    out.append(gap)
                    break
    return out[:20000]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_wall_gaps_are_the_loops_gaps(seed: int) -> None:
    from isana.io.dxf_units import _wall_gaps

    rng = np.random.default_rng(seed)
    n = [5, 300, 3000, 8000][seed]
    segs = []
    for _ in range(n):  # axis-aligned lines on a coarse lattice (ties, duplicates), some slanted
        x0, y0 = (float(v) for v in rng.integers(0, 40, 2) * 0.15)
        length = float(rng.integers(1, 30)) * 0.2
        kind = rng.integers(0, 5)
        if kind == 0:
            segs.append((x0, y0, x0 + length, y0))
        elif kind == 1:
            segs.append((x0, y0 + length, x0, y0))
        elif kind == 2:
            segs.append((x0 + length, y0, x0, y0))
        elif kind == 3:
            segs.append((x0, y0, x0 + length, y0 + 0.3))
        else:
            segs.append((x0, y0, x0, y0))
    expected = _wall_gaps_loop(segs)
    assert _wall_gaps(segs) == expected
    assert seed == 0 or len(expected) > 10  # the lattice gives double lines to find
