"""``isana plan``: the contract's JSON for routes and MovingAI scenarios, and its refusals."""

from __future__ import annotations

import json

import pytest

DEMO = "maps/demo/building.json"


@pytest.fixture
def demo_map(repo_root):
    path = repo_root / DEMO
    if not path.is_file():
        pytest.skip("the demo building map is not built yet")
    return path


def test_scenario_lengths_are_json_lines_in_order_equal_to_the_optimum(isana_cli, shared_data):
    folder = shared_data / "movingai"
    done = isana_cli("plan", "--grid", str(folder / "room-64-64-8.map"),
                     "--scen", str(folder / "room-64-64-8.scen"), "--json")
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    optima = [float(line.split("\t")[8]) for line in
              (folder / "room-64-64-8.scen").read_text().splitlines()[1:] if line.strip()]
    assert [r["index"] for r in rows] == list(range(len(optima)))
    assert all(set(r) == {"index", "length"} for r in rows)
    assert max(abs(r["length"] - o) for r, o in zip(rows, optima)) <= 1e-3


def test_a_large_city_map_stays_exact_over_all_its_scenarios(isana_cli, shared_data):
    folder = shared_data / "movingai"
    done = isana_cli("plan", "--grid", str(folder / "Berlin_1_256.map"),
                     "--scen", str(folder / "Berlin_1_256.scen"), "--json")
    assert done.returncode == 0, done.stderr
    optima = [float(line.split("\t")[8]) for line in
              (folder / "Berlin_1_256.scen").read_text().splitlines()[1:] if line.strip()]
    got = [json.loads(line)["length"] for line in done.stdout.splitlines()]
    assert len(got) == len(optima)
    assert max(abs(g - o) for g, o in zip(got, optima)) <= 1e-3


def test_an_unreachable_scenario_has_length_minus_one(isana_cli, tmp_path):
    grid = tmp_path / "split.map"
    grid.write_text("type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n")
    scen = tmp_path / "split.scen"
    scen.write_text("version 1\n0\tsplit.map\t5\t3\t0\t0\t4\t2\t0\n"
                    "0\tsplit.map\t5\t3\t0\t0\t1\t2\t2.41421356\n")
    done = isana_cli("plan", "--grid", str(grid), "--scen", str(scen), "--json")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ['{"index":0,"length":-1}', '{"index":1,"length":2.41421356}']


def test_a_scenario_outside_the_map_is_refused(isana_cli, tmp_path):
    grid = tmp_path / "g.map"
    grid.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    scen = tmp_path / "g.scen"
    scen.write_text("version 1\n0\tg.map\t2\t2\t0\t0\t5\t1\t1\n")
    done = isana_cli("plan", "--grid", str(grid), "--scen", str(scen), "--json")
    assert done.returncode == 2
    assert "scenario 0 goal (x=5, y=1) lies outside the 2×2 map" in done.stderr


def test_grid_without_scen_is_a_usage_error(isana_cli, tmp_path):
    done = isana_cli("plan", "--grid", str(tmp_path / "x.map"), "--json")
    assert done.returncode == 2
    assert "--grid and --scen go together" in done.stderr


def test_a_route_on_the_demo_building_has_the_contract_keys(isana_cli, demo_map):
    done = isana_cli("plan", str(demo_map), "--from", "Lobby", "--to", "601", "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert {"length_m", "waypoints", "turns", "levels", "instructions"} <= set(out)
    assert out["levels"] == [1, 6]
    assert all(set(w) == {"x_m", "y_m", "level"} for w in out["waypoints"])
    assert out["waypoints"][0]["level"] == 1 and out["waypoints"][-1]["level"] == 6
    assert any("sixth floor" in s for s in out["instructions"])
    assert "arrived" in out["instructions"][-1]
    assert out["length_m"] > 0 and out["turns"] >= 0


def test_feet_and_left_right_reach_the_instructions(isana_cli, demo_map):
    done = isana_cli("plan", str(demo_map), "--from", "Lobby", "--to", "108", "--json",
                     "--units", "feet", "--directions", "leftright")
    assert done.returncode == 0, done.stderr
    text = " ".join(json.loads(done.stdout)["instructions"])
    assert "feet" in text and "o'clock" not in text


def test_an_unknown_place_exits_2_with_close_names(isana_cli, demo_map):
    done = isana_cli("plan", str(demo_map), "--from", "Lobby", "--to", "6011", "--json")
    assert done.returncode == 2
    assert done.stdout == ""
    assert "unknown place '6011'; did you mean" in done.stderr


def test_a_point_off_the_map_exits_2_saying_so(isana_cli, demo_map):
    done = isana_cli("plan", str(demo_map), "--from=-40,-40,1", "--to", "601", "--json")
    assert done.returncode == 2
    assert "is outside the map" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_missing_to_is_a_usage_error(isana_cli, demo_map):
    done = isana_cli("plan", str(demo_map), "--from", "Lobby", "--json")
    assert done.returncode == 2
    assert "--from PLACE and --to PLACE are both required" in done.stderr
