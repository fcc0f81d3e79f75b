"""Floors of one building drawn turned, mirrored, shifted and in other units are laid on the first
floor's frame by a rigid transform found from their stairs and elevators (issue 18).

Each test draws the floors with ezdxf: the generated corridor plan with stairs in the south
closet, an elevator in the north closet and a second elevator in room R101's corner, then moves
every entity of the second floor in its drawing (turn about the origin, then a shift, in the
drawing's unit).
"""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf.math import Matrix44

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.floor_match import Rigid, best_transforms
from isana.mapping.model import SemanticMap
from isana.mapping.where import locate, source_transform
from tests.mapping.plangen import UNIT_CODES, PlanSpec, write_plan

SPEC = PlanSpec(rooms_per_side=4, furniture=False)


def _floor(
    tmp_path: Path,
    name: str,
    *,
    turn_deg: float = 0.0,
    shift_m: tuple[float, float] = (0.0, 0.0),
    mirror: bool = False,
    units: str = "m",
    room_elevator: bool = True,
) -> Path:
    p = tmp_path / name
    write_plan(PlanSpec(rooms_per_side=SPEC.rooms_per_side, furniture=False, units=units), p)
    f = UNIT_CODES[units][1]
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for layer in ("A-FLOR-STRS", "A-FLOR-EVTR"):
        doc.layers.add(layer)
    for k in range(6):  # stair treads in the south closet (x 16..17.5, y 0..5)
        y = (0.6 + 0.6 * k) * f
        msp.add_line((16.2 * f, y), (17.3 * f, y), dxfattribs={"layer": "A-FLOR-STRS"})
    cars = [(16.3, 8.0, 17.2, 9.2)]  # the elevator car in the north closet
    if room_elevator:
        cars.append((0.3, 0.3, 1.2, 1.5))  # and one in R101's south-west corner
    for x0, y0, x1, y1 in cars:
        msp.add_lwpolyline(
            [(x0 * f, y0 * f), (x1 * f, y0 * f), (x1 * f, y1 * f), (x0 * f, y1 * f)],
            close=True,
            dxfattribs={"layer": "A-FLOR-EVTR"},
        )
    m = Matrix44.chain(
        Matrix44.scale(1, -1, 1) if mirror else Matrix44(),
        Matrix44.z_rotate(math.radians(turn_deg)),
        Matrix44.translate(shift_m[0] * f, shift_m[1] * f, 0),
    )
    for e in msp:
        e.transform(m)
    doc.saveas(p)
    return p


def _drawn(x: float, y: float, turn_deg: float, shift_m: tuple[float, float], mirror: bool = False) -> tuple:
    """Where floor 1's point (x, y) lies in the moved floor's drawing (metres)."""
    if mirror:
        y = -y
    c, s = math.cos(math.radians(turn_deg)), math.sin(math.radians(turn_deg))
    return c * x - s * y + shift_m[0], s * x + c * y + shift_m[1]


def _build(tmp_path: Path, **moved: object) -> SemanticMap:
    f1 = _floor(tmp_path, "f1.dxf")
    f2 = _floor(tmp_path, "f2.dxf", **moved)  # type: ignore[arg-type]
    return build_semantic_map([read_floorplan(f1), read_floorplan(f2)], [1, 2])


def _rooms_agree(smap: SemanticMap, tol_m: float) -> None:
    for label in ("R101", "R104", "R203"):
        r1 = next(r for r in smap.levels[0].rooms if r.label == label)
        r2 = next(r for r in smap.levels[1].rooms if r.label == label)
        assert math.hypot(r1.centroid_x_m - r2.centroid_x_m, r1.centroid_y_m - r2.centroid_y_m) < tol_m, label


def test_a_floor_turned_a_quarter_and_shifted_is_turned_back(tmp_path: Path) -> None:
    shift = (300.0, -40.0)
    smap = _build(tmp_path, turn_deg=90.0, shift_m=shift)
    src = smap.meta["sources"][1]  # type: ignore[index]
    assert src["rotation_deg"] == -90.0 and "mirrored" not in src
    assert (
        "3 stairs/elevator positions matched" in src["aligned_by"]
        and "turned 90° clockwise" in src["aligned_by"]
    )
    # map = R(-90°) · drawing + offset undoes drawing = R(90°) · floor1 + shift
    assert src["offset_m"] == pytest.approx([40.0, 300.0], abs=0.01)
    assert sorted(c.kind for c in smap.connectors) == ["elevator", "elevator", "stairs"]
    assert all(c.levels == (1, 2) for c in smap.connectors)
    _rooms_agree(smap, 0.2)
    # map where --drawing: R101's centre (2, 2.5) as floor 2's drawing has it
    x, y = _drawn(2.0, 2.5, 90.0, shift)
    w = locate(smap, x, y, 2, drawing=True)
    assert (w.kind, w.label) == ("room", "R101")
    assert source_transform(smap, 2)[1] == -90.0


def test_a_floor_turned_a_few_degrees_in_centimetres_is_turned_back(tmp_path: Path) -> None:
    smap = _build(tmp_path, turn_deg=7.0, shift_m=(12.0, 5.0), units="cm")
    src = smap.meta["sources"][1]  # type: ignore[index]
    assert src["units"] == "cm" and src["rotation_deg"] == pytest.approx(-7.0, abs=0.3)
    assert len(smap.connectors) == 3
    _rooms_agree(smap, 0.3)
    x, y = _drawn(10.0, 10.0, 7.0, (12.0, 5.0))  # R203's middle
    assert locate(smap, x, y, 2, drawing=True).label == "R203"


