"""How easily one destination is heard as another: phone-level edit distance between spoken forms.

Computed once when a map's destinations are loaded (the recognizer does it when it opens). A
destination whose nearest neighbour differs by only a few phones ("six oh one" / "six oh nine")
is *confusable*: hearing it by voice is always confirmed before a route starts, however sure the
recognizer is. Pronunciations come from the recognizer's dictionary when it has one, else the
letters of the spoken form stand in for phones.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from isana.intent.grammar import Grammar, load_grammar
from isana.intent.names import spoken_forms

__all__ = [
    "CONFUSABLE_BELOW",
    "FORMS_COMPARED",
    "Confusability",
    "destination_confusability",
    "edit_distance",
]

#: Nearest-neighbour distance (edits / phones of the longer form) below which two names are close.
CONFUSABLE_BELOW = 0.4

#: Spoken forms of each name compared (the most canonical first): bounds the cost on big maps.
FORMS_COMPARED = 4


def edit_distance(a: Sequence[str], b: Sequence[str]) -> int:
    """Levenshtein distance between two phone (or letter) sequences."""
    if len(a) < len(b):
        a, b = b, a
    previous = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        current = [i]
        for j, y in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (x != y)))
        previous = current
    return previous[-1]


@dataclass(frozen=True)
class Confusability:
    """Per destination: the nearest other destination and the normalized phone distance to it."""

    nearest: Mapping[str, str | None]
    distance: Mapping[str, float]

    def is_confusable(self, name: str, below: float = CONFUSABLE_BELOW) -> bool:
        """True when another destination sounds close to ``name`` (or ``name`` is unknown)."""
        return self.distance.get(name, 0.0) < below


def _phones_of(form: tuple[str, ...], phones: Callable[[str], str | None] | None) -> tuple[str, ...]:
    out: list[str] = []
    for word in form:
        pron = phones(word) if phones is not None else None
        out.extend(pron.split() if pron else list(word))
    return tuple(out)


def destination_confusability(
    names: Sequence[str],
    grammar: Grammar | None = None,
    phones: Callable[[str], str | None] | None = None,
) -> Confusability:
    """The confusability of each name among ``names``.

    ``phones(word)`` gives a word's pronunciation as space-separated phones (``None`` when
    unknown: its letters are used). The distance of two names is the smallest edit distance
    between any of their first :data:`FORMS_COMPARED` spoken forms, divided by the longer form's
    length; a name alone on the map has distance 1.
    """
    g = grammar or load_grammar()
    unique = list(dict.fromkeys(names))
    forms: dict[str, list[tuple[str, ...]]] = {}
    for name in unique:
        spoken = [f for f in spoken_forms(name, g) if f and f[0] not in (*g.room_words, g.article)]
        spoken = spoken or spoken_forms(name, g)
        forms[name] = [_phones_of(f, phones) for f in spoken[:FORMS_COMPARED]] or [tuple(name.lower())]
    nearest: dict[str, str | None] = {name: None for name in unique}
    distance: dict[str, float] = {name: 1.0 for name in unique}
    for i, a in enumerate(unique):
        for b in unique[i + 1 :]:
            d = _name_distance(forms[a], forms[b], min(distance[a], distance[b]))
            for x, y in ((a, b), (b, a)):
                if d < distance[x]:
                    distance[x], nearest[x] = d, y
    return Confusability(nearest=nearest, distance=distance)


def _name_distance(a: list[tuple[str, ...]], b: list[tuple[str, ...]], worst: float) -> float:
    best = 1.0
    for fa in a:
        for fb in b:
            longest = max(len(fa), len(fb), 1)
            if abs(len(fa) - len(fb)) / longest >= min(best, max(worst, CONFUSABLE_BELOW)):
                continue  # cannot beat what is known (the length difference is a lower bound)
            best = min(best, edit_distance(fa, fb) / longest)
    return best
