"""``isana map`` as a user runs it: build, info --json, render, poi, connect, bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tests.mapping.plangen import PlanSpec, write_plan


@pytest.fixture
def demo_copy(repo_root: Path, tmp_path: Path) -> Path:
    p = tmp_path / "building.json"
    shutil.copy(repo_root / "maps" / "demo" / "building.json", p)
    return p


def test_map_info_json_has_the_contract_shape(isana_cli, demo_copy: Path) -> None:  # type: ignore[no-untyped-def]
    res = isana_cli("map", "info", str(demo_copy), "--json")
    assert res.returncode == 0, res.stderr
    info = json.loads(res.stdout)
    assert set(info) == {"levels", "connectors", "sources"}
    for src in info["sources"]:
        assert {"file", "unit", "unit_to_m", "unit_reason"} <= set(src)
        assert isinstance(src["unit_to_m"], float) and src["unit_reason"]
    lvl = info["levels"][1]
    assert set(lvl) == {"level", "rooms", "hallways", "unknown_areas", "doors", "pois", "issues"}
    assert lvl["level"] == 6
    room = lvl["rooms"][0]
    assert set(room) == {"label", "area_m2", "doors", "centroid"}
    assert set(lvl["hallways"][0]) == {"label", "area_m2", "doors"}
    assert lvl["hallways"][0]["label"] == "Corridor" and lvl["hallways"][0]["doors"] >= 10
    assert {c["name"] for c in info["connectors"]} == {"Elevator", "Stairs"}


def test_build_multi_floor_with_levels_and_auto_connect(isana_cli, tmp_path: Path, repo_root: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "b.json"
    demo = repo_root / "maps" / "demo"
    res = isana_cli(
        "map",
        "build",
        str(demo / "level1.dxf"),
        str(demo / "level6.dxf"),
        "--levels",
        "1,6",
        "-o",
        str(out),
        "--no-cache",
    )
    assert res.returncode == 0, res.stderr
    info = json.loads(isana_cli("map", "info", str(out), "--json").stdout)
    assert [lv["level"] for lv in info["levels"]] == [1, 6]
    conns = {c["kind"]: c for c in info["connectors"]}
    assert conns["elevator"]["levels"] == [1, 6] and conns["stairs"]["levels"] == [1, 6]
    assert conns["elevator"]["x_m"] == pytest.approx(12.75, abs=0.2)


def test_build_uses_the_cache_the_second_time(isana_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    plan = tmp_path / "p.dxf"
    write_plan(PlanSpec(), plan)
    env = {"ISANA_CACHE_DIR": str(tmp_path / "cache")}
    first = isana_cli("map", "build", str(plan), "-o", str(tmp_path / "a.json"), env=env)
    second = isana_cli("map", "build", str(plan), "-o", str(tmp_path / "b.json"), env=env)
    assert first.returncode == second.returncode == 0
    assert "from the cache" not in first.stdout
    assert "from the cache" in second.stdout
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    other = isana_cli("map", "build", str(plan), "--door-min", "3", "-o", str(tmp_path / "c.json"), env=env)
    assert "from the cache" not in other.stdout


def test_layers_override_maps_unknown_layer_names(isana_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    plan = tmp_path / "p.dxf"
    write_plan(PlanSpec(scheme="custom"), plan)
    res = isana_cli(
        "map",
        "build",
        str(plan),
        "--layers",
        "wall=LYR_17,door=LYR_22",
        "--layers",
        "label=LYR_30,furniture=LYR_40",
        "--no-cache",
        "-o",
        str(tmp_path / "m.json"),
        "--json",
    )
    assert res.returncode == 0, res.stderr
    lvl = json.loads(res.stdout)["levels"][0]
    assert len(lvl["rooms"]) == 12 and lvl["hallways"][0]["doors"] == 12


def test_render_writes_a_png_of_every_level_or_one(isana_cli, demo_copy: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    for extra, name in (([], "all.png"), (["--level", "6"], "six.png")):
        res = isana_cli("map", "render", str(demo_copy), "-o", str(tmp_path / name), "--dpi", "40", *extra)
        assert res.returncode == 0, res.stderr
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = isana_cli("map", "render", str(demo_copy), "-o", str(tmp_path / "x.png"), "--level", "2")
    assert res.returncode == 2 and "level 2 is not in this map" in res.stderr


def test_poi_add_remove_and_connect_edit_the_file(isana_cli, demo_copy: Path) -> None:  # type: ignore[no-untyped-def]
    assert (
        isana_cli(
            "map", "poi", "add", str(demo_copy), "--name", "Bench", "--at", "20,7", "--level", "6"
        ).returncode
        == 0
    )
    res = isana_cli("map", "poi", "add", str(demo_copy), "--name", "In wall", "--at", "15,6", "--level", "6")
    assert res.returncode == 2
    assert res.stderr.startswith("isana: ") and "inside a wall" in res.stderr and res.stderr.count("\n") == 1
    info = json.loads(isana_cli("map", "info", str(demo_copy), "--json").stdout)
    assert "Bench" in [p["name"] for p in info["levels"][1]["pois"]]
    assert isana_cli("map", "poi", "remove", str(demo_copy), "--name", "bench").returncode == 0
    res = isana_cli(
        "map",
        "connect",
        str(demo_copy),
        "--kind",
        "stairs",
        "--name",
        "Fire stairs",
        "--at",
        "20,7",
        "--levels",
        "1,6",
    )
    assert res.returncode == 0, res.stderr
    info = json.loads(isana_cli("map", "info", str(demo_copy), "--json").stdout)
    assert "Bench" not in [p["name"] for p in info["levels"][1]["pois"]]
    assert "Fire stairs" in [c["name"] for c in info["connectors"]]
    res = isana_cli(
        "map", "connect", str(demo_copy), "--kind", "stairs", "--name", "X", "--at", "20,7", "--levels", "6"
    )
    assert res.returncode == 2 and "at least two different levels" in res.stderr


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty"),
        (b"\x00\x01\x02\x03binary\xff", "not a DXF"),
        (b"0\nSECTION\n2\nENTITIES\n0\nLINE\n8\n0\n10\n", ""),
    ],
)
def test_bad_dxf_input_exits_2_with_one_line(isana_cli, tmp_path: Path, content: bytes, message: str) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "bad.dxf"
    p.write_bytes(content)
    res = isana_cli("map", "build", str(p), "-o", str(tmp_path / "m.json"), "--no-cache", timeout=60)
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert str(p) in res.stderr and message in res.stderr


def test_a_drawing_without_walls_or_labels(isana_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import ezdxf

    doc = ezdxf.new()
    doc.modelspace().add_text("Lobby", height=0.3)
    doc.saveas(tmp_path / "nowalls.dxf")
    res = isana_cli(
        "map", "build", str(tmp_path / "nowalls.dxf"), "-o", str(tmp_path / "m.json"), "--no-cache"
    )
    assert res.returncode == 2 and "no walls found" in res.stderr
    plan = tmp_path / "nolabels.dxf"
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline(
        [(0, 0), (5, 0), (5, 4), (0, 4)], close=True, dxfattribs={"layer": "A-WALL"}
    )
    doc.saveas(plan)
    res = isana_cli("map", "build", str(plan), "-o", str(tmp_path / "m.json"), "--no-cache", "--json")
    assert res.returncode == 0, res.stderr
    lvl = json.loads(res.stdout)["levels"][0]
    assert lvl["rooms"] == [] and lvl["unknown_areas"] == 1
    assert [i["code"] for i in lvl["issues"]] == ["no_labels", "no_doors"]


def test_usage_errors_exit_2(isana_cli, demo_copy: Path) -> None:  # type: ignore[no-untyped-def]
    res = isana_cli("map")
    assert res.returncode == 2 and "choose an action" in res.stderr
    res = isana_cli("map", "poi", "add", str(demo_copy), "--name", "X", "--at", "nope")
    assert res.returncode == 2 and "--at" in res.stderr
    res = isana_cli("map", "build", str(demo_copy) + ".missing.dxf", "-o", "x.json")
    assert res.returncode == 2 and "no such" in res.stderr


def test_mutated_dxf_files_build_or_fail_in_one_line(isana_cli, tmp_path: Path, repo_root: Path) -> None:  # type: ignore[no-untyped-def]
    import numpy as np

    rng = np.random.default_rng(5)
    data = bytearray((repo_root / "maps" / "demo" / "level6.dxf").read_bytes())
    for k in range(4):
        mutated = bytearray(data)
        for pos in rng.integers(0, len(data), size=40):
            mutated[pos] = int(rng.integers(48, 58))  # digits: damaged numbers, group codes and handles
        p = tmp_path / f"m{k}.dxf"
        p.write_bytes(bytes(mutated))
        res = isana_cli("map", "build", str(p), "-o", str(tmp_path / f"m{k}.json"), "--no-cache", timeout=120)
        assert res.returncode in (0, 2), res.stderr
        if res.returncode == 2:
            assert res.stderr.count("\n") == 1 and res.stderr.startswith("isana: ")
        else:
            assert res.stderr == ""
