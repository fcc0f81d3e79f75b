"""Sort a floor plan's shapes and texts into walls, doors, labels, furniture and connectors.

Layer names decide first (AIA/NCS codes such as A-WALL, A-DOOR, A-AREA-IDEN, I-FURN,
A-FLOR-STRS, A-FLOR-EVTR; plain English names; a few other languages), then block names, then
geometry: plans that put everything on layer "0" get doors from swing arcs of door size, leaves
from the lines hinged on them, furniture from block contents and the rest as walls. Every
decision is counted under the rule that made it, so a map can say why a shape is a wall.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from isana.mapping.door_shapes import (
    DOOR_RADIUS_GEOMETRY_M,
    DOOR_RADIUS_LAYER_M,
    DoorSwing,
    door_from_outline,
    door_points,
    door_points_with_rule,
    door_sized,
    is_leaf,
    leaf_door,
    quarter_swing,
    spans_a_gap,
    swing_of,
    wall_ends,
)
from isana.mapping.labels import NOTE_LAYER_RX, room_label
from isana.mapping.layers import classify_layer
from isana.mapping.plan import FloorPlan, PlanShape, PlanText
from isana.mapping.wall_shapes import GAP_RULE, double_line_walls, wall_openings

__all__ = [
    "Classified",
    "DoorSwing",
    "classify_layer",
    "classify_plan",
    "is_label_text",
]

_BLOCK_RULES: tuple[tuple[str, str], ...] = (
    ("door", r"door|\btür|tuer|dør|porte|puerta|porta|deur|门"),
    ("wall", r"window|fenster|vindue|ventana|窗|mullion|\bwin|wall|glaz"),
    ("stairs", r"stair|treppe|trappe|escal|楼梯"),
    ("elevator", r"elev|\blift|aufzug|电梯"),
)
_AREA_RE = re.compile(
    r"^\s*(ca\.?\s*)?\d+([.,]\d+)?\s*(m2|m²|m\^2|qm|sq\.?\s*m|sq\.?\s*ft|sf|ft2|ft²|sqft|平方米|㎡)\s*$",
    re.IGNORECASE,
)
_NUMBER_RE = re.compile(r"^\s*[-+]?\d+[.,]\d+\s*$|^\s*\d+'\s*-?\s*\d*\"?\s*$|^\s*\d+\s*(mm|cm|m)\s*$", re.I)
# a straight line on a door layer longer than the widest leaf a door layer's swing may have
# (DOOR_RADIUS_LAYER_M) is a partition or glazed screen drawn with the doors, so a wall
_LONGEST_LEAF_M = DOOR_RADIUS_LAYER_M[1] + 0.2
_ROOM_OUTLINE_ENTITIES = 3  # a room-number layer holds its room's outline (one or a few entities)
_TEXT_REJECT_LAYER_RX = r"dim|title|border|sheet|grid|axis|achse|bemaß|bemass"
_TITLE_RE = re.compile(
    r"^\s*(level|floor|storey|story|etage|stockwerk|geschoss|plan|sal|niveau|planta|楼层)\s*[-:]?\s*\d+\s*$"
    r"|^\s*\d+\s*(st|nd|rd|th)?\s*(floor|level)\s*$|^\s*(ground|first|second|third) floor( plan)?\s*$",
    re.IGNORECASE,
)
_NOTES = {
    "n",
    "north",
    "nord",
    "norden",
    "nort",
    "up",
    "dn",
    "down",
    "op",
    "ned",
    "auf",
    "ab",
    "scale",
    "maßstab",
    "keepout",
    "keep out",
    "elect. keepout",
    "elec. keepout",
    "do not enter",
    "open",
    "void",
    "n/a",
    "x",
}


@dataclass(slots=True)
class Classified:
    """Shapes and texts by what they are, plus the counts of the rules that decided it."""

    walls: list[PlanShape] = field(default_factory=list)
    doors: list[DoorSwing] = field(default_factory=list)
    door_symbols: list[PlanShape] = field(default_factory=list)
    furniture: list[PlanShape] = field(default_factory=list)
    stairs: list[PlanShape] = field(default_factory=list)
    elevators: list[PlanShape] = field(default_factory=list)
    ignored: list[PlanShape] = field(default_factory=list)
    boundaries: list[PlanShape] = field(default_factory=list)
    labels: list[PlanText] = field(default_factory=list)
    rejected_texts: list[tuple[PlanText, str]] = field(default_factory=list)
    rules: dict[str, Counter[str]] = field(default_factory=dict)
    layer_categories: dict[str, str] = field(default_factory=dict)

    def count(self, category: str, rule: str, n: int = 1) -> None:
        """Record that ``rule`` put ``n`` items into ``category``."""
        counter = self.rules.get(category)
        if counter is None:
            counter = self.rules[category] = Counter()
        counter[rule] += n


def _norm(name: str) -> str:
    return " ".join(name.replace("_", " ").lower().split())


def _classify_block(chain: str) -> tuple[str | None, str]:
    for name in reversed([b for b in chain.split("/") if b]):
        low = _norm(name)
        for cat, rx in _BLOCK_RULES:
            if re.search(rx, low):
                return cat, f"block name {name!r}"
    return None, ""


def is_label_text(text: str) -> tuple[bool, str]:
    """Whether a text can name a room; area annotations ("60 m2"), dimensions and notes cannot."""
    s = " ".join(text.split())
    low = s.lower().strip(" .:")
    if not s:
        return False, "empty"
    if _AREA_RE.match(s):
        return False, "area annotation"
    if _NUMBER_RE.match(s):
        return False, "dimension or measurement"
    if low in _NOTES or low.rstrip(".") in _NOTES:
        return False, "drawing note"
    if _TITLE_RE.match(s):
        return False, "sheet title"
    if len(s) > 48:
        return False, "long note"
    if not any(ch.isalnum() for ch in s):
        return False, "no letters or digits"
    return True, "text"


@dataclass(slots=True)
class _Pass:
    """What one classification pass has learnt so far."""

    out: Classified
    layer_cat: dict[str, tuple[str | None, str]]
    override_cats: set[str]
    geometry_mode: bool
    pending_geometry: list[PlanShape] = field(default_factory=list)
    door_layer_lines: list[PlanShape] = field(default_factory=list)
    door_groups: dict[tuple[str, str], list[PlanShape]] = field(default_factory=dict)
    swing_groups: set[tuple[str, str]] = field(default_factory=set)
    stray_swings: list[tuple[PlanShape, str]] = field(default_factory=list)  # quarter arcs off door layers
    unnamed: list[PlanShape] = field(default_factory=list)  # on unrecognised layers, named walls elsewhere


def classify_plan(plan: FloorPlan, overrides: tuple[tuple[str, str], ...] | None = None) -> Classified:
    """Classify every shape and text of a plan (layer rules, then block names, then geometry)."""
    rules = plan.layer_rules if overrides is None else overrides
    out = Classified()
    layer_cat: dict[str, tuple[str | None, str]] = {}
    for layer in {s.layer for s in plan.shapes} | {t.layer for t in plan.texts}:
        layer_cat[layer] = classify_layer(layer, rules)
    _room_number_layers(plan, layer_cat)
    out.layer_categories = {k: (v[0] or "unrecognised") for k, v in sorted(layer_cat.items())}
    override_cats = {c for c, _ in rules}
    named_walls = any(c == "wall" for c, _ in layer_cat.values()) or "wall" in override_cats
    st = _Pass(out, layer_cat, override_cats, geometry_mode=not named_walls)
    for s in plan.shapes:
        _sort_shape(s, st)
    if st.geometry_mode:
        _by_geometry(st)
    _unnamed_layers(st)
    _stray_swings(st)
    _door_layer_lines(st)
    _door_blocks(st)
    if not out.doors:  # no door symbol anywhere: doorways are the door-wide gaps in the walls
        out.doors = wall_openings(out.walls, f"geometry: {GAP_RULE} (no door symbols)")
        out.count("door", f"geometry: {GAP_RULE} (no door symbols)", len(out.doors))
    _sort_texts(plan, st)
    return out


def _room_number_layers(plan: FloorPlan, layer_cat: dict[str, tuple[str | None, str]]) -> None:
    """A layer named like a room number ("E15-344") holds that room's outline: one or a few
    entities, in a plan whose other layers say what they hold (its walls are named). One that
    holds more, or in a plan where no layer names its walls ("L001", "L002" … throughout), is a
    numbered layer, not a room."""
    named_walls = any(c == "wall" for c, _ in layer_cat.values())
    entities: dict[str, set[str]] = {}
    for s in plan.shapes:
        if layer_cat[s.layer][0] == "room_outline":
            entities.setdefault(s.layer, set()).add(s.handle or str(id(s)))
    for layer, cat in list(layer_cat.items()):
        n = len(entities.get(layer, ()))
        if cat[0] != "room_outline" or cat[1].startswith("--layers"):
            continue
        if n > _ROOM_OUTLINE_ENTITIES or not named_walls:
            layer_cat[layer] = (None, f"layer {layer!r}: numbered, not a room's outline")


def _sort_shape(s: PlanShape, st: _Pass) -> None:
    """One shape by its layer's category (or its block's name), or pending for geometry."""
    out = st.out
    cat, rule = st.layer_cat[s.layer]
    if cat is None or (cat == "ignore" and not rule.startswith("--layers")):
        bcat, brule = _classify_block(s.block) if s.block else (None, "")
        if bcat is not None:
            cat, rule = bcat, brule
    if not st.geometry_mode and cat in (None, "wall", "ignore") and quarter_swing(s):
        st.stray_swings.append((s, rule))  # decided once the walls are known
        return
    if cat is None:
        if st.geometry_mode:
            st.pending_geometry.append(s)
        else:
            st.unnamed.append(s)  # walls only if drawn as double lines (see _unnamed_layers)
        return
    if cat in ("door", "doorwindow"):
        _door_layer_shape(s, cat, rule, st)
        return
    bucket = {
        "wall": out.walls,
        "furniture": out.furniture,
        "stairs": out.stairs,
        "elevator": out.elevators,
        "ignore": out.ignored,
        "label": out.ignored,
        "boundary": out.boundaries,
        "room_outline": out.boundaries,
    }[cat]
    bucket.append(s)
    out.count(cat if cat != "label" else "ignore", rule)
    if cat == "room_outline" and s.closed and len(s.points_m) >= 3:
        x, y = interior_point(s.points_m)
        out.labels.append(PlanText(s.layer, x, y, 0.0, s.layer, "LAYER", s.handle, s.block))
        out.count("label", "room outline on a layer named like a room number")


def _door_layer_shape(s: PlanShape, cat: str, rule: str, st: _Pass) -> None:
    """A shape on a door (or door+window) layer: a swing, a marker, or a line for later."""
    out = st.out
    if s.block:
        st.door_groups.setdefault((s.handle, s.block.split("/")[0]), []).append(s)
    if s.arc is not None and door_sized(s.arc, DOOR_RADIUS_LAYER_M):
        st.swing_groups.add((s.handle, s.block.split("/")[0]))
        out.doors.append(swing_of(s, f"{rule}: swing arc"))
        out.door_symbols.append(s)
        out.count("door", f"{rule}: swing {s.dxftype}")
    elif cat == "door" and s.arc is not None and s.arc.full and 0.2 <= s.arc.radius_m <= 1.0:
        out.doors.append(
            DoorSwing(s.arc.centre_x_m, s.arc.centre_y_m, s.arc.radius_m, (), f"{rule}: marker", s)
        )
        out.door_symbols.append(s)
        out.count("door", f"{rule}: door marker {s.dxftype}")
    else:
        st.door_layer_lines.append(s)


def _unnamed_layers(st: _Pass) -> None:
    """Shapes on unrecognised layers of a plan that names its walls: double lines are walls."""
    for s, wall in zip(st.unnamed, double_line_walls(st.unnamed), strict=True):
        if wall:
            st.out.walls.append(s)
            st.out.count("wall", f"geometry: double wall line on unrecognised layer {s.layer!r}")
        else:
            st.out.ignored.append(s)
            st.out.count("ignore", f"unrecognised layer {s.layer!r} (walls come from named layers)")


def _by_geometry(st: _Pass) -> None:
    """Plans without named wall layers: door-sized swings, their leaves, block furniture, walls."""
    out = st.out
    for s in st.pending_geometry:
        if s.arc is not None and door_sized(s.arc, DOOR_RADIUS_GEOMETRY_M):
            out.doors.append(swing_of(s, f"geometry: {s.dxftype} of door size"))
            out.door_symbols.append(s)
            out.count("door", f"geometry: {s.dxftype} swing of door size (layer {s.layer!r})")
    hinges = door_points(out.doors)
    for s in st.pending_geometry:
        if s.arc is not None and door_sized(s.arc, DOOR_RADIUS_GEOMETRY_M):
            continue
        if is_leaf(s, hinges):
            out.door_symbols.append(s)
            out.count("door_symbol", "geometry: leaf hinged on a swing")
        elif s.block:
            out.furniture.append(s)
            out.count("furniture", "geometry: block contents on an unrecognised layer")
        elif s.dxftype == "HATCH":
            out.ignored.append(s)
            out.count("ignore", "geometry: hatch fill")
        else:
            out.walls.append(s)
            out.count("wall", f"geometry: {s.dxftype} on unrecognised layer {s.layer!r}")


def _stray_swings(st: _Pass) -> None:
    """Quarter arcs on wall, ignored or unknown layers hinged at a wall's end (a jamb) are doors
    drawn on an unexpected layer; the others go where their layer says."""
    out = st.out
    ends = wall_ends(out.walls)
    for s, rule in st.stray_swings:
        a = s.arc
        assert a is not None
        if spans_a_gap(a, ends):
            out.doors.append(swing_of(s, f"geometry: swing of door size at a wall's end ({rule})"))
            out.door_symbols.append(s)
            out.count("door", "geometry: swing at a wall's end on a non-door layer")
            continue
        cat = st.layer_cat[s.layer][0]
        (out.walls if cat == "wall" else out.ignored).append(s)
        out.count(cat or "ignore", rule)
    # the open leaves of those doors, drawn on the wall layer too, are door symbols, not walls
    hinges = [h for h in door_points_with_rule(out.doors) if "wall's end" in h[4]]
    if hinges:
        keep = []
        for w in out.walls:
            if len(w.points_m) == 2 and is_leaf(w, [h[:4] for h in hinges]):
                out.door_symbols.append(w)
                out.count("door_symbol", "geometry: leaf hinged on a swing at a wall's end")
            else:
                keep.append(w)
        out.walls = keep


def _door_layer_lines(st: _Pass) -> None:
    """Lines on door layers: leaves and frames are symbols, a lone leaf is a door; on door+window
    layers the rest is wall (windows)."""
    out = st.out
    hinges = door_points(out.doors)
    ends = wall_ends(out.walls)
    line_ends = _line_ends(st.door_layer_lines)
    for s in st.door_layer_lines:
        cat, rule = st.layer_cat[s.layer]
        hinged = is_leaf(s, hinges)
        if cat == "doorwindow" and not hinged:
            out.walls.append(s)
            out.count("wall", f"{rule}: window (not hinged on a door)")
            continue
        if not hinged and not s.block and _longest_run(s) > _LONGEST_LEAF_M:
            out.walls.append(s)
            out.count("wall", f"{rule}: partition or screen (longer than any door leaf)")
            continue
        out.door_symbols.append(s)
        leaf = None if hinged or s.block else leaf_door(s, ends, f"{rule}: leaf line without a swing")
        if leaf is not None and _touches_another(leaf.tips_m[-1], s, line_ends):
            leaf = None  # its far end runs on into another line: a side of an outline (a column casing)
        if leaf is not None:
            out.doors.append(leaf)
            out.count("door", f"{rule}: leaf line without a swing")
        else:
            out.count("door_symbol", f"{rule}: leaf or frame")


def _line_ends(shapes: list[PlanShape]) -> tuple[np.ndarray, list[int]]:
    """The end points of open shapes, with the id of the shape each belongs to."""
    pts: list[np.ndarray] = []
    owner: list[int] = []
    for s in shapes:
        if len(s.points_m) >= 2 and not s.closed and s.arc is None:
            pts += [s.points_m[0], s.points_m[-1]]
            owner += [id(s), id(s)]
    return (np.array(pts) if pts else np.zeros((0, 2))), owner


def _touches_another(p: tuple[float, float], s: PlanShape, line_ends: tuple[np.ndarray, list[int]]) -> bool:
    """Whether another open line on the door layers ends where ``p`` is (within 2 cm)."""
    pts, owner = line_ends
    if not len(pts):
        return False
    near = np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1]) <= 0.02
    return any(owner[k] != id(s) for k in np.flatnonzero(near))


def _longest_run(s: PlanShape) -> float:
    """The longest straight segment of a shape (0 for arcs)."""
    if s.arc is not None or len(s.points_m) < 2:
        return 0.0
    pts = np.vstack([s.points_m, s.points_m[:1]]) if s.closed else s.points_m
    return float(np.hypot(*np.diff(pts, axis=0).T).max())


def _door_blocks(st: _Pass) -> None:
    """Door blocks drawn without a swing (sliding doors, plain leaves): the outline's long side."""
    for key, shapes in st.door_groups.items():
        if key in st.swing_groups:
            continue
        door = door_from_outline(shapes, f"door block {key[1]!r} without a swing")
        if door is not None:
            st.out.doors.append(door)
            st.out.count("door", "door block without a swing: its outline's long side")


