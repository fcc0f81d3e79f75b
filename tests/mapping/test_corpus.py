"""Every plan in ../shared/data/dxf against what its render shows (docs/MAPS.md, docs/img/map_*.png).

Expectations are floors, not exact counts: a change that finds fewer rooms, labels or doors on
any plan, picks another unit, or takes a note for a room name fails here. The real sizes come
from the plans' sources (SOURCES.md); extents must lie within 15 % of them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from isana.errors import MapError
from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.labels import room_label
from isana.mapping.model import SemanticMap


@dataclass(frozen=True)
class Expect:
    unit: str
    size_m: tuple[float, float] | None  # the real building's width × depth, when known
    rooms: int  # at least this many rooms
    doors: int  # at least this many doors
    names: tuple[str, ...] = ()  # rooms that must come out, each its own region
    outside: int | None = None  # at most this many labels outside every region (label_outside)
    merged: int | None = None  # at most this many regions holding two labels (two_labels)
    unnamed: tuple[str, ...] = ()  # texts that must name no region (a duct's label, a note)
    max_m2: tuple[tuple[str, float], ...] = ()  # regions so named are at most this large (no corridor)


CORPUS: dict[str, Expect] = {
    # open-plan pavilion, no text: regions but no named rooms; a few of its swings are doors
    "barcelona_pavilion_plan.dxf": Expect("m", (52.0, 23.0), 0, 6),
    # long structured labels (房间编号：301 房间名称：…): numbers and names, no staff notes
    # 电梯厅 open onto 走廊 with no narrowing: cut along the opening between wall ends
    "daoshi_floor3.dxf": Expect(
        "mm",
        None,
        38,
        66,
        ("301 学生会办公室", "303,305 ERP实验室", "313 多功能室", "322 教工之家"),
        outside=1,
        merged=0,
    ),
    # POLYLINE outlines and dimensions only (no doors, no text): the unit from the dimensions
    "evilspirit_house_plan.dxf": Expect("m", None, 0, 0),
    "fortcollins_creatorhub_floorplan.dxf": Expect(
        "in",
        (30.0, 24.0),
        9,
        12,
        ("Wood Shop", "Metal Shop", "Sewing", "Laser Area", "3D Printers"),
        outside=0,
    ),
    # Limbo and Køkken share one open space: cut at the kitchen's mouth (split_region)
    "hal9k_hackerspace_aarhus_floorplan.dxf": Expect(
        "cm",
        (23.8, 8.0),
        12,
        9,
        ("Fællesrum", "Serverrum", "Kemilab", "Lager", "E-lab", "Limbo", "Køkken"),
        outside=0,
        merged=0,
    ),
    # rooms drawn on layers named for their numbers; no door symbols: doorways are wall gaps
    # (181: 29 false gaps dropped, where lines run on or butt into a wall, judged by eye)
    "mit_medialab_E15_floor3_ML_3.dxf": Expect(
        "cm", (95.0, 59.0), 50, 180, ("E15-344", "E14-348P", "E15-368"), outside=0, merged=0
    ),
    # reconstructed from a point cloud: few imprecise lines, door blocks
    "pointcloud2cad_floor_plan.dxf": Expect("mm", None, 0, 6),
    # header mm, drawn in m: all floors side by side, about 540 m across in all; its MTEXT
    # labels sit in 85-265 m wrapping columns; open-fronted toilet stalls cut along their mouths
    "proxymix_escaldes_school.dxf": Expect(
        "m",
        None,
        23,
        140,
        ("AULA", "CAPELLA", "CUINA", "MENJADOR", "PIS CONSERGE", "Q.E.G"),
        outside=1,
        merged=0,
        max_m2=(("W.C", 30.0),),  # a stall's label never names the corridor it opens onto
    ),
    # partitions on the door layer and on "Layer 1", column casings on the door layer
    # the "Riser" label is on a 0.4 m duct: a note, not a second name of G01-02
    "roomsize_office_ground_floor_lhs.dxf": Expect(
        "m", (35.0, 28.0), 3, 28, ("LIFT 4", "G03", "G01-02"), outside=0, merged=0, unnamed=("Riser",)
    ),
    # no door symbols at all (arcs are the curved facade): doorways are the gaps in its walls;
    # its lecture rooms' 1.8 m doorways are drawn 1.81 m apart
    "shanghaitech_SIST_F3_filtered.dxf": Expect("mm", (168.0, 93.0), 0, 140),
}
SLOW = {"daoshi_floor3.dxf", "proxymix_escaldes_school.dxf", "roomsize_office_ground_floor_lhs.dxf"}
REFUSED = {
    "shanghaitech_admin_A-A1-10-01.dxf": r"XREF.*A1-RI-BF\.dwg",
    "shanghaitech_teaching_A-A2-10-03.dxf": r"truncated",
}
_NOTE_FIELDS = re.compile(
    r"管理人员|使用人员|使用面积|建筑面积|房间属性|^[上下]$|mq\s*=|^H\s*=", re.IGNORECASE
)
_built: dict[str, tuple[SemanticMap, tuple[float, float]]] = {}


def _build(shared_data: Path, name: str) -> tuple[SemanticMap, tuple[float, float]]:
    if name not in _built:
        plan = read_floorplan(shared_data / "dxf" / name)
        smap = build_semantic_map([plan])
        assert plan.units == CORPUS[name].unit, plan.unit_reason
        b = plan.bounds_m
        assert b is not None
        _built[name] = (smap, (b[2] - b[0], b[3] - b[1]))
    return _built[name]


def _params() -> list[object]:
    return [pytest.param(n, marks=[pytest.mark.slow] if n in SLOW else []) for n in CORPUS]


def test_the_corpus_lists_every_plan(shared_data: Path) -> None:
    on_disk = {p.name for p in (shared_data / "dxf").glob("*.dxf")}
    assert on_disk <= set(CORPUS) | set(REFUSED), on_disk - set(CORPUS) - set(REFUSED)


@pytest.mark.parametrize("name", _params())
def test_each_plan_keeps_its_unit_size_rooms_labels_and_doors(shared_data: Path, name: str) -> None:
    want = CORPUS[name]
    smap, (w, h) = _build(shared_data, name)
    (lvl,) = smap.levels
    if want.size_m is not None:
        for got, real in zip(sorted((w, h)), sorted(want.size_m), strict=True):
            assert abs(got - real) <= 0.15 * real, (name, (w, h), want.size_m)
    else:
        assert 3.0 <= max(w, h) <= 2000.0
    assert len(lvl.rooms) >= want.rooms, [r.label for r in lvl.rooms]
    assert len(lvl.doors) >= want.doors
    merged = {i.message.split("'")[1] for i in smap.issues if i.code == "two_labels"}
    labels = [r.label for r in lvl.rooms]
    for room in want.names:
        assert labels.count(room) == 1 and room not in merged, (room, labels)
    codes = [i.code for i in smap.issues]
    named = {r.label for r in lvl.regions if r.label}
    shared = " ".join(i.message for i in smap.issues if i.code == "two_labels")
    for text in want.unnamed:
        assert text not in named and repr(text) not in shared, text
    for text, most in want.max_m2:
        assert all(r.area_m2 <= most for r in lvl.regions if r.label == text), text
    if want.outside is not None:
        assert codes.count("label_outside") <= want.outside, [i.message for i in smap.issues]
    if want.merged is not None:
        assert codes.count("two_labels") <= want.merged, [i.message for i in smap.issues]


@pytest.mark.parametrize("name", _params())
def test_no_note_is_taken_for_a_room_name(shared_data: Path, name: str) -> None:
    smap, _ = _build(shared_data, name)
    for r in smap.levels[0].regions:
        if r.label is None:
            continue
        assert not _NOTE_FIELDS.search(r.label), r.label
        assert room_label(r.label)[0] is not None, r.label


@pytest.mark.parametrize("name", list(REFUSED))
def test_plans_that_cannot_be_mapped_say_why(shared_data: Path, name: str) -> None:
    with pytest.raises(MapError, match=REFUSED[name]):
        read_floorplan(shared_data / "dxf" / name)
