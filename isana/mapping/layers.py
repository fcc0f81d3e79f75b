"""What a layer holds, judged from its name by whole words (never substrings).

A name is cut into tokens at separators, case changes and letter/digit boundaries
("A-WALL-FULL" -> a, wall, full; "E1-RI-3F$0$A-DOOR" -> ..., door; "Internal Doors 6" ->
internal, doors, 6). Each category lists the words of AIA/NCS (A-WALL, A-DOOR, A-FLOR-STRS,
I-FURN), Uniclass/BS 1192 descriptions ("Permanent Solid Partitions"), plain English, German,
Italian, Danish, French and Spanish; Chinese names are matched by their characters. So a layer
whose name merely contains "door" inside another word ("Outdoor lighting") is not a door layer,
and a layer named after a room ("Room - Kitchen") is that room's outline, not furniture.
"""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass

__all__ = ["Iso13567", "classify_layer", "iso13567_fields", "layer_tokens"]

# (category, token regex (whole token), Chinese characters regex (searched)); first match wins
_RULES: tuple[tuple[str, str, str], ...] = (
    (
        "ignore",
        r"virtual|defpoints?|viewports?|vports?|dims?|dimens\w*|bemaß\w*|bemass\w*|cotas?|quotes?|"
        r"title\w*|border\w*|sheets?|grids?|axis|axes|achsen?|assi",
        r"尺寸|标注|轴线|轴号|轴网|图框|图签",
    ),
    (
        "ignore",
        r"patt\w*|flooring|finish\w*|belag|proj\w*|overhead|ovhd|ceilings?|clng|roofs?|dach|"
        r"hvac|ducts?|vents?|ventilation|luft|lüftung|lueftung|hatch\w*|schraffur",
        r"填充|吊顶|屋顶|风管|通风",
    ),
    (
        "label",
        r"iden|labels?|texts?|txt|tekst|texte|testo|texto|roomnames?|roomtext|rumnavn|raumname|"
        r"raumnr|raumtext|raumbez\w*|beschriftung",
        r"文字|房间名|房间编号|房号",
    ),
    (
        "elevator",
        r"evtr|elev|elevators?|lifts?|aufz(ug|üge|uege)|ascensor(es)?|ascenseurs?|ascensori|ascensore|"
        r"elevador(es)?|elevatori|elevatore|elevatorer",
        r"电梯",
    ),
    (
        "stairs",
        r"strs|stairs?|staircases?|stairways?|treppen?|trapper?|trappe\w*|escaliers?|escaleras?|"
        r"scala|escal\w*|ramps?|rampen?|rampa|rampas",
        r"楼梯|台阶|坡道",
    ),
    ("doorwindow", r"doorwindow|türfenster", r"门窗"),
    (
        "door",
        r"doors?|dør|døre|døren|tür|türen|tuer|tueren|portes?|puertas?|porta|deur|deuren|dörr|dörrar",
        r"(?<!部)门(?!诊)",
    ),
    (
        "wall",
        r"windows?|win|glaz\w*|fenster|vinduer?|ventanas?|fen[eê]tres?|finestr[ae]|crystal|glass|glas|"
        r"curtain\w*|mullions?|cwmg",
        r"窗|幕墙|玻璃",
    ),
    (
        "furniture",
        r"tptn|furn\w*|möbel|moebel|mobel|møbler?|mobili|mobiliario|muebles?|meubles?|mobilier|"
        r"inventar|desks?|chairs?|tables?|sofas?|beds?|equip\w*|eqpm|fixt\w*|casework|storage|"
        r"lockers?|mech\w*|plumb\w*|sanit\w*|appl\w*|kitchens?",
        r"家具|设备|洁具",
    ),
    ("boundary", r"areas?|spaces?|zones?|boundar\w*|polygons?|rooms?|raumgrenzen?", r"房间|区域"),
    (
        "ignore",
        r"notes?|anno\w*|symb\w*|elec\w*|power|pwr|light\w*|strom|beleuchtung|electrical",
        r"电气|照明|强电|弱电|注释",
    ),
    (
        "wall",
        r"walls?|wand|wände|waende|mauern?|murs?|muro|muri|pared(es)?|væg|vægge|vaeg|vägg|väggar|"
        r"struct\w*|partitions?|columns?|cols?|säulen?|saeulen?|pillars?|stütze\w*|stuetze\w*|"
        r"pilastri|pilares|shell|exterior|interior|core|existing",
        r"墙|柱|结构",
    ),
)
# German and Danish write compounds ("Innenwände", "Außentüren", "Haupttreppe"): a token ending
# in one of these words belongs to its category
_COMPOUND_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("door", r"\w{3,}(tür|türen|tuer|tueren|dør|døre)"),
    ("stairs", r"\w{3,}(treppe|treppen|trappe)"),
    ("wall", r"\w{3,}(wand|wände|waende|mauer|væg|vægge|fenster|vindue)"),
    ("furniture", r"\w{3,}(möbel|moebel|møbler)"),
)
_ROOM_TYPE_NAMES = (
    r"^(offices?|meeting ?rooms?|labs?|laborator(y|ies)|toilets?|restrooms?|lounges?|coffee|"
    r"classrooms?|seminar ?rooms?|copy|print ?rooms?)$"
)
# a layer named after one room: "Room - Kitchen", "Raum: Küche", "Space 12 Office"
_ROOM_NAMED = re.compile(r"^\s*(room|raum|rum|space|salle|sala|local|stanza|房间)\s*[-:–—_]\s*\S", re.I)
_ROOM_NUMBER_LAYER_RE = re.compile(r"^[A-Za-z]{0,3}\d{0,3}[-_.]?\d{2,4}[A-Za-z]?$")
_CJK = re.compile(r"[\u3400-\u9fff\uf900-\ufaff]+")
_SPLIT = re.compile(r"[^0-9a-zà-ÿßæøåäöüœ\u0100-\u024f]+")


