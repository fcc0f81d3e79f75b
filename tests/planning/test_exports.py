"""Public names: each module's ``__all__`` is sorted and lists exactly its public definitions."""

from __future__ import annotations

import importlib
import inspect

import pytest

MODULES = ["isana.planning", "isana.planning.astar", "isana.planning.grid", "isana.planning.prune",
           "isana.planning.planner", "isana.planning.replan", "isana.planning.movingai",
           "isana.planning.floors"]


@pytest.mark.parametrize("name", MODULES)
def test_all_is_sorted_and_complete(name):
    module = importlib.import_module(name)
    exported = list(module.__all__)
    assert exported == sorted(exported, key=lambda s: (not s.isupper(), s))
    for item in exported:
        assert hasattr(module, item), f"{name}.__all__ names missing {item}"
    if name == "isana.planning":
        return
    defined = {n for n, v in vars(module).items()
               if not n.startswith("_") and (inspect.isclass(v) or inspect.isfunction(v))
               and getattr(v, "__module__", None) == name}
    assert defined <= set(exported), f"{name}: public but not exported: {sorted(defined - set(exported))}"
