"""The map cache (issue 22): keyed by input, options and program version; entries carry their own
HMAC and are refused when edited or copied; folder 0700, files 0600."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from isana.io import map_cache
from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from tests.hardening._cli import run_cli
from tests.mapping.plangen import PlanSpec, write_plan

SETTINGS: dict[str, object] = {"levels": [1], "units": None, "resolution_m": 0.1, "recover": False}


@pytest.fixture
def plan(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("ISANA_CACHE_DIR", str(tmp_path / "cache"))
    p = tmp_path / "plan.dxf"
    write_plan(PlanSpec(rooms_per_side=3, furniture=False), p)
    return p


def test_the_key_changes_with_options_recover_and_program_version(
    plan: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    base = map_cache.cache_key([plan], SETTINGS)
    assert map_cache.cache_key([plan], {**SETTINGS, "recover": True}) != base
    assert map_cache.cache_key([plan], {**SETTINGS, "resolution_m": 0.05}) != base
    monkeypatch.setattr(map_cache, "_program_version", lambda: "999.0")
    assert map_cache.cache_key([plan], SETTINGS) != base


def test_an_entry_round_trips_and_is_private(plan: Path) -> None:
    smap = build_semantic_map([read_floorplan(plan)])
    key = map_cache.cache_key([plan], SETTINGS)
    path = map_cache.store_cached(key, smap)
    assert path is not None
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    assert stat.S_IMODE((path.parent / ".secret").stat().st_mode) == 0o600
    again = map_cache.load_cached(key)
    assert again is not None and [r.label for r in again.levels[0].rooms] == [
        r.label for r in smap.levels[0].rooms
    ]


def test_an_edited_entry_is_refused(plan: Path) -> None:
    smap = build_semantic_map([read_floorplan(plan)])
    key = map_cache.cache_key([plan], SETTINGS)
    path = map_cache.store_cached(key, smap)
    assert path is not None
    entry = json.loads(path.read_text(encoding="utf-8"))
    entry["map"] = entry["map"].replace('"R101"', '"Boiler room"')  # a renamed room
    path.write_text(json.dumps(entry), encoding="utf-8")
    assert map_cache.load_cached(key) is None


def test_an_entry_copied_under_another_key_is_refused(plan: Path) -> None:
    smap = build_semantic_map([read_floorplan(plan)])
    key = map_cache.cache_key([plan], SETTINGS)
    path = map_cache.store_cached(key, smap)
    assert path is not None
    other = map_cache.cache_key([plan], {**SETTINGS, "recover": True})
    (path.parent / f"{other}.json").write_bytes(path.read_bytes())
    assert map_cache.load_cached(other) is None


def test_the_command_rebuilds_when_the_entry_was_tampered_with(plan: Path, tmp_path: Path) -> None:
    out = tmp_path / "map.json"
    first = run_cli("map", "build", plan, "-o", out)
    assert first.code == 0 and "from the cache" not in first.stdout
    second = run_cli("map", "build", plan, "-o", out)
    assert "from the cache" in second.stdout
    for entry in (tmp_path / "cache").glob("*.json"):
        entry.write_text(entry.read_text(encoding="utf-8").replace("R101", "R999"), encoding="utf-8")
    third = run_cli("map", "build", plan, "-o", out)
    assert third.code == 0 and "from the cache" not in third.stdout
    info = json.loads(run_cli("map", "info", out, "--json").stdout)
    assert "R101" in {r["label"] for r in info["levels"][0]["rooms"]}
