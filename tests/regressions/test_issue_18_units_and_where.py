"""Issue 18: the drawing unit judged from the geometry, implausible extents never silent,
XREF-only and truncated plans named, and ``map where`` as the contract says."""

from __future__ import annotations

import json
from pathlib import Path

import ezdxf
import pytest

from isana.errors import MapError
from isana.io.floorplan import read_floorplan
from tests.hardening._cli import assert_bad_input, run_cli
from tests.mapping.plangen import UNIT_CODES, PlanSpec, write_plan


def _plan_with_header(tmp_path: Path, drawn_in: str, header: str, **spec: object) -> Path:
    """A generated corridor plan drawn in ``drawn_in`` whose $INSUNITS claims ``header``."""
    p = tmp_path / f"drawn_{drawn_in}_header_{header}.dxf"
    write_plan(PlanSpec(units=drawn_in, **spec), p)  # type: ignore[arg-type]
    doc = ezdxf.readfile(p)
    doc.header["$INSUNITS"] = UNIT_CODES[header][0]
    doc.saveas(p)
    return p


@pytest.mark.parametrize(("drawn_in", "header"), [("m", "mm"), ("mm", "m"), ("cm", "in"), ("ft", "m")])
def test_the_geometry_outvotes_a_wrong_header(tmp_path: Path, drawn_in: str, header: str) -> None:
    plan = read_floorplan(_plan_with_header(tmp_path, drawn_in, header))
    assert plan.units == drawn_in
    assert "door swings" in plan.unit_reason and f"$INSUNITS says {header}" in plan.unit_reason
    assert "units_from_geometry" in [i.code for i in plan.issues]
    b = plan.bounds_m
    assert b is not None and 20 < b[2] - b[0] < 40  # 6 rooms of 4 m and a closet


def test_a_right_header_is_kept_and_the_reason_says_the_geometry_agrees(tmp_path: Path) -> None:
    plan = read_floorplan(_plan_with_header(tmp_path, "cm", "cm"))
    assert plan.units == "cm" and "as $INSUNITS says" in plan.unit_reason
    assert "units_from_geometry" not in [i.code for i in plan.issues]


def test_build_says_the_unit_on_stderr_and_info_json_gives_each_source(tmp_path: Path) -> None:
    dxf = _plan_with_header(tmp_path, "m", "mm")
    out = tmp_path / "map.json"
    res = run_cli("map", "build", dxf, "-o", out, "--no-cache")
    assert res.code == 0, res.stderr
    unit_lines = [ln for ln in res.stderr_lines if "unit m" in ln]
    assert len(unit_lines) == 1 and "$INSUNITS says mm" in unit_lines[0], res.stderr
    info = json.loads(run_cli("map", "info", out, "--json").stdout)
    (src,) = info["sources"]
    assert src["file"] == dxf.name and src["unit"] == "m" and src["unit_to_m"] == 1.0
    assert "door swings" in src["unit_reason"]


def test_units_forces_the_unit_and_an_implausible_extent_is_warned(tmp_path: Path) -> None:
    dxf = _plan_with_header(tmp_path, "m", "mm")
    out = tmp_path / "map.json"
    res = run_cli("map", "build", dxf, "--units", "mm", "-o", out, "--no-cache")
    # 0.03 m across is no building: refused by the grid, or kept with a warning, never silent
    assert res.code in (0, 2), res.stderr
    assert "mm" in res.stderr
    if res.code == 0:
        info = json.loads(run_cli("map", "info", out, "--json").stdout)
        codes = {i["code"] for lv in info["levels"] for i in lv["issues"]}
        assert "implausible_extent" in codes


def test_a_plan_too_small_for_a_building_in_any_unit_is_refused(tmp_path: Path) -> None:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    doc.modelspace().add_lwpolyline([(0, 0), (1.2, 0), (1.2, 0.8), (0, 0.8)], close=True)
    p = tmp_path / "tiny.dxf"
    doc.saveas(p)
    line = assert_bad_input(run_cli("map", "build", p, "-o", tmp_path / "m.json", "--no-cache"), p.name)
    assert "too small" in line and "--units" in line


def test_a_plan_of_only_xrefs_names_the_files_it_needs(tmp_path: Path) -> None:
    doc = ezdxf.new("R2010")
    doc.add_xref_def("parts/floor3_walls.dwg", "FLOOR3_WALLS")
    doc.modelspace().add_blockref("FLOOR3_WALLS", (0, 0))
    p = tmp_path / "sheet.dxf"
    doc.saveas(p)
    line = assert_bad_input(run_cli("map", "build", p, "-o", tmp_path / "m.json", "--no-cache"), p.name)
    assert "XREF" in line and "parts/floor3_walls.dwg" in line and "bind" in line


def test_a_truncated_plan_is_named_truncated(tmp_path: Path) -> None:
    src = tmp_path / "whole.dxf"
    write_plan(PlanSpec(), src)
    data = src.read_bytes()
    head = data[: data.index(b"ENTITIES") + 8]  # the header and tables survive, nothing after
    p = tmp_path / "cut.dxf"
    p.write_bytes(head)
    res = run_cli("map", "build", p, "-o", tmp_path / "m.json", "--no-cache")
    line = assert_bad_input(res, p.name)
    assert "truncated" in line or "damaged" in line


def test_map_where_names_room_hallway_wall_and_outside(tmp_path: Path) -> None:
    dxf = tmp_path / "plan.dxf"
    write_plan(PlanSpec(units="cm", furniture=False), dxf)
    out = tmp_path / "map.json"
    assert run_cli("map", "build", dxf, "-o", out, "--no-cache").code == 0

    def where(*extra: str) -> dict[str, object]:
        res = run_cli("map", "where", out, *extra, "--json")
        assert res.code == 0, res.stderr
        obj: dict[str, object] = json.loads(res.stdout)
        assert set(obj) == {"level", "kind", "label", "area_m2", "region"}
        return obj

    room = where("--at", "2,2.5")  # inside R101 (rooms are 4 × 5 m, corridor 2 m wide at y 5..7)
    assert room["kind"] == "room" and room["label"] == "R101" and room["level"] == 1
    assert isinstance(room["area_m2"], float) and 17 < room["area_m2"] < 21
    assert where("--at", "10,6")["kind"] == "hallway"
    wall = where("--at", "4.0,2.5")  # the partition between R101 and R102
    assert wall["kind"] == "wall" and wall["region"] is None
    outside = where("--at=-30,-30")
    assert outside == {"level": 1, "kind": "outside", "label": None, "area_m2": None, "region": None}
    # --drawing: the drawing's own coordinates times its unit (no floor was moved: the same answer)
    assert where("--at", "2,2.5", "--drawing", "--level", "1") == room
    bad = run_cli("map", "where", out, "--at", "2,2.5", "--level", "7", "--json")
    assert_bad_input(bad, match="level")


def test_a_plan_over_the_entity_limit_is_refused_and_big_ones_show_progress(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from isana.io import dxf_reader, floorplan

    p = tmp_path / "plan.dxf"
    write_plan(PlanSpec(rooms_per_side=3), p)
    lines: list[str] = []
    monkeypatch.setattr(floorplan, "PROGRESS_STEP", 10)
    monkeypatch.setattr(dxf_reader, "PROGRESS_STEP", 10)
    read_floorplan(p, progress=lines.append)
    assert lines and all(p.name in ln and "entities" in ln for ln in lines)
    monkeypatch.setattr(floorplan, "MAX_ENTITIES", 20)
    with pytest.raises(MapError, match="more than the 20"):
        read_floorplan(p)
