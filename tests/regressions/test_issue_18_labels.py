"""Issue 18: room numbers and names from long structured texts, notes never taken as names,
a label two rooms share reported, and CJK labels drawn by ``map render``."""

from __future__ import annotations

import warnings
from pathlib import Path

import ezdxf
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.labels import room_label
from tests.mapping.plangen import PlanSpec, write_plan

# what the generated plan's labels become, and the notes put next to them in the same rooms
RELABEL = {
    "R101": "房间编号：101 房间名称：学生会办公室 房间属性：业务用房 使用面积：19.5㎡ 使用人员：",
    "R102": "Room: 102 Office",
    "R103": "名称：楼梯间 使用面积：19.5㎡",
    "R104": "Raum-Nr.: 104 Bezeichnung: Küche",
    "R201": "Lab",
    "R202": "Lab",
}
NOTES = ["mq=28.51", "H=3.61", "管理人员：王旭辉", "上", "下", "M1021", "(经济管理学院)", "60 m2"]


def _labelled_plan(tmp_path: Path) -> Path:
    p = tmp_path / "labels.dxf"
    write_plan(PlanSpec(rooms_per_side=4, furniture=False), p)
    doc = ezdxf.readfile(p)
    msp = doc.modelspace()
    for t in list(msp.query("TEXT")):
        old = t.dxf.text
        if old in RELABEL:
            t.dxf.text = RELABEL[old]
        if old.startswith("R1"):
            pos = t.get_placement()[1]
            x, y = pos.x, pos.y
            for k, note in enumerate(NOTES):  # notes spread around the label, inside the room
                msp.add_text(note, height=0.2, dxfattribs={"layer": t.dxf.layer}).set_placement(
                    (x - 1.4 + 0.4 * (k % 8), y - 1.2 - 0.3 * (k % 2))
                )
    doc.saveas(p)
    return p


@pytest.mark.parametrize(
    ("text", "label"),
    [
        (
            "房间编号：301 房间名称：学生会办公室 房间属性：业务用房 使用面积：61.42㎡ 建筑面积：66.3㎡",
            "301 学生会办公室",
        ),
        ("房间编号：302,304 房间名称：大学生创新创业实验室", "302,304 大学生创新创业实验室"),
        ("Room: 301 Office", "301 Office"),
        ("Room No. 12 Name: Kitchen", "12 Kitchen"),
        ("名称：楼梯间 使用面积：28.26㎡", "楼梯间"),
        ("Fællesrum", "Fællesrum"),
        ("G01-02", "G01-02"),
        ("301", "301"),
    ],
)
def test_numbers_and_names_come_out_of_structured_texts(text: str, label: str) -> None:
    assert room_label(text)[0] == label


@pytest.mark.parametrize(
    "note",
    [
        "mq=28.51",
        "H=3.61",
        "h = 2.70 m",
        "±0.000",
        "管理人员：刘富",
        "上",
        "下",
        "↑",
        "M1021",
        "FM甲1221",
        "D-03",
        "（经济管理学院）",
        "60 m2",
        "A=12.5 m²",
        "Tel: 1234",
        "Note: wet floor",
        "新区综合教学楼B三层平面图 建筑面积：2995.31㎡",
        "TOP FLOOR",
        "SCHOOL YARD FLOOR",
    ],
)
def test_notes_are_never_room_names(note: str) -> None:
    label, why = room_label(note)
    assert label is None, (note, why)


def test_a_plan_of_long_labels_and_notes_gets_numbers_and_names_only(tmp_path: Path) -> None:
    lvl = build_semantic_map([read_floorplan(_labelled_plan(tmp_path))]).levels[0]
    labels = sorted(r.label or "" for r in lvl.rooms)
    assert "101 学生会办公室" in labels and "102 Office" in labels and "楼梯间" in labels
    assert "104 Küche" in labels
    for r in lvl.regions:
        assert r.label is None or not any(note in r.label for note in NOTES), r.label
    assert len(lvl.rooms) == 8  # every room once, none split or named by a note


def test_a_label_two_rooms_share_is_reported(tmp_path: Path) -> None:
    smap = build_semantic_map([read_floorplan(_labelled_plan(tmp_path))])
    shared = [i for i in smap.issues if i.code == "shared_label"]
    assert len(shared) == 1 and "'Lab'" in shared[0].message and "2 regions" in shared[0].message


def test_render_draws_cjk_labels_with_an_installed_font(tmp_path: Path) -> None:
    from isana.mapping.render import font_families, render_map_png

    fams = font_families()
    if not any(f in fams for f in ("WenQuanYi Zen Hei", "Noto Sans CJK SC", "Noto Sans CJK JP")):
        pytest.skip("no CJK font installed (scripts/setup.sh installs fonts-wqy-zenhei)")
    from matplotlib import font_manager
    from matplotlib.ft2font import FT2Font

    def has_glyphs(family: str, text: str) -> bool:
        path = font_manager.findfont(font_manager.FontProperties(family=family), fallback_to_default=False)
        font = FT2Font(path)
        return all(font.get_char_index(ord(ch)) for ch in text)

    assert any(has_glyphs(f, "学生会办公室楼梯间") for f in fams)
    smap = build_semantic_map([read_floorplan(_labelled_plan(tmp_path))])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        png = render_map_png(smap)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
