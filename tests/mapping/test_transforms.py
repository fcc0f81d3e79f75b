"""Metamorphic tests: a real plan redrawn the way other people's CAD differs builds the same map.

Each shared plan (the corpus of test_corpus.py) is changed with ezdxf (tests/mapping/
dxf_transforms.py: turned 37° and moved 1e6 units off the origin, drawn ×1000 or ×0.01 with the
old header unit or none, mirrored, layers renamed L001…, blocks exploded or the whole plan one
block, TEXT as MTEXT and back) and built again. The map must be the same up to the change: unit
and extent within 1 %, the rooms and their labels, doors within a small tolerance, the same
``two_labels`` / ``label_outside`` / ``split_region`` counts, and ``map where`` at every room's
label point (mapped through the change) answering the same room. With meaningless layer names
rooms and doors may degrade; it must not crash, walls must stay walls, and the loss is bounded.
The default run keeps one small plan × the cheap changes; the cross product is ``slow``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from isana.io.floorplan import read_floorplan
from isana.mapping.build import build_semantic_map
from isana.mapping.model import SemanticMap
from isana.mapping.where import locate
from tests.mapping.dxf_transforms import CHANGES, Change, apply_change, redrawn_in
from tests.mapping.test_corpus import CORPUS

_CODES = ("two_labels", "label_outside", "split_region")


@dataclass(frozen=True)
class Summary:
    unit_to_m: float
    bounds: tuple[float, float, float, float]
    rooms: int
    labels: Counter[str]
    doors: int
    issues: dict[str, int]
    probes: tuple[tuple[str, float, float], ...]  # (label, x_m, y_m) of each room's label point
    walls: int  # wall cells


def summarize(path: Path) -> tuple[Summary, SemanticMap, object]:
    plan = read_floorplan(path)
    smap = build_semantic_map([plan])
    (lvl,) = smap.levels
    b = plan.bounds_m
    assert b is not None
    rooms = [r for r in lvl.rooms if r.label]
    probes = tuple(  # label points that the plan's own map answers with their room
        (r.label, r.label_x_m, r.label_y_m)
        for r in rooms
        if r.label
        and r.label_x_m is not None
        and r.label_y_m is not None
        and locate(smap, r.label_x_m, r.label_y_m, drawing=True).label == r.label
    )
    codes = Counter(i.code for i in smap.issues)
    s = Summary(
        plan.metres_per_unit,
        b,
        len(lvl.rooms),
        Counter(r.label for r in rooms if r.label),
        len(lvl.doors),
        {c: codes.get(c, 0) for c in _CODES},
        probes,  # type: ignore[arg-type]
        int(np.count_nonzero(lvl.walls)),
    )
    return s, smap, plan


def _map_xy(change: Change, s_old: float, s_new: float, xy: np.ndarray) -> np.ndarray:
    """Points of the old plan (metres) where the changed plan draws them (metres)."""
    if change.matrix is None:
        return xy
    units = xy / s_old
    pts = np.column_stack([units, np.zeros(len(units)), np.ones(len(units))])
    m = np.array([list(r) for r in change.matrix.rows()], dtype=np.float64)  # ezdxf: row vectors, p' = p · M
    out = pts @ m
    return out[:, :2] * s_new


def differences(
    old: Summary, old_plan: object, new: Summary, new_smap: SemanticMap, change: Change
) -> list[str]:
    """What differs between the map of a plan and of its changed copy, beyond the change."""
    out: list[str] = []
    scale = 1.0
    if change.matrix is not None:
        m = np.array([list(r) for r in change.matrix.rows()], dtype=np.float64)
        scale = float(np.sqrt(abs(np.linalg.det(m[:2, :2]))))
    want = old.unit_to_m / scale
    if abs(new.unit_to_m - want) > 0.01 * want:
        out.append(f"unit {new.unit_to_m:g} m, want {want:g} m")
    pts = np.vstack(
        [np.asarray(p.points_m)[:, :2] for p in old_plan.shapes if len(p.points_m)]  # type: ignore[attr-defined]
        + [np.array([[t.x_m, t.y_m] for t in old_plan.texts] or np.zeros((0, 2)))]  # type: ignore[attr-defined]
    )
    moved = _map_xy(change, old.unit_to_m, new.unit_to_m, pts)
    lo, hi = moved.min(axis=0), moved.max(axis=0)
    w_new, h_new = new.bounds[2] - new.bounds[0], new.bounds[3] - new.bounds[1]
    for got, want_m in ((w_new, hi[0] - lo[0]), (h_new, hi[1] - lo[1])):
        if abs(got - want_m) > 0.01 * max(want_m, 1.0):
            out.append(f"extent {w_new:.2f} x {h_new:.2f} m, want {hi[0] - lo[0]:.2f} x {hi[1] - lo[1]:.2f}")
            break
    if new.rooms != old.rooms:
        out.append(f"rooms {old.rooms} -> {new.rooms}")
    if new.labels != old.labels:
        lost, got = old.labels - new.labels, new.labels - old.labels
        out.append(f"labels lost {sorted(lost.elements())[:6]} gained {sorted(got.elements())[:6]}")
    if abs(new.doors - old.doors) > max(2, round(0.03 * old.doors)):
        out.append(f"doors {old.doors} -> {new.doors}")
    for code in _CODES:
        if new.issues[code] != old.issues[code]:
            out.append(f"{code} {old.issues[code]} -> {new.issues[code]}")
    if old.probes:
        xy = _map_xy(change, old.unit_to_m, new.unit_to_m, np.array([p[1:] for p in old.probes]))
        wrong = []
        for (label, _, _), (x, y) in zip(old.probes, xy, strict=True):
            w = locate(new_smap, float(x), float(y), drawing=True)
            if w.label != label:
                wrong.append(f"{label}->{w.label or w.kind}")
        if wrong:
            out.append(f"where: {len(wrong)} of {len(old.probes)} label points answer otherwise {wrong[:5]}")
    return out


# ------------------------------------------------------------------------------------------
# the tests

_CHEAP = ("shift1e7", "turn37_shift1e6", "mirror_x", "turn37_mirrored", "blocks_exploded", "one_block",
          "text_as_mtext", "mtext_as_text")  # fmt: skip
_DEFAULT_PLAN = "hal9k_hackerspace_aarhus_floorplan.dxf"
_OTHER_UNITS = ("mm", "m", "in")
_base: dict[str, tuple[Summary, SemanticMap, object]] = {}

#: (plan, change) whose map still differs, with why (docs/MAPS.md, "Checked under transforms");
#: strict: a fix that makes one agree must take it off this list
_TURN_RASTER = "a wall at 37° falls on other grid cells: gaps and narrowings change (docs/MAPS.md)"
KNOWN: dict[tuple[str, str], str] = {
    ("daoshi_floor3.dxf", "turn37_shift1e6"): _TURN_RASTER + ": doors 69 -> 75, split_region 3 -> 7",
    ("daoshi_floor3.dxf", "turn37_mirrored"): _TURN_RASTER + ": split_region 3 -> 5",
    ("mit_medialab_E15_floor3_ML_3.dxf", "turn37_shift1e6"): _TURN_RASTER + ": wall-gap doors 181 -> 201",
    ("mit_medialab_E15_floor3_ML_3.dxf", "turn37_mirrored"): _TURN_RASTER + ": wall-gap doors 181 -> 195",
    ("proxymix_escaldes_school.dxf", "turn37_shift1e6"): _TURN_RASTER + ": Q.E.G merges into its neighbour",
    ("proxymix_escaldes_school.dxf", "turn37_mirrored"): _TURN_RASTER + ": Q.E.G merges into its neighbour",
    ("shanghaitech_SIST_F3_filtered.dxf", "turn37_mirrored"): _TURN_RASTER + ": wall-gap doors 145 -> 161",
    (
        "daoshi_floor3.dxf",
        "mtext_as_text",
    ): "three-line MTEXT as one TEXT line: its centre moves (342 lands in a niche)",
    (
        "proxymix_escaldes_school.dxf",
        "blocks_exploded",
    ): "door blocks exploded: doors 149 -> 210 (swings counted apart)",
    (
        "fortcollins_creatorhub_floorplan.dxf",
        "blocks_exploded",
    ): "machine names out of their blocks name rooms (9 -> 91)",
    (
        "hal9k_hackerspace_aarhus_floorplan.dxf",
        "in_in_header_cm",
    ): "cm and in (2.54x) both fit every size drawn",
    (
        "hal9k_hackerspace_aarhus_floorplan.dxf",
        "in_in_no_header",
    ): "cm and in (2.54x) both fit every size drawn",
}


def _original(shared_data: Path, name: str) -> tuple[Summary, SemanticMap, object]:
    if name not in _base:
        _base[name] = summarize(shared_data / "dxf" / name)
    return _base[name]


def _changes_of(unit: str) -> list[Change]:
    out = [c for c in CHANGES.values() if c.same_layers]
    for u in _OTHER_UNITS:
        if u != unit:
            out += [redrawn_in(u, unit, "old"), redrawn_in(u, unit, None)]
    return out


def _check(shared_data: Path, tmp_path: Path, name: str, change: Change) -> None:
    old, _, old_plan = _original(shared_data, name)
    path = apply_change(shared_data / "dxf" / name, tmp_path / f"changed_{name}", change)
    new, smap, _ = summarize(path)
    assert differences(old, old_plan, new, smap, change) == [], (name, change.name)


@pytest.mark.parametrize("change", (*_CHEAP, "in_mm_no_header", "in_m_no_header"))
def test_a_small_plan_redrawn_builds_the_same_map(shared_data: Path, tmp_path: Path, change: str) -> None:
    unit = CORPUS[_DEFAULT_PLAN].unit
    ch = CHANGES.get(change) or redrawn_in(change.split("_")[1], unit, None)
    _check(shared_data, tmp_path, _DEFAULT_PLAN, ch)


def _cross() -> list[object]:
    out = []
    for name, want in CORPUS.items():
        for ch in _changes_of(want.unit):
            why = KNOWN.get((name, ch.name))
            marks = [pytest.mark.slow] + ([pytest.mark.xfail(reason=why, strict=True)] if why else [])
            out.append(pytest.param(name, ch.name, marks=marks, id=f"{name[:12]}-{ch.name}"))
    return out


@pytest.mark.parametrize(("name", "change"), _cross())
def test_every_plan_redrawn_builds_the_same_map(
    shared_data: Path, tmp_path: Path, name: str, change: str
) -> None:
    unit = CORPUS[name].unit
    by_name = {c.name: c for c in _changes_of(unit)}
    _check(shared_data, tmp_path, name, by_name[change])


def _renamed_params() -> list[object]:
    return [
        pytest.param(n, marks=[] if n == "fortcollins_creatorhub_floorplan.dxf" else [pytest.mark.slow])
        for n in CORPUS
    ]


@pytest.mark.parametrize("name", _renamed_params())
def test_meaningless_layer_names_keep_the_walls(shared_data: Path, tmp_path: Path, name: str) -> None:
    """Layers L001, L002 …: rooms and doors may degrade, walls stay walls, nothing crashes."""
    old, old_smap, _ = _original(shared_data, name)
    path = apply_change(shared_data / "dxf" / name, tmp_path / f"renamed_{name}", CHANGES["layers_renamed"])
    new, new_smap, _ = summarize(path)
    assert abs(new.unit_to_m - old.unit_to_m) <= 0.01 * old.unit_to_m
    # the named plan's walls are still walls: unrecognised layers may add walls (furniture,
    # hatches drawn as lines) but the building's own stay
    assert new.walls >= 0.9 * old.walls, (new.walls, old.walls)
    a, b = old_smap.levels[0], new_smap.levels[0]
    if a.shape == b.shape and (a.origin_x_m, a.origin_y_m) == (b.origin_x_m, b.origin_y_m):
        kept = np.count_nonzero(a.walls & b.walls) / max(1, np.count_nonzero(a.walls))
        assert kept >= 0.9, kept
