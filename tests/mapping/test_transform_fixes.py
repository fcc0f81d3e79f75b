"""One test for each rule the metamorphic tests (test_transforms.py) made general.

- A layer named like a room number holds that room's outline only when it holds one or a few
  entities in a plan that names its walls: a plan whose layers are all "L001", "L002" … keeps its
  walls (the daoshi and MIT plans lost every wall so).
- The unit evidence measures double wall lines in the walls' own direction (a plan drawn at 37°
  had none) and reads arcs and polylines drawn in a mirrored OCS where they are (a mirrored plan
  looked twice as wide; the hackerspace plan, turned and mirrored, came out in mm).
- A header unit that makes the plan implausible is overruled even when two other units fit
  about as well (m and ft); before, the close call between them kept the wrong header.
- A block reference that holds the plan (more entities than the rest of modelspace, building
  sized) is read as the plan, not as a piece of furniture: a plan pasted as one block, or bound
  from an XREF, had "no walls"; its unit comes from the block's contents.
"""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf.math import Matrix44

from isana.io.dxf_units import UnitEvidence, gather_evidence, judge_units
from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.classify import classify_plan
from tests.mapping.dxf_transforms import CHANGES, apply_change
from tests.mapping.plangen import PlanSpec, write_plan


def _plan(tmp_path: Path, **spec: object) -> Path:
    p = tmp_path / "plan.dxf"
    write_plan(PlanSpec(**spec), p)  # type: ignore[arg-type]
    return p


def _rooms(path: Path) -> list[str]:
    smap = build_semantic_map([read_floorplan(path)])
    return sorted(r.label or "" for r in smap.levels[0].rooms)


def test_numbered_layers_throughout_are_no_room_outlines(tmp_path: Path) -> None:
    src = _plan(tmp_path, double_walls=True, furniture=False)  # furniture by name only
    renamed = apply_change(src, tmp_path / "renamed.dxf", CHANGES["layers_renamed"])
    doc = ezdxf.readfile(renamed)
    assert {la.dxf.name for la in doc.layers} >= {"L001", "L002", "L003"}
    # walls on L00x are walls (by geometry: no layer names walls), and the rooms are found
    assert _rooms(renamed) == _rooms(src)


def test_a_room_number_layer_with_many_entities_is_not_a_room(tmp_path: Path) -> None:
    """Walls on "A12" (a numbered layer holding the whole wall work) next to a named door layer."""
    src = _plan(tmp_path, double_walls=True)
    doc = ezdxf.readfile(src)
    doc.layers.get("A-WALL").rename("A12")
    doc.layers.add("E15-344")  # and a true room-number layer: one outline
    doc.modelspace().add_lwpolyline(
        [(0, 0), (4, 0), (4, 5), (0, 5)], close=True, dxfattribs={"layer": "E15-344"}
    )
    doc.layers.add("B-WALL")  # the plan names a wall layer elsewhere: room outlines are possible
    doc.modelspace().add_line((100, 100), (101, 100), dxfattribs={"layer": "B-WALL"})
    doc.saveas(tmp_path / "a12.dxf")
    cats = classify_plan(read_floorplan(tmp_path / "a12.dxf")).layer_categories
    assert cats["A12"] == "unrecognised" and cats["E15-344"] == "room_outline"


def _turned_doc(path: Path, deg: float, mirror: bool = False) -> ezdxf.document.Drawing:
    doc = ezdxf.readfile(path)
    m = Matrix44.z_rotate(math.radians(deg)) @ Matrix44.translate(1e6, -1e6, 0)
    if mirror:
        m = Matrix44.scale(-1, 1, 1) @ m
    for e in doc.modelspace():
        e.transform(m)
    return doc


def test_wall_thickness_is_measured_on_walls_drawn_at_any_angle(tmp_path: Path) -> None:
    src = _plan(tmp_path, double_walls=True, wall_thickness_m=0.25, units="mm")
    straight = gather_evidence(ezdxf.readfile(src))
    for deg in (37.0, 90.0, 123.0):
        ev = gather_evidence(_turned_doc(src, deg))
        assert len(ev.wall_gaps) >= 0.8 * len(straight.wall_gaps) > 0, deg
        assert float(np.median(ev.wall_gaps)) == pytest.approx(float(np.median(straight.wall_gaps)), rel=1e-6)
        assert abs(ev.extent - straight.extent) <= 0.01 * straight.extent, deg


