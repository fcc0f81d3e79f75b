"""``isana localize eval`` on the command line: bags, CSV, JSON, CSV and plot outputs."""

from __future__ import annotations

import csv
import json
import struct

import pytest

from tests.localization.test_trajectory import write_pose_bag


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / "poses.bag"
    write_pose_bag(path, [("/truth", "geometry_msgs/msg/PoseStamped", 0.0),
                          ("/odom", "nav_msgs/msg/Odometry", 0.5)])
    return path


def test_eval_reports_the_error_of_each_estimate_as_json(bag, tmp_path, isana_cli):
    est_csv = tmp_path / "est.csv"
    stamps = [1.0 + i * 0.1 for i in range(20)]
    rows = ["t,x,y"] + [f"{t:.1f},{t + 3},{2 * t + (0.2 if i == 7 else 0)}" for i, t in enumerate(stamps)]
    est_csv.write_text("\n".join(rows) + "\n")
    out_csv, out_png = tmp_path / "err.csv", tmp_path / "err.png"
    proc = isana_cli("localize", "eval", f"{bag}#/truth", f"{bag}#/odom", str(est_csv), "--json",
                     "--csv", str(out_csv), "--plot", str(out_png))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["plane"] is None  # the 3-D error by default, as evo_ape
    odom, est = doc["estimates"]
    assert odom["name"] == "/odom"
    assert odom["n"] == 20
    assert odom["rmse_m"] < 1e-6
    assert est["rmse_m"] > 0.01
    assert est["max_m"] > est["median_m"]
    with out_csv.open() as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 40
    assert {"estimate", "t_s", "error_m"} <= set(table[0])
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", out_png.read_bytes()[16:24]) == (1200, 500)


def test_eval_prints_a_plain_table_by_default(bag, isana_cli):
    proc = isana_cli("localize", "eval", f"{bag}#/truth", f"{bag}#/odom")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[1].split()[:3] == ["estimate", "pairs", "rmse"]
    assert lines[2].split()[:2] == ["/odom", "20"]


def test_eval_refuses_an_ambiguous_bag_and_disjoint_stamps(bag, tmp_path, isana_cli):
    proc = isana_cli("localize", "eval", str(bag), f"{bag}#/odom")
    assert proc.returncode == 2
    assert "2 pose topics" in proc.stderr
    late = tmp_path / "late.csv"
    late.write_text("t,x,y\n100,0,0\n101,1,1\n")
    proc = isana_cli("localize", "eval", f"{bag}#/truth", str(late))
    assert proc.returncode == 2
    assert "only 0 poses have stamps within" in proc.stderr
    proc = isana_cli("localize", "eval", f"{bag}#/truth", str(late), "--offset-s", "-99")
    assert proc.returncode == 0, proc.stderr
    proc = isana_cli("localize")
    assert proc.returncode == 2
    assert "choose an action" in proc.stderr
