"""The localization package's public names match ``__all__``, sorted, and stay pure."""

from __future__ import annotations

import subprocess
import sys

import isana.localization as loc
from isana.localization import align, place, trajectory


def isort_key(name: str) -> tuple[int, str]:
    """Constants, then classes, then functions (the order of isana.types.__all__)."""
    return (0 if name.isupper() else 1 if name[0].isupper() else 2, name)


def test_all_is_sorted_and_names_only_real_public_members():
    for module in (loc, align, place, trajectory):
        assert list(module.__all__) == sorted(module.__all__, key=isort_key), module.__name__
        for name in module.__all__:
            assert hasattr(module, name), f"{module.__name__}.{name}"


def test_the_package_reexports_every_public_name_of_its_modules_that_callers_use():
    for name in ("Alignment", "align_points", "PlaceTracker", "PlaceSettings", "evaluate_ape"):
        assert name in loc.__all__


def test_localization_never_imports_io_hmi_or_textual():
    code = ("import sys, isana.localization; "
            "bad = [m for m in sys.modules if m.startswith(('isana.io', 'isana.hmi', 'textual'))]; "
            "print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
