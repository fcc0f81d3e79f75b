"""The shape of the code, pinned (issue 16): layers import one way, io/hmi never reach the CLI or
the app, no private name crosses a package, and modules, functions and classes stay small.

Everything is read with ``ast`` (imports inside functions count; ``if TYPE_CHECKING:`` imports
count too: a type-only import upward still couples the layers)."""

from __future__ import annotations

import ast
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("isana", "isana_tui")

#: layer of each module prefix (the longest prefix wins); a module may import its own layer or lower
LAYERS: dict[str, int] = {
    # 0: values and helpers every stage may use
    "isana": 0, "isana.types": 0, "isana.errors": 0, "isana.geometry": 0, "isana.resources": 0,
    "isana.jsonable": 0, "isana.records": 0, "isana.record_fields": 0,
    # 1: the stages and the edges they are built on
    "isana.mapping": 1, "isana.localization": 1, "isana.perception": 1, "isana.tracking": 1,
    "isana.planning": 1, "isana.guidance": 1, "isana.intent": 1, "isana.sim": 1, "isana.io": 1,
    "isana.hmi": 1, "isana.review": 1, "isana.review_plot": 1, "isana.state": 1,
    # 2: the pipeline; 3: the run loop; 4: the session builder
    "isana.pipeline": 2, "isana.runner": 3, "isana.session": 4,
    # 5: what users run
    "isana.commands": 5, "isana.cli": 5, "isana.__main__": 5, "isana_tui": 5,
}
#: modules whose layer is not their package's, and why
LAYER_OVERRIDES: dict[str, tuple[int, str]] = {
    "isana.sim.words_walk": (5, "a tool: walks a built session with the words-only follower"),
    "isana.resources.demo.make_demo": (5, "the demo building's build script: runs the CLI"),
}
#: functions allowed over the size limit, and why
FUNCTION_EXCEPTIONS: dict[str, str] = {
    "isana.planning._kernels._search": "numba kernel (@_jit): one loop the compiler keeps in registers",
    "isana.planning._kernels._jps": "numba kernel (@_jit): jump point search, one compiled loop",
}
MAX_MODULE_LINES, MAX_FUNCTION_LINES, MAX_CLASS_LINES = 500, 80, 300
#: private attributes of the standard library and of numpy that are public API despite the name
PUBLIC_UNDERSCORE = {"_replace", "_asdict", "_fields", "_make", "_exit", "_getframe", "_value_",
                     "_name_", "_missing_", "_current_frames", "_SubParsersAction"}


@dataclass(frozen=True)
class Module:
    name: str
    path: Path
    tree: ast.Module
    lines: int


@cache
def modules() -> tuple[Module, ...]:
    out = []
    for package in PACKAGES:
        for path in sorted((REPO / package).rglob("*.py")):
            rel = path.relative_to(REPO).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            text = path.read_text(encoding="utf-8")
            out.append(Module(".".join(parts), path, ast.parse(text, str(path)), len(text.splitlines())))
    return tuple(out)


def layer_of(name: str) -> int | None:
    if name in LAYER_OVERRIDES:
        return LAYER_OVERRIDES[name][0]
    best = None
    for prefix, layer in LAYERS.items():
        if (name == prefix or name.startswith(prefix + ".")) and (best is None or len(prefix) > len(best[0])):
            best = (prefix, layer)
    return best[1] if best else None


def imports(mod: Module) -> list[tuple[int, str, tuple[str, ...]]]:
    """(line, imported module, names) for every import in the module, nested ones included."""
    package = mod.name if mod.path.name == "__init__.py" else mod.name.rpartition(".")[0]
    found = []
    for node in ast.walk(mod.tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, ()) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((node.lineno, target, tuple(a.name for a in node.names)))
    return found


def ours(name: str) -> bool:
    return name.split(".", maxsplit=1)[0] in PACKAGES


def area(name: str) -> str:
    """The package a module belongs to for the privacy rule: ``isana.io``, ``isana_tui``, or
    ``isana`` for the top-level modules."""
    parts = name.split(".")
    if parts[0] == "isana_tui":
        return "isana_tui"
    if len(parts) >= 2 and (REPO / "isana" / parts[1]).is_dir():
        return f"isana.{parts[1]}"
    return "isana"