def test_a_mirrored_drawing_is_as_wide_as_the_drawing(tmp_path: Path) -> None:
    src = _plan(tmp_path, door_style="ocs")
    doc = _turned_doc(src, 0.0, mirror=True)  # arcs and polylines now in OCS (0, 0, -1)
    before = [tuple(p) for e in doc.modelspace().query("LWPOLYLINE") for p in e.get_points("xy")]
    ev = gather_evidence(doc)
    after = [tuple(p) for e in doc.modelspace().query("LWPOLYLINE") for p in e.get_points("xy")]
    assert before == after  # the evidence reads the drawing, never changes it
    assert abs(ev.extent - gather_evidence(ezdxf.readfile(src)).extent) < 0.01 * ev.extent


def test_a_plan_pasted_as_one_block_is_read_as_the_plan(tmp_path: Path) -> None:
    src = _plan(tmp_path, scheme="zero", units="cm")  # everything on layer 0: walls by geometry
    wrapped = apply_change(src, tmp_path / "one_block.dxf", CHANGES["one_block"])
    doc = ezdxf.readfile(wrapped)
    doc.header["$INSUNITS"] = 0  # and no unit: the block's contents must tell it
    doc.saveas(wrapped)
    plan = read_floorplan(wrapped)
    assert plan.units == "cm", plan.unit_reason
    assert any(i.code == "plan_block" for i in plan.issues)
    assert _rooms(wrapped) == _rooms(src)


def test_a_furniture_block_stays_furniture(tmp_path: Path) -> None:
    """A block that holds fewer entities than modelspace (a desk, a chair) is an object."""
    src = _plan(tmp_path, scheme="zero")
    plan = read_floorplan(src)
    assert not any(i.code == "plan_block" for i in plan.issues)


def test_a_header_the_geometry_rules_out_is_overruled_even_when_two_units_fit() -> None:
    """The hackerspace plan redrawn in metres, header still cm: m and ft both fit its 0.25 texts
    and 24 m extent (close scores), cm makes it 0.24 m across. The close call between m and ft
    used to hand the decision back to the header."""
    gaps = (0.6, 0.6, 0.71, 0.67, 0.67, 0.62, 0.62, 0.71)  # what gather_evidence finds there
    ev = UnitEvidence(text_heights=(0.25,) * 12 + (0.5,) * 6, wall_gaps=gaps, extent=23.82)
    judged = judge_units(ev, "cm")
    assert judged.unit == "m" and judged.disagrees, judged.reason
    # the header still decides when it is as good as the best (mm or cm: walls 60..71 units)
    assert judge_units(UnitEvidence(wall_gaps=(60.0,) * 20, extent=2382.0), "cm").unit == "cm"


def test_a_mirrored_mtext_is_read_at_the_mirror_image_of_its_place(tmp_path: Path) -> None:
    """CAD mirrors an MTEXT into the OCS (0, 0, -1) with its direction reversed; its lines still
    run down the page. It was read as turned 180°: 2.4 m too high on the daoshi plan's
    three-line room texts, so five rooms lost their names."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    attribs = {"char_height": 0.5, "attachment_point": 1, "insert": (10.0, 20.0, 0.0)}
    msp.add_mtext("Room 301\\POffice\\PStaff", dxfattribs=attribs)
    msp.add_lwpolyline([(0, 0), (30, 0), (30, 30), (0, 30)], close=True)
    doc.saveas(tmp_path / "a.dxf")
    for e in msp:
        e.transform(Matrix44.scale(-1, 1, 1))
    doc.saveas(tmp_path / "b.dxf")
    (a,) = read_floorplan(tmp_path / "a.dxf", units="m").texts
    (b,) = read_floorplan(tmp_path / "b.dxf", units="m").texts
    assert (b.x_m, b.y_m) == pytest.approx((-a.x_m, a.y_m), abs=1e-9)


def test_walls_at_an_angle_with_rounded_coordinates_still_show_their_thickness(tmp_path: Path) -> None:
    """The SIST plan's walls run at about 5° and 85°, drawn to whole millimetres: no line was
    exactly in line with the turned axis, so no wall thickness was measured at all."""
    src = _plan(tmp_path, double_walls=True, wall_thickness_m=0.2, units="mm")
    doc = _turned_doc(src, 23.0)
    for e in doc.modelspace().query("LWPOLYLINE"):  # the walls, to whole millimetres
        e.set_points([(round(x), round(y), s, w, b) for x, y, s, w, b in e.get_points("xyseb")])
    ev = gather_evidence(doc)
    straight = gather_evidence(ezdxf.readfile(src))
    assert len(ev.wall_gaps) >= 0.8 * len(straight.wall_gaps) > 0
    assert float(np.median(ev.wall_gaps)) == pytest.approx(200.0, abs=2.0)
