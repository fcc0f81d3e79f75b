"""Reading DXF floor plans: every entity type, OCS, nested blocks, units, texts, bad input."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf.math import OCS
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import MapError
from isana.io.floorplan import parse_layer_rules, read_floorplan


def _doc(units: int = 6):  # type: ignore[no-untyped-def]
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = units
    return doc


def _save(doc, tmp_path: Path, name: str = "p.dxf") -> Path:  # type: ignore[no-untyped-def]
    p = tmp_path / name
    doc.saveas(p)
    return p


def test_lines_and_polylines_come_out_in_metres(tmp_path: Path) -> None:
    doc = _doc(4)  # millimetres
    msp = doc.modelspace()
    msp.add_line((0, 0), (5000, 0), dxfattribs={"layer": "A-WALL"})
    msp.add_lwpolyline([(0, 0), (1000, 0), (1000, 1000)], close=True, dxfattribs={"layer": "A-WALL"})
    msp.add_polyline2d([(0, 2000), (3000, 2000)], dxfattribs={"layer": "A-WALL"})
    plan = read_floorplan(_save(doc, tmp_path))
    assert plan.units == "mm"
    assert plan.metres_per_unit == 0.001
    line, poly, poly2d = plan.shapes
    assert np.allclose(line.points_m, [[0, 0], [5, 0]])
    assert poly.closed and np.allclose(poly.points_m, [[0, 0], [1, 0], [1, 1]])
    assert np.allclose(poly2d.points_m[[0, -1]], [[0, 2], [3, 2]])
    assert plan.entity_counts == {"LINE": 1, "LWPOLYLINE": 1, "POLYLINE": 1}


@pytest.mark.parametrize(
    ("code", "name", "scale"), [(1, "in", 0.0254), (2, "ft", 0.3048), (5, "cm", 0.01), (6, "m", 1.0)]
)
def test_insunits_set_the_scale_and_units_override_it(
    tmp_path: Path, code: int, name: str, scale: float
) -> None:
    doc = _doc(code)
    doc.modelspace().add_line((0, 0), (1500, 0))  # a plausible building in each of these units
    p = _save(doc, tmp_path)
    plan = read_floorplan(p)
    assert (plan.units, plan.metres_per_unit) == (name, scale)
    assert plan.shapes[0].points_m[1, 0] == pytest.approx(1500 * scale)
    forced = read_floorplan(p, units="mm")  # 1.5 m across: kept, since the user says so, and reported
    assert forced.shapes[0].points_m[1, 0] == pytest.approx(1.5)
    assert "implausible_extent" in [i.code for i in forced.issues]


def test_a_unitless_drawing_gets_its_unit_guessed_and_says_so(tmp_path: Path) -> None:
    doc = _doc(0)
    doc.modelspace().add_line((0, 0), (30000, 0))
    plan = read_floorplan(_save(doc, tmp_path))
    assert plan.units == "mm"
    assert [i.code for i in plan.issues] == ["units_guessed"]


def test_arcs_in_a_mirrored_ocs_land_where_they_are_drawn(tmp_path: Path) -> None:
    doc = _doc()
    ocs = OCS((0, 0, -1))
    c = ocs.from_wcs((5, 2, 0))  # raw OCS centre is (-5, 2)
    doc.modelspace().add_arc((c.x, c.y), 0.9, 90, 180, dxfattribs={"extrusion": (0, 0, -1)})
    (shape,) = read_floorplan(_save(doc, tmp_path)).shapes
    arc = shape.arc
    assert arc is not None
    assert (arc.centre_x_m, arc.centre_y_m) == pytest.approx((5, 2))
    ends = sorted(
        [(round(arc.start_x_m, 6), round(arc.start_y_m, 6)), (round(arc.end_x_m, 6), round(arc.end_y_m, 6))]
    )
    assert ends == [(5.0, 2.9), (5.9, 2.0)]  # OCS 90..180 mirrored: WCS 0..90
    assert arc.sweep_deg == pytest.approx(90)
    assert np.all(shape.points_m[:, 0] >= 5 - 1e-9)


def test_nested_and_mirrored_blocks_are_exploded_with_their_transforms(tmp_path: Path) -> None:
    doc = _doc()
    inner = doc.blocks.new("LEAF")
    inner.add_line((0, 0), (0, 0.9))
    door = doc.blocks.new("DOOR")
    door.add_arc((0, 0), 0.9, 0, 90)
    door.add_blockref("LEAF", (0, 0))
    msp = doc.modelspace()
    msp.add_blockref("DOOR", (10, 0), dxfattribs={"layer": "A-DOOR", "xscale": -1})
    msp.add_blockref("DOOR", (0, 10), dxfattribs={"layer": "A-DOOR", "rotation": 90})
    plan = read_floorplan(_save(doc, tmp_path))
    arcs = [s for s in plan.shapes if s.arc is not None]
    leaves = [s for s in plan.shapes if s.arc is None]
    assert {s.layer for s in plan.shapes} == {"A-DOOR"}  # layer-0 entities take the reference's layer
    assert leaves[0].block == "DOOR/LEAF"
    mirrored = arcs[0].arc
    assert mirrored is not None
    assert {
        (round(mirrored.start_x_m, 6), round(mirrored.start_y_m, 6)),
        (round(mirrored.end_x_m, 6), round(mirrored.end_y_m, 6)),
    } == {(9.1, 0.0), (10.0, 0.9)}
    assert np.allclose(leaves[1].points_m, [[0, 10], [-0.9, 10]])


def test_minsert_grids_explode_every_copy(tmp_path: Path) -> None:
    doc = _doc()
    blk = doc.blocks.new("COL")
    blk.add_circle((0, 0), 0.2)
    ref = doc.modelspace().add_blockref("COL", (0, 0))
    ref.grid(size=(2, 3), spacing=(5, 6))
    plan = read_floorplan(_save(doc, tmp_path))
    centres = sorted((round(s.arc.centre_x_m, 6), round(s.arc.centre_y_m, 6)) for s in plan.shapes if s.arc)
    assert len(centres) == 6
    assert centres[-1] == (12.0, 5.0)


def test_ellipse_spline_bulge_and_hatch_are_flattened(tmp_path: Path) -> None:
    doc = _doc()
    msp = doc.modelspace()
    msp.add_ellipse((0, 0), major_axis=(2, 0), ratio=0.5)
    msp.add_spline([(0, 0), (1, 1), (2, 0), (3, 1)])
    msp.add_lwpolyline([(1, 0, 0.41421356), (0, 1, 0)], format="xyb")  # a 90° bulge: a door swing
    hatch = msp.add_hatch()
    hatch.paths.add_polyline_path([(0, 0), (4, 0), (4, 0.2), (0, 0.2)], is_closed=True)
    plan = read_floorplan(_save(doc, tmp_path))
    kinds = [s.dxftype for s in plan.shapes]
    assert kinds == ["ELLIPSE", "SPLINE", "LWPOLYLINE", "HATCH"]
    ellipse, spline, bulge, hatch_shape = plan.shapes
    assert ellipse.closed and ellipse.points_m[:, 1].max() == pytest.approx(1.0, abs=0.02)
    assert len(spline.points_m) > 4
    assert bulge.arc is not None and bulge.arc.radius_m == pytest.approx(1.0)
    assert bulge.arc.sweep_deg == pytest.approx(90)
    assert hatch_shape.closed and len(hatch_shape.points_m) >= 4


def test_texts_lose_their_formatting_and_sit_at_their_visual_centre(tmp_path: Path) -> None:
    doc = _doc()
    msp = doc.modelspace()
    msp.add_mtext(
        "{\\fArial|b1;Room}\\PSix", dxfattribs={"insert": (10, 10), "char_height": 0.5, "attachment_point": 5}
    )
    t = msp.add_text("601", height=0.4)
    t.set_placement((3, 4), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    msp.add_text("%%uLab", height=0.4).set_placement((0, 0))
    plan = read_floorplan(_save(doc, tmp_path))
    texts = {t.text: t for t in plan.texts}
    assert set(texts) == {"Room Six", "601", "Lab"}
    assert (texts["Room Six"].x_m, texts["Room Six"].y_m) == pytest.approx((10, 10))
    assert (texts["601"].x_m, texts["601"].y_m) == pytest.approx((3, 4))
    assert texts["Lab"].x_m > 0 and texts["Lab"].y_m == pytest.approx(0.2)


def test_layer_rules_parse_and_reject_unknown_categories() -> None:
    assert parse_layer_rules("wall=A|B,doors=D") == (("wall", "A"), ("wall", "B"), ("door", "D"))
    with pytest.raises(MapError, match="unknown category 'roof'"):
        parse_layer_rules("roof=R")
    with pytest.raises(MapError, match="expected CATEGORY=LAYER"):
        parse_layer_rules("walls")


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "the file is empty"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00binary", "not a DXF file"),
        (b"hello world, this is no drawing", "not a DXF file"),
    ],
)
def test_non_dxf_input_is_one_clear_map_error(tmp_path: Path, content: bytes, message: str) -> None:
    p = tmp_path / "bad.dxf"
    p.write_bytes(content)
    with pytest.raises(MapError, match=message) as info:
        read_floorplan(p)
    assert str(p) in str(info.value)


def test_a_missing_file_is_a_map_error(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="no such file"):
        read_floorplan(tmp_path / "none.dxf")


def test_a_truncated_dxf_is_recovered_or_refused_never_crashes(tmp_path: Path, repo_root: Path) -> None:
    data = (repo_root / "maps" / "demo" / "level1.dxf").read_bytes()
    for frac in (0.1, 0.5, 0.9):
        p = tmp_path / f"cut{frac}.dxf"
        p.write_bytes(data[: int(len(data) * frac)])
        try:
            plan = read_floorplan(p)
        except MapError as err:
            assert str(p) in str(err)
        else:
            assert any(i.code == "recovered" for i in plan.issues)


def test_mutated_bytes_never_escape_as_anything_but_map_error(tmp_path: Path, repo_root: Path) -> None:
    rng = np.random.default_rng(7)
    data = bytearray((repo_root / "maps" / "demo" / "level6.dxf").read_bytes())
    for k in range(6):
        mutated = bytearray(data)
        for pos in rng.integers(0, len(data), size=40):
            mutated[pos] = int(rng.integers(32, 127))
        p = tmp_path / f"m{k}.dxf"
        p.write_bytes(bytes(mutated))
        with contextlib.suppress(MapError):  # a MapError is fine; anything else fails the test
            read_floorplan(p)


def test_a_drawing_with_nothing_in_modelspace_is_refused(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="holds no geometry"):
        read_floorplan(_save(_doc(), tmp_path))


def test_geometry_values_are_finite(tmp_path: Path) -> None:
    doc = _doc()
    doc.modelspace().add_circle((1, 1), 0.5)
    (s,) = read_floorplan(_save(doc, tmp_path)).shapes
    assert np.all(np.isfinite(s.points_m))
    assert s.arc is not None and s.arc.full
    assert math.isclose(s.arc.radius_m, 0.5)


@settings(max_examples=60, deadline=None)
@given(
    rotation=st.floats(-720, 720),
    sx=st.sampled_from([1.0, -1.0, 2.5, -0.5]),
    sy=st.sampled_from([1.0, -1.0, 0.3]),
    ix=st.floats(-1e4, 1e4),
    iy=st.floats(-1e4, 1e4),
    bx=st.floats(-50, 50),
    by=st.floats(-50, 50),
)
def test_block_matrices_equal_ezdxf_matrix44(rotation, sx, sy, ix, iy, bx, by) -> None:  # type: ignore[no-untyped-def]  # noqa: PLR0917
    from isana.io.dxf_shapes import insert_matrix

    doc = ezdxf.new()
    blk = doc.blocks.new("B", base_point=(bx, by))
    blk.add_line((0, 0), (1, 0))
    ref = doc.modelspace().add_blockref(
        "B", (ix, iy), dxfattribs={"rotation": rotation, "xscale": sx, "yscale": sy}
    )
    mat = ref.matrix44()
    want = np.array([list(mat.get_row(i)) for i in range(4)])
    got = insert_matrix(ref, (bx, by, 0.0))
    assert np.allclose(got, want, atol=1e-6 * (1 + abs(ix) + abs(iy)))


def test_plain_arcs_follow_the_circle_and_keep_exact_end_points(tmp_path: Path) -> None:
    doc = _doc()
    doc.modelspace().add_arc((2, 3), 5.0, 350, 80)
    (s,) = read_floorplan(_save(doc, tmp_path)).shapes
    d = np.hypot(s.points_m[:, 0] - 2, s.points_m[:, 1] - 3)
    assert np.allclose(d, 5.0)
    assert s.arc is not None and s.arc.sweep_deg == pytest.approx(90)
    assert (s.points_m[0, 0], s.points_m[0, 1]) == pytest.approx(
        (2 + 5 * math.cos(math.radians(-10)), 3 + 5 * math.sin(math.radians(-10)))
    )
    # chord sagitta stays within the 2 cm flattening tolerance
    step = np.radians(90) / (len(s.points_m) - 1)
    assert 5.0 * (1 - math.cos(step / 2)) <= 0.02 + 1e-9
