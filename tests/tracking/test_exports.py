"""Every tracking module exports a sorted ``__all__`` of names it defines."""

from __future__ import annotations

import importlib

import pytest

MODULES = ["kalman", "tracker", "prediction", "detections", "evaluation"]


@pytest.mark.parametrize("name", MODULES)
def test_all_is_sorted_and_every_name_exists(name: str) -> None:
    module = importlib.import_module(f"isana.tracking.{name}")
    assert module.__all__ == sorted(module.__all__)
    for public in module.__all__:
        assert hasattr(module, public), public


def test_the_track_command_module_imports_only_the_standard_library_at_top_level() -> None:
    import subprocess
    import sys

    code = "import sys, isana.commands.track; print('numpy' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
