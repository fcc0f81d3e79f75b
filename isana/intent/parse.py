"""Text → intent: spoken (ASR) and typed (plain console) phrases alike, pure and deterministic.

Anything that is not a command of the grammar is rejected (``None``), never guessed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

from isana.intent.grammar import ACTIONS, DESTINATION_SLOT, Grammar, load_grammar
from isana.intent.names import DestinationIndex, destination_index, normalize_text

__all__ = ["Intent", "parse_intent"]


@dataclass(frozen=True, slots=True)
class Intent:
    """What the user asked for: one of :data:`ACTIONS`, plus the destination of ``navigate``.

    ``destination`` is the map's own name for the place (as given to :func:`parse_intent`).
    """

    action: str
    destination: str | None = None


@dataclass(frozen=True)
class _CommandIndex:
    fixed: Mapping[tuple[str, ...], str]
    navigate: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]  # (before slot, after slot)


@lru_cache(maxsize=4)
def _command_index(grammar: Grammar) -> _CommandIndex:
    fixed: dict[tuple[str, ...], str] = {}
    for action in ACTIONS:
        if action == "navigate":
            continue
        for seq in grammar.sentences(action):
            fixed.setdefault(seq, action)
    slot = f"<{DESTINATION_SLOT}>"
    navigate = []
    for seq in grammar.sentences("navigate"):
        i = seq.index(slot)
        navigate.append((seq[:i], seq[i + 1 :]))
    navigate.sort(key=lambda pair: -(len(pair[0]) + len(pair[1])))
    return _CommandIndex(fixed=fixed, navigate=tuple(navigate))


def _strip_affixes(tokens: tuple[str, ...], grammar: Grammar) -> tuple[str, ...]:
    """Drop a leading wake word and politeness fillers ("isana, please take me to ...")."""
    changed = True
    while changed and tokens:
        changed = False
        for affix in sorted((*grammar.wake, *grammar.filler_before), key=len, reverse=True):
            if affix and tokens[: len(affix)] == affix and len(tokens) > len(affix):
                tokens = tokens[len(affix) :]
                changed = True
                break
        for affix in sorted(grammar.filler_after, key=len, reverse=True):
            if affix and tokens[-len(affix) :] == affix and len(tokens) > len(affix):
                tokens = tokens[: -len(affix)]
                changed = True
                break
    return tokens


def _lookup_destination(rest: tuple[str, ...], index: DestinationIndex) -> str | None:
    names = index.by_form.get(rest) or index.by_written.get(rest)
    if names and len(names) == 1:
        return next(iter(names))
    if names:  # ambiguous spoken form: only an exact written match decides
        exact = index.by_written.get(rest)
        if exact and len(exact) == 1:
            return next(iter(exact))
    return None


def parse_intent(
    text: str, destinations: Sequence[str], grammar: Grammar | None = None
) -> Intent | None:
    """The intent of a spoken or typed command, or ``None`` when it is not one.

    The wake word ("ISANA") and politeness ("please") are optional. A ``navigate`` intent names
    the destination exactly as it appears in ``destinations``; an unknown or ambiguous
    destination rejects the whole command.
    """
    g = grammar or load_grammar()
    tokens = _strip_affixes(normalize_text(text), g)
    if not tokens or tokens in g.wake:
        return None
    commands = _command_index(g)
    action = commands.fixed.get(tokens)
    if action is not None:
        return Intent(action)
    index = destination_index(tuple(destinations), g)
    for before, after in commands.navigate:
        n_before, n_after = len(before), len(after)
        if len(tokens) <= n_before + n_after:
            continue
        if tokens[:n_before] != before or (n_after and tokens[-n_after:] != after):
            continue
        rest = tokens[n_before : len(tokens) - n_after]
        name = _lookup_destination(rest, index)
        if name is not None:
            return Intent("navigate", name)
    return None
