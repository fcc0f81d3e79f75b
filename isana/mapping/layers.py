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

__all__ = ["classify_layer", "layer_tokens"]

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
