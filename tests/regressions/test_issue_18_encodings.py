"""Issue 18: names stored in another code page than the file declares survive into the map file
(they crashed the map writer with "surrogates not allowed")."""

from __future__ import annotations

import json
from pathlib import Path

from isana.io.floorplan import read_floorplan
from tests.hardening._cli import run_cli
from tests.mapping.plangen import PlanSpec, write_plan


def _cp1252_names_in_a_utf8_file(tmp_path: Path) -> Path:
    p = tmp_path / "german.dxf"
    write_plan(PlanSpec(scheme="german"), p)  # layers Wände, Türen, Raumname, Möbel
    data = p.read_bytes()
    for name in ("Wände", "Türen", "Möbel"):
        data = data.replace(name.encode(), name.encode("cp1252"))  # bytes invalid in UTF-8
    data = data.replace(b"R101", "Küche".encode("cp1252"))
    p.write_bytes(data)
    return p


def test_names_in_another_code_page_are_decoded_again(tmp_path: Path) -> None:
    plan = read_floorplan(_cp1252_names_in_a_utf8_file(tmp_path))
    assert {"Wände", "Türen"} <= set(plan.layers)
    assert "Küche" in [t.text for t in plan.texts]
    for name in plan.layers:
        name.encode("utf-8")  # no surrogate left


def test_the_map_file_is_written_and_keeps_the_names(tmp_path: Path) -> None:
    dxf = _cp1252_names_in_a_utf8_file(tmp_path)
    out = tmp_path / "map.json"
    res = run_cli("map", "build", dxf, "-o", out, "--no-cache")
    assert res.code == 0, res.stderr
    info = json.loads(run_cli("map", "info", out, "--json").stdout)
    labels = {r["label"] for lv in info["levels"] for r in lv["rooms"]}
    assert "Küche" in labels
    assert "Wände" in out.read_text(encoding="utf-8")
