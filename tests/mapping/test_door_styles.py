"""Doors in every curve type and as blocks, on the door layer and on a layer whose name says nothing.

Issue 18's failure class "doors as leaf lines and other curve types (ARC, ELLIPSE arcs, polyline
bulges, SPLINE, blocks)": each style drawn by tests/mapping/plangen.py, once on "A-DOOR" and once
moved to "Misc 7" (an unrecognised layer of a plan that names its walls).
"""

from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from tests.mapping.plangen import DOOR_STYLES, PlanSpec, write_plan


@pytest.mark.parametrize("layer", ["A-DOOR", "Misc 7"])
@pytest.mark.parametrize("style", DOOR_STYLES)
def test_every_door_style_is_found_on_any_layer(tmp_path: Path, style: str, layer: str) -> None:
    p = tmp_path / f"{style}.dxf"
    truth = write_plan(PlanSpec(rooms_per_side=4, door_style=style, furniture=False), p)
    if layer != "A-DOOR":
        doc = ezdxf.readfile(p)
        doc.layers.add(layer)
        for e in doc.modelspace():
            if e.dxf.layer == "A-DOOR":
                e.dxf.layer = layer
        doc.saveas(p)
    lvl = build_semantic_map([read_floorplan(p)]).levels[0]
    assert len(lvl.doors) == len(truth.rooms)
    assert sorted(len(r.door_ids) for r in lvl.rooms) == [1] * len(truth.rooms)
