"""Public names of the map modules: a sorted ``__all__`` naming things that exist."""

from __future__ import annotations

import importlib
import re

import pytest

MODULES = [
    "isana.io.dxf_batch",
    "isana.io.dxf_load",
    "isana.io.dxf_reader",
    "isana.io.dxf_shapes",
    "isana.io.dxf_units",
    "isana.io.floorplan",
    "isana.io.map_cache",
    "isana.io.mapfile",
    "isana.mapping.align_floors",
    "isana.mapping.build",
    "isana.mapping.classify",
    "isana.mapping.connectors",
    "isana.mapping.door_shapes",
    "isana.mapping.editor",
    "isana.mapping.floor_match",
    "isana.mapping.labels",
    "isana.mapping.layers",
    "isana.mapping.level",
    "isana.mapping.model",
    "isana.mapping.openings",
    "isana.mapping.outline",
    "isana.mapping.places",
    "isana.mapping.plan",
    "isana.mapping.raster",
    "isana.mapping.regions",
    "isana.mapping.render",
    "isana.mapping.split",
    "isana.mapping.topology",
    "isana.mapping.wall_shapes",
    "isana.mapping.where",
]


@pytest.mark.parametrize("name", MODULES)
def test_all_is_sorted_and_every_name_exists(name: str) -> None:
    module = importlib.import_module(name)
    assert module.__all__ == sorted(module.__all__)
    for public in module.__all__:
        assert hasattr(module, public), public


def test_only_the_floorplan_reader_imports_ezdxf(repo_root) -> None:  # type: ignore[no-untyped-def]
    """The DXF reader (isana/io/floorplan.py and its isana/io/dxf_*.py parts) is the only importer;
    the demo building's generator script (a resource, not the engine) writes DXF with it too."""
    allowed = re.compile(r"^isana/io/(floorplan|dxf_[a-z_]+)\.py$|^isana/resources/demo/make_demo\.py$")
    for path in sorted((repo_root / "isana").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if "import ezdxf" in text or "from ezdxf" in text:
            assert allowed.match(path.relative_to(repo_root).as_posix()), path


def test_the_map_engine_touches_no_io_package(repo_root) -> None:  # type: ignore[no-untyped-def]
    pattern = re.compile(r"^\s*(from|import)\s+(isana\.io|isana\.hmi|textual)\b", re.MULTILINE)
    for path in sorted((repo_root / "isana" / "mapping").glob("*.py")):
        assert not pattern.search(path.read_text(encoding="utf-8")), path