@dataclass(frozen=True, slots=True)
class Iso13567:
    """The fields of an ISO 13567-2 layer name (fixed width, unused positions padded with - or _).

    Mandatory: agent responsible (2 characters, "A-" architect), element (6, a code of a
    classification such as CI/SfB "21" external walls or Uniclass "G25" walls), presentation (2:
    E element graphics, T text, D dimensions, H hatching, ...). Optional, in order: status (1:
    N new, E existing, R remove, T temporary), sector (4), phase (1), projection (1), scale (1),
    work package (2), then user-defined.
    """

    agent: str
    element: str
    presentation: str
    status: str


_ISO_NAME = re.compile(r"^[A-Z0-9][A-Z0-9_-]{7,}$")
# element codes (padding removed) by their leading characters; first match wins.
# CI/SfB table 1: (21) external walls, (22) internal walls, (28) frames and columns, (24) stairs
# and ramps, (31)/(32) openings in external/internal walls (windows, doors), (66) transport
# (lifts), (7-) fittings, (8-) loose furniture and equipment, (23) floors, (27) roofs, (35)/(37)
# ceilings and roof openings, (4-) finishes, (5-)/(6-) services, (9-) external works.
# Uniclass 1997 table G: G25 walls, G24 stairs, G32 windows and doors (fabric openings).
_ISO_ELEMENTS: tuple[tuple[str, str], ...] = (
    (r"2[128]|G25", "wall"),
    (r"24|G24", "stairs"),
    (r"3[12]|G32", "doorwindow"),
    (r"66", "elevator"),
    (r"[78]", "furniture"),
    (r"23|27|3[3-9]|[4569]", "ignore"),
)