def test_a_floor_in_millimetres_with_one_connector_missing(tmp_path: Path) -> None:
    smap = _build(tmp_path, turn_deg=180.0, shift_m=(80.0, 30.0), units="mm", room_elevator=False)
    p2 = smap.meta["sources"][1]  # type: ignore[index]
    assert p2["units"] == "mm"
    assert p2["rotation_deg"] == 180.0 and "2 stairs/elevator positions matched" in p2["aligned_by"]
    assert p2["offset_m"] == pytest.approx([80.0, 30.0], abs=0.01)
    kinds = sorted((c.kind, c.levels) for c in smap.connectors)
    assert kinds == [("elevator", (1, 2)), ("stairs", (1, 2))]  # R101's elevator is on floor 1 only
    _rooms_agree(smap, 0.2)


def test_a_mirrored_floor_is_mirrored_back_only_because_its_connectors_need_it(tmp_path: Path) -> None:
    smap = _build(tmp_path, mirror=True, shift_m=(0.0, 50.0))
    src = smap.meta["sources"][1]  # type: ignore[index]
    assert src.get("mirrored") is True and "3 stairs/elevator positions matched" in src["aligned_by"]
    _rooms_agree(smap, 0.2)
    x, y = _drawn(6.0, 9.5, 0.0, (0.0, 50.0), mirror=True)  # R202's middle
    assert locate(smap, x, y, 2, drawing=True).label == "R202"


def test_turned_floors_are_not_mirrored_and_unmoved_floors_stay(tmp_path: Path) -> None:
    smap = _build(tmp_path)
    src = smap.meta["sources"][1]  # type: ignore[index]
    assert src["offset_m"] == [0.0, 0.0] and "rotation_deg" not in src
    assert "3 stairs/elevator positions already agree" in src["aligned_by"]


def test_an_extra_connector_on_one_floor_costs_one_match_not_the_turn() -> None:
    ref = [("stairs", 0.0, 0.0), ("elevator", 20.0, 0.0), ("elevator", 20.0, 12.0)]
    turn = Rigid(90.0, 100.0, 7.0)
    moved = turn.apply(np.array([(x, y) for _, x, y in ref]))
    pts = [(k, float(x), float(y)) for (k, _, _), (x, y) in zip(ref, moved, strict=True)]
    pts.append(("stairs", 150.0, 150.0))  # drawn on this floor only
    best = best_transforms(ref, pts)[0]
    assert best.matches == 3 and best.rigid.theta_deg == -90.0 and not best.rigid.mirrored
    back = best.rigid.apply(moved)
    assert np.allclose(back, [(x, y) for _, x, y in ref], atol=1e-6)


def test_two_like_connectors_alone_are_ambiguous_and_keep_the_smaller_turn() -> None:
    ref = [("stairs", 0.0, 0.0), ("stairs", 10.0, 0.0)]
    pts = [("stairs", 5.0, 5.0), ("stairs", 15.0, 5.0)]
    best = best_transforms(ref, pts)[0]
    assert (
        best.matches == 2 and best.rigid.theta_deg == 0.0 and (best.rigid.tx, best.rigid.ty) == (-5.0, -5.0)
    )


def test_many_like_connectors_on_a_grid_with_some_missing_are_matched() -> None:
    """40 like stair symbols on a regular grid (every distance repeats), three missing on the
    turned floor: the search stays bounded and finds the turn."""
    ref = [("stairs", float(x * 6), float(y * 6)) for x in range(8) for y in range(5)]
    moved = Rigid(90.0, 13.0, -4.0).apply(np.array([(x, y) for _, x, y in ref]))
    pts = [("stairs", float(x), float(y)) for x, y in moved][:-3]
    best = best_transforms(ref, pts)[0]
    assert best.matches == 37 and best.rigid.theta_deg == -90.0
    assert (best.rigid.tx, best.rigid.ty) == pytest.approx((4.0, 13.0), abs=1e-6)


def _winged_floor(tmp_path: Path, name: str, turn_deg: float, shift_m: tuple[float, float]) -> Path:
    """The plan without stairs or elevators, with a wing on its south-east end (so that no turn
    but the right one lays its walls on themselves)."""
    p = tmp_path / name
    write_plan(SPEC, p)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    msp.add_lwpolyline([(17.5, 0), (24, 0), (24, 4), (17.5, 4)], dxfattribs={"layer": "A-WALL"})
    msp.add_line((20.5, 0), (20.5, 4), dxfattribs={"layer": "A-WALL"})
    m = Matrix44.chain(Matrix44.z_rotate(math.radians(turn_deg)), Matrix44.translate(*shift_m, 0))
    for e in msp:
        e.transform(m)
    doc.saveas(p)
    return p


def test_without_connectors_a_floor_turned_a_quarter_is_laid_outline_on_outline(tmp_path: Path) -> None:
    f1 = _winged_floor(tmp_path, "f1.dxf", 0.0, (0.0, 0.0))
    f2 = _winged_floor(tmp_path, "f2.dxf", 90.0, (500.0, 200.0))
    smap = build_semantic_map([read_floorplan(f1), read_floorplan(f2)], [1, 2])
    src = smap.meta["sources"][1]  # type: ignore[index]
    assert "outlines of the same size" in src["aligned_by"] and src["rotation_deg"] == -90.0
    _rooms_agree(smap, 0.3)
