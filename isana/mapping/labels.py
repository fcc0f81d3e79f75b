"""Room labels from plan texts: numbers and names kept, notes (areas, heights, staff, arrows) not.

Real plans put a room's number and name inside long structured texts
(``房间编号：301 房间名称：学生会办公室 使用面积：61.42㎡``, ``Room: 301 Office``, ``Raum-Nr.: 2.14``);
the number and name fields become the label and every other field is dropped. A text that is
only a note (an area ``mq=28.51``, a height ``H=3.61``, a dimension, a staff list, a stair
arrow 上/下, a door tag ``M1021`` or ``D-03``, a department in brackets) is never a room name.
"""

from __future__ import annotations

import re

__all__ = ["NOTE_LAYER_RX", "room_label"]

#: layers whose texts are notes about rooms, not their names (staff, axes, levels, areas)
NOTE_LAYER_RX = re.compile(
    r"管理人员|使用人员|人员|轴号|轴线|标高|面积|staff|personnel|occupant|people|\baxis|\baxes|"
    r"\belev(ation)?s?\b|\blevels?\b|\bheights?\b|\bareas? ?(text|tag)|höhe|kote",
    re.IGNORECASE,
)

_NUMBER_KEYS = (
    r"房间编号|房间号|房号|编号|门牌号|room[ _]?(no|nr|num|number|#)\.?|raum ?[-_]?(nr|nummer)\.?"
    r"|rum[ _]?(nr|nummer)\.?"
    r"|num(é|e)ro|n(°|º|o\.)|nr\.?|no\.?|number|#|salle n°|aula n°"
)
_NAME_KEYS = (
    r"房间名称|房间名|名称|名字|用途|room[ _]?name|raum[ _]?(name|bezeichnung)|bezeichnung|rumnavn|navn|"
    r"nom|nome|nombre|name|usage|use|funktion|function|destinazione"
)
_ROOM_KEYS = r"房间|room|raum|rum|salle|sala|aula|local|stanza|lokale|pièce|piece|space|espace"
_NOTE_KEYS = {
    "area": r"使用面积|建筑面积|面积|area|fläche|flaeche|areal|superficie|surface|mq|m2|qm|sqm|sq ?ft"
    r"|a|s|nfa|gfa",
    "height": r"层高|净高|标高|高度|height|höhe|hoehe|h|lh|rh|hauteur|altezza|højde|ffl|sfl|el|elev|kote"
    r"|ok|uk",
    "staff": r"管理人员|使用人员|负责人|人员|staff|occupants?|users?|persons?|people|owner|manager|contact|"
    r"mitarbeiter|nutzer|personale|personnel|ansatte|tel|phone|telefon|email|e-mail",
    "attribute": r"房间属性|属性|类型|type|kind|category|kategorie|art|class|klasse|status|dept|department",
    "capacity": r"座位|人数|seats?|capacity|plätze|plaetze|posti|places|pladser",
    "note": r"备注|说明|注|note|notes|nb|hinweis|bemerkung|remark|remarks|nota|bemærkning|comment",
}
_FIELD_RE = re.compile(r"(?:^|(?<=\s))([^\s:=]{1,24}?)\s*[:=]\s*")
_ARROWS = {"上", "下", "上楼", "下楼", "上行", "下行", "↑", "↓", "←", "→", "⇧", "⇩", "▲", "▼", "北", "南"}
_DOOR_TAG_RE = re.compile(
    r"^(FM|TM|M|MLC|LM|C|TC|LC|GC)[甲乙丙]?\s*-?\d{4}[a-z]?$|^(D|DR|DOOR|W|WIN|FD)\s*[-.]?\s*\d{1,3}[a-z]?$",
    re.IGNORECASE,
)
_HEIGHT_RE = re.compile(
    r"^\s*(h|lh|rh|ffl|sfl|el\.?|elev\.?|ok|uk|fbok|rok)\s*[=:]?\s*[-+±]?\d+([.,]\d+)?\s*(m|mm|cm)?\s*$"
    r"|^\s*[±+-]\s*\d+[.,]\d{2,3}\s*$",
    re.IGNORECASE,
)
_AREA_UNIT = r"(m2|m²|m\^2|qm|mq|sq\.?\s*m|sq\.?\s*ft|sf|ft2|ft²|sqft|平方米|㎡)"
_AREA_RE = re.compile(  # a number with an area unit, or an area key before a number
    r"^\s*(ca\.?\s*)?\d+([.,]\d+)?\s*" + _AREA_UNIT + r"\s*$"
    r"|^\s*(a|s|mq|qm|area|fläche|面积)\s*[=:]?\s*\d+([.,]\d+)?\s*" + _AREA_UNIT + r"?\s*$",
    re.IGNORECASE,
)
_BRACKETED_RE = re.compile(r"^\s*[(（\[【].*[)）\]】]\s*$")
_TITLE_WORDS_RE = re.compile(
    r"平面图|floor ?plan|grundriss|pianta|plan d[eu]|plantegning|planta|层平面"
    r"|(^|\s)(floor|storey|story|level|etage|geschoss|stockwerk)\s*\d*\s*$",  # "TOP FLOOR", "LEVEL 2"
    re.IGNORECASE,
)


