"""The committed demo building: what the planner, simulator and app rely on."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from collections import deque
from pathlib import Path

import numpy as np
import pytest

from isana.io.mapfile import load_map
from isana.mapping.model import SemanticMap
from isana.mapping.topology import build_topology, region_node


@pytest.fixture(scope="module")
def demo(repo_root: Path) -> SemanticMap:
    return load_map(repo_root / "maps" / "demo" / "building.json")


def test_demo_building_has_levels_1_and_6_joined_by_elevator_and_stairs(demo: SemanticMap) -> None:
    assert demo.level_numbers == (1, 6)
    kinds = {c.kind: c for c in demo.connectors}
    assert set(kinds) == {"elevator", "stairs"}
    for c in demo.connectors:
        assert c.levels == (1, 6)
        for lvl in demo.levels:
            r, col = lvl.cell_of(c.x_m, c.y_m)
            assert not lvl.blocked[r, col]
            assert lvl.region_at(c.x_m, c.y_m) is not None


def test_demo_level_6_has_rooms_601_and_a_hallway_loop_with_many_doors(demo: SemanticMap) -> None:
    lvl = demo.level(6)
    labels = {r.label for r in lvl.rooms}
    assert {f"6{i:02d}" for i in range(1, 21)} <= labels
    (hall,) = lvl.hallways
    assert hall.label == "Corridor"
    assert len(hall.door_ids) >= 10
    assert 150 < hall.area_m2 < 160  # the 2 m wide loop around the core
    rows, cols = lvl.shape
    width_m, height_m = cols * lvl.resolution_m, rows * lvl.resolution_m
    assert 35 <= width_m <= 40 and 32 <= height_m <= 37


def test_the_lobby_is_a_labelled_room_of_level_1(demo: SemanticMap) -> None:
    lobby = [r for r in demo.level(1).rooms if r.label == "Lobby"]
    assert len(lobby) == 1
    assert lobby[0].area_m2 == pytest.approx(17 * 6, rel=0.03)
    assert len(lobby[0].door_ids) == 3  # two onto the corridor, the entrance


def test_every_door_opening_is_walkable_and_joins_its_regions(demo: SemanticMap) -> None:
    for lvl in demo.levels:
        for d in lvl.doors:
            r, c = lvl.cell_of(d.x_m, d.y_m)
            assert not lvl.blocked[r, c]
            assert lvl.doors_mask[r, c]
            assert 1 <= len(d.region_ids) <= 2


def _reach(free: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    seen = np.zeros_like(free)
    seen[start] = True
    todo = deque([start])
    rows, cols = free.shape
    while todo:
        r, c = todo.popleft()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if 0 <= nr < rows and 0 <= nc < cols and free[nr, nc] and not seen[nr, nc]:
                    seen[nr, nc] = True
                    todo.append((nr, nc))
    return seen


def test_walls_stop_eight_connected_walks_so_regions_meet_only_at_doors(demo: SemanticMap) -> None:
    for lvl in demo.levels:
        free = ~lvl.blocked & ~lvl.doors_mask  # shut every door
        for room in lvl.rooms:
            seen = _reach(free, lvl.cell_of(*room.anchor))
            reached = set(np.unique(lvl.region_ids[seen]).tolist()) - {-1}
            assert reached == {room.region_id}, room.label


def test_walls_are_at_least_two_cells_thick(demo: SemanticMap) -> None:
    for lvl in demo.levels:
        w = lvl.walls
        block = w[:-1, :-1] & w[1:, :-1] & w[:-1, 1:] & w[1:, 1:]  # 2 × 2 all-wall blocks
        covered = np.zeros_like(w)
        covered[:-1, :-1] |= block
        covered[1:, :-1] |= block
        covered[:-1, 1:] |= block
        covered[1:, 1:] |= block
        assert not (w & ~covered).any(), f"level {lvl.level}: a wall cell in no 2 × 2 wall block"


def test_the_topology_graph_spans_both_floors(demo: SemanticMap) -> None:
    import networkx as nx

    g = build_topology(demo)
    a = next(r for r in demo.level(1).rooms if r.label == "Lobby")
    b = next(r for r in demo.level(6).rooms if r.label == "610")
    path = nx.shortest_path(g, region_node(1, a.region_id), region_node(6, b.region_id))
    assert any(n[0] == "connector" for n in path)


@pytest.mark.slow
def test_make_demo_reproduces_the_committed_map_byte_for_byte(repo_root: Path, tmp_path: Path) -> None:
    work = tmp_path / "demo"
    work.mkdir()
    shutil.copy(repo_root / "maps" / "demo" / "make_demo.py", work / "make_demo.py")
    # the script builds next to itself; run the copy so the committed files stay untouched
    script = (
        (work / "make_demo.py")
        .read_text()
        .replace("REPO = HERE.parents[1]", f"REPO = Path({str(repo_root)!r})")
    )
    (work / "make_demo.py").write_text(script)
    subprocess.run([sys.executable, str(work / "make_demo.py")], check=True, capture_output=True, timeout=300)
    for name in ("level1.dxf", "level6.dxf", "building.json"):
        got = hashlib.sha256((work / name).read_bytes()).hexdigest()
        want = hashlib.sha256((repo_root / "maps" / "demo" / name).read_bytes()).hexdigest()
        assert got == want, name
