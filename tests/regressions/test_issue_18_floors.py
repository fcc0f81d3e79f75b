"""Issue 18: two floors of one building drawn in different coordinates are aligned by their
stairs and elevators, connectors join them, and ``map info`` / ``map where --drawing`` say how."""

from __future__ import annotations

import json
from pathlib import Path

import ezdxf

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from tests.hardening._cli import run_cli
from tests.mapping.plangen import PlanSpec, write_plan

SPEC = PlanSpec(rooms_per_side=4, furniture=False)
L = 4 * 4.0 + 1.5  # the corridor's length: closets at x 16..17.5


def _floor(tmp_path: Path, name: str, shift: tuple[float, float]) -> Path:
    """The generated floor with stairs and an elevator in its closets, every entity moved by ``shift``."""
    p = tmp_path / name
    write_plan(SPEC, p)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for layer in ("A-FLOR-STRS", "A-FLOR-EVTR"):
        doc.layers.add(layer)
    for k in range(6):  # stair treads in the south closet
        y = 0.6 + 0.6 * k
        msp.add_line((16.2, y), (17.3, y), dxfattribs={"layer": "A-FLOR-STRS"})
    msp.add_lwpolyline(  # the elevator car in the north closet
        [(16.3, 8.0), (17.2, 8.0), (17.2, 9.2), (16.3, 9.2)], close=True, dxfattribs={"layer": "A-FLOR-EVTR"}
    )
    if shift != (0.0, 0.0):
        for e in msp:
            e.translate(shift[0], shift[1], 0.0)
    doc.saveas(p)
    return p


def test_floors_in_different_coordinates_are_aligned_by_stairs_and_elevators(tmp_path: Path) -> None:
    f1 = _floor(tmp_path, "f1.dxf", (0.0, 0.0))
    f2 = _floor(tmp_path, "f2.dxf", (500.0, 300.0))
    smap = build_semantic_map([read_floorplan(f1), read_floorplan(f2)], [1, 2])
    kinds = sorted(c.kind for c in smap.connectors)
    assert kinds == ["elevator", "stairs"]
    assert all(c.levels == (1, 2) for c in smap.connectors)
    src = smap.meta["sources"]
    assert isinstance(src, list)
    assert src[1]["offset_m"] == [-500.0, -300.0] and "matched" in src[1]["aligned_by"]
    # the same room lies at the same map position on both floors
    r1 = next(r for r in smap.levels[0].rooms if r.label == "R101")
    r2 = next(r for r in smap.levels[1].rooms if r.label == "R101")
    assert abs(r1.centroid_x_m - r2.centroid_x_m) < 0.2 and abs(r1.centroid_y_m - r2.centroid_y_m) < 0.2


def test_map_info_says_how_floors_were_matched_and_where_takes_drawing_coordinates(tmp_path: Path) -> None:
    f1 = _floor(tmp_path, "f1.dxf", (0.0, 0.0))
    f2 = _floor(tmp_path, "f2.dxf", (500.0, 300.0))
    out = tmp_path / "b.json"
    assert run_cli("map", "build", f1, f2, "--levels", "1,2", "-o", out, "--no-cache").code == 0
    info = run_cli("map", "info", out)
    line = "f2.dxf: moved by -500, -300 m to align floors (2 stairs/elevator positions matched)"
    assert line in info.stdout
    js = json.loads(run_cli("map", "info", out, "--json").stdout)
    assert js["sources"][1]["offset_m"] == [-500.0, -300.0]
    # R101 is at (2, 2.5) in floor 1's drawing and at (502, 302.5) in floor 2's
    res = run_cli("map", "where", out, "--at", "502,302.5", "--level", "2", "--drawing", "--json")
    w = json.loads(res.stdout)
    assert w["kind"] == "room" and w["label"] == "R101" and w["level"] == 2
    w_map = json.loads(run_cli("map", "where", out, "--at", "2,2.5", "--level", "2", "--json").stdout)
    assert w_map == w


def test_floors_already_in_one_frame_are_not_moved(tmp_path: Path) -> None:
    f1 = _floor(tmp_path, "f1.dxf", (0.0, 0.0))
    f2 = _floor(tmp_path, "f2.dxf", (0.0, 0.0))
    smap = build_semantic_map([read_floorplan(f1), read_floorplan(f2)], [1, 2])
    src = smap.meta["sources"]
    assert isinstance(src, list) and src[1]["offset_m"] == [0.0, 0.0]
    assert "already agree" in src[1]["aligned_by"]
