"""The public names of the sources, the simulator and the bag module."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest


@pytest.mark.parametrize(
    "module_name",
    [
        "isana.io.sources",
        "isana.io.bags",
        "isana.sim",
        "isana.io.sources.datasets",
        "isana.io.sources.ros2",
        "isana.io.sources.realsense",
        "isana.io.sources.live",
        "isana.io.sources.bridge",
        "isana.io.sources.sync",
        "isana.sim.scene",
    ],
)
def test_all_is_sorted_and_every_name_exists(module_name: str) -> None:
    module = importlib.import_module(module_name)
    names = module.__all__
    # isort style, as isana.types: CONSTANTS, then Classes, then functions, each alphabetical
    assert names == sorted(names, key=lambda n: (0 if n.isupper() else 1 if n[0].isupper() else 2, n))
    for name in names:
        assert getattr(module, name) is not None


def test_importing_the_sources_does_not_import_rosbags() -> None:
    code = "import sys, isana.io.sources, isana.sim; print('rosbags' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
