"""The demo building, loaded once for the stage tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def demo_map(repo_root):
    from isana.io.mapfile import load_map

    return load_map(repo_root / "maps" / "demo" / "building.json")
