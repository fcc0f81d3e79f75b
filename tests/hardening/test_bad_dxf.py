"""Bad floor plans for ``isana map build``: each gets exit 2 and one line naming the file."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import ezdxf
import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK


def _plan(tmp_path: Path, draw: Callable[[object], object], units: int = 6) -> Path:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = units
    draw(doc.modelspace())
    p = tmp_path / "plan.dxf"
    doc.saveas(p)
    return p


def _bytes(data: bytes) -> Callable[[Path, Path], Path]:
    def make(tmp_path: Path, demo_dxf: Path) -> Path:
        p = tmp_path / "plan.dxf"
        p.write_bytes(data)
        return p
    return make


def _truncated(tmp_path: Path, demo_dxf: Path) -> Path:
    p = tmp_path / "plan.dxf"
    p.write_bytes(demo_dxf.read_bytes()[:6000])
    return p


def _cut_in_entities(tmp_path: Path, demo_dxf: Path) -> Path:
    p = tmp_path / "plan.dxf"
    data = demo_dxf.read_bytes()
    p.write_bytes(data[: int(len(data) * 0.7)])
    return p


def _utf16(tmp_path: Path, demo_dxf: Path) -> Path:
    p = tmp_path / "plan.dxf"
    p.write_bytes(demo_dxf.read_text(encoding="utf-8").encode("utf-16"))
    return p


def _a_png(tmp_path: Path, demo_dxf: Path) -> Path:
    p = tmp_path / "plan.dxf"
    p.write_bytes((demo_dxf.parent / "building.png").read_bytes())
    return p


def _empty_drawing(tmp_path: Path, demo_dxf: Path) -> Path:
    return _plan(tmp_path, lambda msp: None)


def _kilometres_wide(tmp_path: Path, demo_dxf: Path) -> Path:
    # a plan drawn in millimetres but declared metres: 50 km across
    return _plan(tmp_path, lambda msp: msp.add_lwpolyline(  # type: ignore[attr-defined]
        [(0, 0), (50000, 0), (50000, 50000), (0, 50000)], close=True, dxfattribs={"layer": "A-WALL"}))


def _astronomical(tmp_path: Path, demo_dxf: Path) -> Path:
    def draw(msp: object) -> None:
        msp.add_line((0, 0), (1e20, 0), dxfattribs={"layer": "A-WALL"})  # type: ignore[attr-defined]
        msp.add_line((0, 0), (0, 5), dxfattribs={"layer": "A-WALL"})  # type: ignore[attr-defined]
    return _plan(tmp_path, draw)


CASES = {
    "empty file": (_bytes(b""), "is empty; expected a DXF"),
    "binary junk": (_bytes(JUNK), "not a DXF file"),
    "plain text": (_bytes(b"hello, this is not a drawing\n"), "not a DXF file"),
    "a PNG renamed .dxf": (_a_png, "not a DXF file"),
    "cut off in the header": (_truncated, "no geometry|truncated|damaged"),
    "cut off in the entities": (_cut_in_entities, "truncated|damaged|cut off|ENDSEC|EOF|no geometry"),
    "UTF-16 export": (_utf16, "not a DXF file|UTF"),
    "drawing with nothing in it": (_empty_drawing, "no geometry"),
    "a wall 1e20 m long": (_astronomical, "too large"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_floor_plan_is_refused_in_one_line(case: str, tmp_path: Path, demo_dxf: Path) -> None:
    make, match = CASES[case]
    plan = make(tmp_path, demo_dxf)
    out = tmp_path / "map.json"
    line = assert_bad_input(run_cli("map", "build", plan, "-o", out), plan.name)
    import re

    assert re.search(match, line, re.IGNORECASE), line
    assert not out.exists(), "a refused build must not leave a map file behind"


def test_millimetres_declared_as_metres_are_read_as_millimetres(tmp_path: Path, demo_dxf: Path) -> None:
    """Issue 18: the geometry wins over a header it contradicts (50 km in metres is no building,
    50 m in millimetres is), and the unit line says so; the refusal for a plan too large in every
    unit stays (``a wall 1e20 m long``; ``--units m`` on a millimetre plan)."""
    plan = _kilometres_wide(tmp_path, demo_dxf)
    proc = run_cli("map", "build", plan, "-o", tmp_path / "map.json")
    assert proc.code == 0, proc.stderr
    assert "unit mm" in proc.stderr and "$INSUNITS says m" in proc.stderr, proc.stderr
    assert (tmp_path / "map.json").exists()


FLAGS = {
    "--units furlong": (["--units", "furlong"], "invalid choice"),
    "--resolution-m 0": (["--resolution-m", "0"], "--resolution-m"),
    "--resolution-m nan": (["--resolution-m", "nan"], "--resolution-m"),
    "--resolution-m 1e-4 (millions of cells)": (["--resolution-m", "0.0001"], "--resolution-m"),
    "--door-min -1": (["--door-min", "-1"], "--door-min"),
    "--levels text": (["--levels", "a"], "--levels"),
    "--levels too many": (["--levels", "1,2"], "--levels"),
    "--layers without =": (["--layers", "wall"], "--layers"),
    "--units m on a millimetre plan": (["--units", "m"], "too large.*--units"),
}


@pytest.mark.parametrize("case", FLAGS, ids=list(FLAGS))
def test_a_bad_build_flag_is_refused_in_one_line(case: str, tmp_path: Path, demo_dxf: Path) -> None:
    extra, match = FLAGS[case]
    assert_bad_input(run_cli("map", "build", demo_dxf, *extra, "-o", tmp_path / "m.json"), match=match)


def test_a_missing_plan_is_named(tmp_path: Path) -> None:
    assert_bad_input(run_cli("map", "build", tmp_path / "nope.dxf", "-o", tmp_path / "m.json"), "nope.dxf")