def _sort_texts(plan: FloorPlan, st: _Pass) -> None:
    """Room labels (numbers and names, structured texts reduced to them) and rejected notes."""
    out = st.out
    furniture_blocks = {s.block for s in out.furniture if s.block}
    for t in plan.texts:
        cat, rule = st.layer_cat[t.layer]
        why = counted = ""
        if t.block and cat != "label" and (t.block in furniture_blocks or st.geometry_mode):
            why, counted = (
                f"text inside block {t.block!r}: names an object, not a room",
                "text inside a block",
            )
        elif cat in ("furniture", "door", "doorwindow", "stairs", "elevator") or (
            cat == "ignore" and re.search(_TEXT_REJECT_LAYER_RX, _norm(t.layer))
        ):
            why, counted = f"{rule}: not a room label", f"text on {cat} layer {t.layer!r}"
        elif "label" in st.override_cats and cat != "label":
            why = counted = "not on a --layers label layer"
        elif NOTE_LAYER_RX.search(t.layer):
            why, counted = f"on notes layer {t.layer!r} (staff, axes, levels)", "text on a notes layer"
        if why:
            out.rejected_texts.append((t, why))
            out.count("rejected_text", counted)
            continue
        label, why = room_label(t.text)
        ok, why2 = is_label_text(label) if label is not None else (False, why)
        if not ok:
            out.rejected_texts.append((t, why2))
            out.count("rejected_text", why2)
            continue
        lt = t if label == t.text else replace(t, text=label or t.text)
        if _drawn_twice(lt, out.labels):
            out.rejected_texts.append((t, "the same label drawn twice at one place"))
            out.count("rejected_text", "label drawn twice")
            continue
        out.labels.append(lt)
        out.count("label", f"{t.dxftype} ({rule})" if cat == "label" else f"{t.dxftype} on layer {t.layer!r}")


