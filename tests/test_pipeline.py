"""The whole pipeline on the demo building: the headless demo, sims, and determinism."""

from __future__ import annotations

import json

import pytest

from isana.io.log import read_log


def test_the_headless_demo_arrives_and_logs_a_session_header(isana_cli, tmp_path):
    log = tmp_path / "demo.jsonl"
    proc = isana_cli("demo", "--headless", "--log", str(log), timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines, "the demo said nothing"
    assert any("arrived" in line.lower() for line in lines), proc.stdout[-2000:]
    header = json.loads(log.read_text().splitlines()[0])
    assert header["type"] == "session" and header["schema"] == 1
    session = read_log(log)
    kinds = {r["type"] for r in session.records}
    assert {"pose", "route", "announce", "command", "arrived"} <= kinds
    assert oct(log.stat().st_mode & 0o777) == "0o600"


def test_a_keyed_sim_walk_follows_the_keys(isana_cli, tmp_path):
    keys = tmp_path / "keys.jsonl"
    keys.write_text("\n".join(json.dumps(k) for k in [
        {"t": 0.5, "key": "w"}, {"t": 1.0, "key": "up"}, {"t": 1.5, "key": "up"},
        {"t": 2.0, "key": "shift+left"}, {"t": 2.5, "key": "a"}]) + "\n")
    log = tmp_path / "keys.jsonl.log"
    proc = isana_cli("sim", "--from", "Lobby", "--to", "101", "--keys", str(keys), "--headless",
                     "--log", str(log), "--max-s", "5", timeout=300)
    assert proc.returncode == 0, proc.stderr
    session = read_log(log)
    commands = [r for r in session.records if r["type"] == "command"]
    assert [c["action"] for c in commands if c["source"] == "key"] == [
        "where_am_i", "step_forward", "step_forward", "turn_left_90", "whats_around"]
    poses = session.of_type("pose")
    assert poses[0]["x_m"] != poses[-1]["x_m"] or poses[0]["y_m"] != poses[-1]["y_m"]
    assert any(r["type"] == "announce" and r["text"].startswith("You are") for r in session.records)


@pytest.mark.parametrize("bad", ["{not json\n", '{"t": -1, "key": "up"}\n', '{"t": 1, "key": "zz"}\n'])
def test_a_bad_key_file_is_one_line_and_exit_2(isana_cli, tmp_path, bad):
    keys = tmp_path / "keys.jsonl"
    keys.write_text(bad)
    proc = isana_cli("sim", "--from", "Lobby", "--to", "101", "--keys", str(keys), "--headless",
                     "--log", str(tmp_path / "x.jsonl"))
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1
    assert str(keys) in proc.stderr


def test_an_unknown_place_suggests_close_names(isana_cli, tmp_path):
    proc = isana_cli("sim", "--from", "Loby", "--to", "101", "--headless",
                     "--log", str(tmp_path / "x.jsonl"))
    assert proc.returncode == 2
    assert "Lobby" in proc.stderr


def _guided_walk(to: str, tmp_path):
    from isana.session import SessionSpec, run_walk

    return run_walk(SessionSpec(from_place="Lobby", to_place=to, follow_route=True,
                                log_path=tmp_path / f"{to}.jsonl"), max_s=240.0)


@pytest.mark.parametrize("to", ["102", "610", "619", "Water fountain"])
def test_the_guided_walker_arrives_past_the_demo_scene(tmp_path, to):
    result = _guided_walk(to, tmp_path)
    assert result.arrived, (to, result.stopped_because, result.duration_s)


@pytest.mark.slow
def test_the_guided_walker_arrives_everywhere_in_the_demo_building(tmp_path, repo_root):
    from isana.io.mapfile import load_map
    from isana.mapping.places import destinations

    smap = load_map(repo_root / "maps" / "demo" / "building.json")
    missed = []
    for place in destinations(smap):
        if place.name == "Lobby":
            continue
        result = _guided_walk(place.name, tmp_path)
        if not result.arrived:
            missed.append((place.name, result.stopped_because))
    assert missed == []