def layer_violations(mods: tuple[Module, ...]) -> list[str]:
    wrong = []
    for mod in mods:
        mine = layer_of(mod.name)
        for lineno, target, _names in imports(mod):
            theirs = layer_of(target) if ours(target) else None
            if mine is not None and theirs is not None and theirs > mine:
                wrong.append(f"{mod.path.name}:{lineno}: layer {mine} imports {target} (layer {theirs})")
    return wrong


def test_layers_import_one_way():
    assert layer_violations(modules()) == []


def edge_violations(mods: tuple[Module, ...]) -> list[str]:
    wrong = []
    for mod in mods:
        if not mod.name.startswith(("isana.io", "isana.hmi")):
            continue
        for lineno, target, _names in imports(mod):
            if target.startswith(("isana.cli", "isana.commands", "isana_tui")):
                wrong.append(f"{mod.path.name}:{lineno}: imports {target}")
    return wrong


def test_io_and_hmi_never_import_the_cli_or_the_app():
    assert edge_violations(modules()) == []


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def private_import_violations(mods: tuple[Module, ...]) -> list[str]:
    wrong = []
    for mod in mods:
        here = area(mod.name)
        for lineno, target, names in imports(mod):
            if not ours(target) or area(target) == here:
                continue
            hidden = [n for n in names if _private(n)]
            if any(_private(part) for part in target.split(".")) or hidden:
                wrong.append(f"{mod.path.name}:{lineno}: {target} {hidden or ''}")
    return wrong


def test_no_private_name_crosses_a_package():
    assert private_import_violations(modules()) == []


@cache
def private_names(where: str) -> frozenset[str]:
    """Private names a package defines: its functions, classes, and attributes it assigns."""
    names = set()
    for mod in modules():
        if area(mod.name) != where:
            continue
        for node in ast.walk(mod.tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(node.name)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                names.add(node.attr)
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                names.add(node.id)
    return frozenset(n for n in names if _private(n))


def test_no_private_attribute_of_another_package_is_used():
    """``obj._x`` where no module of this package defines ``_x``: another package's private
    attribute (the app reaching into the queue's ``_voice``) is that package's business."""
    wrong = []
    for mod in modules():
        mine = private_names(area(mod.name))
        for node in ast.walk(mod.tree):
            if (isinstance(node, ast.Attribute) and _private(node.attr)
                    and node.attr not in PUBLIC_UNDERSCORE and node.attr not in mine):
                wrong.append(f"{mod.path.relative_to(REPO)}:{node.lineno}: .{node.attr}")
    assert wrong == []


def _is_numba_kernel(node: ast.AST) -> bool:
    for dec in getattr(node, "decorator_list", []):
        target = dec.func if isinstance(dec, ast.Call) else dec
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in ("njit", "jit", "vectorize", "guvectorize", "stencil"):
            return True
    return False


def _sizes() -> list[str]:
    big = []
    for mod in modules():
        rel = mod.path.relative_to(REPO)
        if mod.lines > MAX_MODULE_LINES:
            big.append(f"{rel}: module of {mod.lines} lines (at most {MAX_MODULE_LINES})")
        for node in ast.walk(mod.tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                n = (node.end_lineno or node.lineno) - node.lineno + 1
                qual = f"{mod.name}.{node.name}"
                if isinstance(node, ast.ClassDef) and n > MAX_CLASS_LINES:
                    big.append(f"{rel}:{node.lineno}: class {node.name} of {n} lines "
                               f"(at most {MAX_CLASS_LINES})")
                elif (not isinstance(node, ast.ClassDef) and n > MAX_FUNCTION_LINES
                      and not _is_numba_kernel(node) and qual not in FUNCTION_EXCEPTIONS):
                    big.append(f"{rel}:{node.lineno}: function {node.name} of {n} lines "
                               f"(at most {MAX_FUNCTION_LINES})")
    return big


def test_modules_functions_and_classes_are_small():
    assert _sizes() == []


@pytest.mark.parametrize(("source", "rule"), [
    ("from isana.commands._common import dump_json\n", "private"),
    ("def f():\n    from isana_tui.app import IsanaApp\n", "edge"),
    ("def f():\n    from isana.session import build_session\n", "layer"),
    ("if True:\n    import isana.runner\n", "layer"),
])
def test_the_rules_catch_an_io_module_that_breaks_them(tmp_path, source, rule):
    mod = Module("isana.io.fake", tmp_path / "fake.py", ast.parse(source), 2)
    check = {"private": private_import_violations, "edge": edge_violations,
             "layer": layer_violations}[rule]
    assert check((mod,)), source