def _drawn_twice(t: PlanText, labels: list[PlanText]) -> bool:
    """A label with the same text within a text height (at least 0.1 m) of one already kept."""
    near = max(t.height_m, 0.1)
    key = " ".join(t.text.lower().split())
    return any(
        abs(o.x_m - t.x_m) <= near and abs(o.y_m - t.y_m) <= near and " ".join(o.text.lower().split()) == key
        for o in labels
    )


def interior_point(poly: np.ndarray) -> tuple[float, float]:
    """A point inside a polygon: its centroid when inside, else the middle of the widest
    inside stretch of the horizontal line through the centroid."""
    x = poly[:, 0]
    y = poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = cross.sum() / 2
    if abs(a) < 1e-12:
        return float(x.mean()), float(y.mean())
    cx = float(((x + xn) * cross).sum() / (6 * a))
    cy = float(((y + yn) * cross).sum() / (6 * a))
    # crossings of the line y = cy with the edges
    hit = (y <= cy) != (yn <= cy)
    xs = np.sort(x[hit] + (cy - y[hit]) * (xn[hit] - x[hit]) / (yn[hit] - y[hit]))
    if len(xs) < 2:
        return cx, cy
    pairs = xs[: len(xs) // 2 * 2].reshape(-1, 2)
    inside = [(lo, hi) for lo, hi in pairs if lo <= cx <= hi]
    if inside:
        return cx, cy
    lo, hi = max(pairs, key=lambda p: p[1] - p[0])
    return float((lo + hi) / 2), cy
