"""Bad map files for every command that reads one: exit 2 and one line naming the file."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK


def _edit(change: Callable[[dict[str, Any]], object]) -> Callable[[dict[str, Any]], str]:
    def make(demo: dict[str, Any]) -> str:
        doc = json.loads(json.dumps(demo))
        change(doc)
        return json.dumps(doc)
    return make


def _level(key: str, value: object) -> Callable[[dict[str, Any]], str]:
    return _edit(lambda d: d["levels"][0].__setitem__(key, value))


def _grid_bomb(demo: dict[str, Any]) -> str:
    """A level claiming 7,000 × 7,000 cells whose grids are a few KB of zlib'd zeros (issue 22:
    a 779 KB map JSON allocated 3.4 GB); refused before anything is inflated."""
    import base64
    import zlib

    doc = json.loads(json.dumps(demo))
    lv = doc["levels"][0]
    lv["shape"] = [7000, 7000]
    zeros = base64.b64encode(zlib.compress(bytes(4 * 7000 * 7000), 9)).decode()
    for g in lv["grids"].values():
        g["data"] = zeros
    return json.dumps(doc)


def _many_levels(demo: dict[str, Any]) -> str:
    doc = json.loads(json.dumps(demo))
    lv = doc["levels"][0]
    lv["shape"] = [7000, 7000]
    doc["levels"] = [dict(lv, level=i) for i in range(1, 5)]
    return json.dumps(doc)


CASES: dict[str, tuple[Callable[[dict[str, Any]], str | bytes], str]] = {
    "grid bomb (a 49 M cell level of zeros)": (_grid_bomb, "grid|cells"),
    "levels claiming 196 M cells together": (_many_levels, "cells"),
    "resolution 1e9 m": (_level("resolution_m", 1e9), "resolution"),
    "resolution 1 mm": (_level("resolution_m", 0.001), "resolution"),
    "empty file": (lambda d: "", "not a map file"),
    "binary junk": (lambda d: JUNK, "not a map file"),
    "UTF-16": (lambda d: json.dumps(d).encode("utf-16"), "not UTF-8"),
    "truncated": (lambda d: json.dumps(d)[:2000], "(not valid|invalid) JSON"),
    "a JSON list": (lambda d: "[]", "not an ISANA map"),
    "a scene file instead": (lambda d: '{"schema": 1, "obstacles": []}', "not an ISANA map"),
    "a newer version": (_edit(lambda d: d.__setitem__("version", 2)), "version 2"),
    "no levels": (_edit(lambda d: d.pop("levels")), "no levels"),
    "levels is text": (_edit(lambda d: d.__setitem__("levels", "abc")), "levels"),
    "grid shape of 10^10 cells": (_level("shape", [100000, 100000]), "grid|shape|size|cells"),
    "grid shape is text": (_level("shape", "ab"), "malformed|shape"),
    "resolution NaN": (lambda d: json.dumps(d).replace('"resolution_m": 0.1', '"resolution_m": NaN', 1),
                       "non-finite|resolution"),
    "resolution zero": (_level("resolution_m", 0), "resolution"),
    "origin infinite": (_level("origin_x_m", float("inf")), "non-finite|origin"),
    "grid data damaged": (_edit(lambda d: d["levels"][0]["grids"]["walls"].__setitem__("data", "!!!")),
                          "walls"),
    "shape does not match the grids": (
        _edit(lambda d: d["levels"][0].__setitem__("shape", [d["levels"][0]["shape"][0] + 7,
                                                             d["levels"][0]["shape"][1]])),
        "grids|shape|size"),
    "poi position is text": (_edit(lambda d: d["pois"][0].__setitem__("x_m", "here")), "malformed"),
    "poi position NaN": (_edit(lambda d: d["pois"][0].__setitem__("x_m", "nan")), "non-finite"),
    "connector levels not a list": (_edit(lambda d: d["connectors"][0].__setitem__("levels", 5)),
                                    "malformed"),
    "connector of unknown kind": (_edit(lambda d: d["connectors"][0].__setitem__("kind", "slide")),
                                  "unknown kind"),
    "regions is an object": (_level("regions", {"a": 1}), "malformed"),
    "region centroid too short": (
        _edit(lambda d: d["levels"][0]["regions"][0].__setitem__("centroid", [1])), "malformed"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_map_info_refuses_a_bad_map_in_one_line(case: str, tmp_path: Path, demo_map: Path) -> None:
    make, match = CASES[case]
    data = make(json.loads(demo_map.read_text(encoding="utf-8")))
    bad = tmp_path / "bad_map.json"
    if isinstance(data, bytes):
        bad.write_bytes(data)
    else:
        bad.write_text(data, encoding="utf-8")
    assert_bad_input(run_cli("map", "info", bad, "--json"), bad.name, match=f"(?i){match}")


#: the same damage seen by the other readers of map files
READERS = {
    "plan": lambda m, d: ("plan", m, "--from", "Lobby", "--to", "601", "--json"),
    "map render": lambda m, d: ("map", "render", m, "-o", d / "out.png"),
    "map poi add": lambda m, d: ("map", "poi", "add", m, "--name", "Bench", "--at", "1,1"),
    "sim": lambda m, d: ("sim", "--map", m, "--from", "Lobby", "--to", "601", "--headless",
                         "--log", d / "log.jsonl"),
    "asr --map": lambda m, d: ("asr", d / "x.wav", "--map", m, "--json"),
    "tui --plain": lambda m, d: ("tui", "--map", m, "--plain", "--no-speech"),
}


@pytest.mark.parametrize("reader", READERS, ids=list(READERS))
@pytest.mark.parametrize("case", ["truncated", "grid data damaged", "connector of unknown kind"])
def test_every_reader_of_map_files_refuses_a_bad_map_in_one_line(
        reader: str, case: str, tmp_path: Path, demo_map: Path, good_wav: Path) -> None:
    make, match = CASES[case]
    bad = tmp_path / "bad_map.json"
    bad.write_text(str(make(json.loads(demo_map.read_text(encoding="utf-8")))), encoding="utf-8")
    before = bad.read_bytes()
    (tmp_path / "x.wav").write_bytes(good_wav.read_bytes())
    assert_bad_input(run_cli(*READERS[reader](bad, tmp_path)), bad.name, match=f"(?i){match}")
    assert bad.read_bytes() == before, "a refused map must be left as it was"
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize(("args", "match"), [
    (("--from", "Narnia", "--to", "601"), "Narnia"),
    (("--from", "nan,nan", "--to", "601"), "finite|nan"),
    (("--from", "1e308,1e308", "--to", "601"), "unknown place|outside"),
    (("--from", "1000,1000", "--to", "601"), "outside the map"),
    (("--from", "Lobby", "--to", "1,2,99"), "level 99|99"),
    (("--from", "Lobby", "--to", ""), "place|empty|--to"),
])
def test_plan_refuses_places_it_cannot_find_in_one_line(
        args: tuple[str, ...], match: str, demo_map: Path) -> None:
    assert_bad_input(run_cli("plan", demo_map, *args, "--json"), match=f"(?i){match}")
