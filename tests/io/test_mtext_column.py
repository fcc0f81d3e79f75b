"""An MTEXT's wrapping column (``width``) is not its text: the label sits where its words are.

Real plans (the Escaldes school) give room names a column of 85 m or more; centring the label on
that column put it tens of metres off, outside every room.
"""

from __future__ import annotations

from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan


@pytest.mark.parametrize(("attachment", "cx"), [(1, 10.45), (2, 10.0), (3, 9.55), (7, 10.45)])
def test_an_mtext_in_a_wide_column_sits_at_its_words(tmp_path: Path, attachment: int, cx: float) -> None:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True)
    msp.add_mtext(
        "AULA",
        dxfattribs={"insert": (10, 5), "char_height": 0.375, "width": 85.0, "attachment_point": attachment},
    )
    p = tmp_path / "mtext.dxf"
    doc.saveas(p)
    (t,) = read_floorplan(p).texts
    assert t.text == "AULA"
    assert t.x_m == pytest.approx(cx, abs=0.05)  # 4 characters of 0.6 × 0.375 m: 0.9 m of text
    assert abs(t.y_m - 5.0) < 0.5