def _key_kind(key: str) -> str | None:
    k = key.strip().lower().rstrip(".")
    if re.fullmatch(_NUMBER_KEYS, k, re.IGNORECASE) or re.fullmatch(_NUMBER_KEYS, k + ".", re.IGNORECASE):
        return "number"
    if re.fullmatch(_NAME_KEYS, k, re.IGNORECASE):
        return "name"
    if re.fullmatch(_ROOM_KEYS, k, re.IGNORECASE):
        return "room"
    for kind, rx in _NOTE_KEYS.items():
        if re.fullmatch(rx, k, re.IGNORECASE):
            return kind
    return None


_MULTIWORD_KEY_RE = re.compile(
    r"\b(room|raum|rum)\s+(no|nr|num|number|name|nummer|navn)\b(\.?)", re.IGNORECASE
)


def _fields(s: str) -> list[tuple[str, str]]:
    """``key: value`` pairs when the text starts with a key; [] when it is not structured."""
    s = _MULTIWORD_KEY_RE.sub(lambda m: f"{m.group(1)}_{m.group(2)}{m.group(3)}:", s).replace("::", ":")
    matches = list(_FIELD_RE.finditer(s))
    if not matches or matches[0].start() > 0:
        return []
    out = []
    for i, m in enumerate(matches):
        end = matches[i + 1].start() if i + 1 < len(matches) else len(s)
        out.append((m.group(1), s[m.end() : end].strip(" ,;，；")))
    return out


def _structured(s: str) -> tuple[str | None, str] | None:
    fields = _fields(s)
    kinds = [(_key_kind(k), v) for k, v in fields]
    if not fields or all(k is None for k, _ in kinds):
        return None
    number = next((v for k, v in kinds if k == "number" and v), "")
    name = next((v for k, v in kinds if k == "name" and v), "")
    room = next((v for k, v in kinds if k == "room" and v), "")
    label = " ".join(p for p in (number, name) if p) or room
    if label:
        return label[:60], "number and name fields of a structured text"
    notes = sorted({k for k, _ in kinds if k is not None})
    what = {"area": "area annotation", "height": "height note", "staff": "staff names"}
    if len(notes) == 1:
        return None, what.get(notes[0], f"{notes[0]} note" if notes[0] != "note" else "note")
    return None, "note (" + ", ".join(notes) + ")"


def room_label(text: str) -> tuple[str | None, str]:
    """The room label a text gives (its number and/or name), or None and why it is a note."""
    s = " ".join(text.replace("：", ": ").replace("＝", "=").split())
    if not s:
        return None, "empty"
    if s in _ARROWS or s.strip("↑↓←→ ") == "":
        return None, "arrow or compass mark"
    structured = _structured(s)
    if structured is not None:
        return structured
    if _HEIGHT_RE.match(s):
        return None, "height note"
    if _AREA_RE.match(s):
        return None, "area annotation"
    if _DOOR_TAG_RE.match(s):
        return None, "door or window tag"
    if _BRACKETED_RE.match(s):
        return None, "note in brackets"
    if _TITLE_WORDS_RE.search(s):
        return None, "sheet title"
    return s, "text"