def iso13567_fields(name: str) -> Iso13567 | None:
    """The ISO 13567 fields of a layer name, or None when it is not written that way.

    Such a name is one upper-case word of letters, digits and padding (- or _), at least 8
    characters and padded somewhere ("--"), so AIA/NCS names ("A-WALL-FULL") are not taken.
    """
    if not _ISO_NAME.match(name) or not ("--" in name or "__" in name):
        return None
    pad = "-_"
    element = name[2:8].strip(pad)
    if not element or any(ch in pad for ch in element):
        return None
    return Iso13567(name[0:2].strip(pad), element, name[8:10].strip(pad), name[10:11].strip(pad))


def _iso13567_category(f: Iso13567) -> str | None:
    """The category an ISO 13567 name gives: dimensions and hatching are never walls."""
    if f.presentation[:1] in ("D", "H", "T", "A", "J"):
        return "ignore"  # dimensions, hatching, text, annotation, sheet frames: no outlines
    for rx, cat in _ISO_ELEMENTS:
        if re.match(rx, f.element):
            return cat
    return None


def layer_tokens(name: str) -> list[str]:
    """Lower-case word tokens of a layer name (CJK runs dropped; they are matched separately)."""
    s = _CJK.sub(" ", name)
    s = re.sub(r"(?<=[a-zà-ÿ])(?=[A-ZÀ-Þ])", " ", s)  # camelCase
    s = re.sub(r"(?<=[A-Za-zÀ-ÿ])(?=\d)|(?<=\d)(?=[A-Za-zÀ-ÿ])", " ", s)  # letters | digits
    return [t for t in _SPLIT.split(s.lower()) if t]


def _norm(name: str) -> str:
    return " ".join(name.replace("_", " ").lower().split())


def _matches(tokens: list[str], name: str, cat: str, first_only: bool = False) -> bool:
    """Whether the tokens hold a word of ``cat`` (``first_only``: its first rule, e.g. windows)."""
    rules = [r for r in _RULES if r[0] == cat][: 1 if first_only else None]
    for _, trx, crx in rules:
        if any(re.fullmatch(trx, t) for t in tokens) or (crx and re.search(crx, name)):
            return True
    return False


def classify_layer(name: str, overrides: tuple[tuple[str, str], ...] = ()) -> tuple[str | None, str]:
    """(category or None, rule) for a layer name; overrides are (category, glob) pairs."""
    low = _norm(name)
    for cat, pat in overrides:
        if fnmatch.fnmatchcase(low, _norm(pat)) or fnmatch.fnmatchcase(name, pat):
            return cat, f"--layers {cat}={pat}"
    stripped = name.strip()
    if _ROOM_NUMBER_LAYER_RE.match(stripped) and any(ch.isdigit() for ch in name) and not name.isdigit():
        return "room_outline", f"layer {name!r} named like a room number"
    if _ROOM_NAMED.match(stripped):
        return "boundary", f"layer {name!r} named after a room"
    if re.match(_ROOM_TYPE_NAMES, low):
        return "boundary", f"layer name {name!r} (a room type)"
    iso = iso13567_fields(stripped)
    iso_cat = _iso13567_category(iso) if iso is not None else None
    if iso is not None and iso_cat is not None:
        return iso_cat, (
            f"layer {name!r} by ISO 13567 (agent {iso.agent or '-'}, element {iso.element}, "
            f"presentation {iso.presentation or '-'})"
        )
    tokens = layer_tokens(name)
    joined = " ".join(tokens)
    if re.search(r"\b(room|raum|rum)\s?(names?|no|nr|num|numbers?|texts?|tags?|bez|navn)\b", joined):
        return "label", f"layer name {name!r}"
    if _matches(tokens, name, "door") and _matches(tokens, name, "wall", first_only=True):
        return "doorwindow", f"layer name {name!r} (doors and windows)"
    for cat, token_rx, cjk_rx in _RULES:
        if any(re.fullmatch(token_rx, t) for t in tokens) or (cjk_rx and re.search(cjk_rx, name)):
            return cat, f"layer name {name!r}"
    for cat, rx in _COMPOUND_SUFFIXES:
        if any(re.fullmatch(rx, t) for t in tokens):
            return cat, f"layer name {name!r} (compound word)"
    return None, "unrecognised layer"
