"""Text → intent, in one place: spoken (ASR) and typed (plain console) phrases alike.

The grammar comes from ``voices/en/commands.toml`` (the one source, also rendered to JSGF for
PocketSphinx and to a phrase list for Vosk by :mod:`isana.hmi.asr`). Destinations are the loaded
map's own names; :func:`destination_forms` says how people and synthetic voices speak each one
("six oh one", "six hundred and one", "the elevator" ...). Parsing is pure and deterministic:
anything that is not a command of the grammar is rejected (``None``), never guessed.

Modules: :mod:`~isana.intent.grammar` (phrase syntax, grammar file), :mod:`~isana.intent.numbers`
(spoken numbers), :mod:`~isana.intent.names` (destination forms), :mod:`~isana.intent.parse`.
"""

from __future__ import annotations

from isana.intent.grammar import (
    ACTIONS,
    DEFAULT_GRAMMAR_PATH,
    DESTINATION_SLOT,
    Alternatives,
    Grammar,
    Optional,
    Sequence_,
    Slot,
    Word,
    expand,
    load_grammar,
    parse_phrase,
)
from isana.intent.names import destination_forms, normalize_text
from isana.intent.numbers import number_forms
from isana.intent.parse import Intent, parse_intent

__all__ = [
    "ACTIONS",
    "Alternatives",
    "DEFAULT_GRAMMAR_PATH",
    "DESTINATION_SLOT",
    "Grammar",
    "Intent",
    "Optional",
    "Sequence_",
    "Slot",
    "Word",
    "destination_forms",
    "expand",
    "load_grammar",
    "normalize_text",
    "number_forms",
    "parse_intent",
    "parse_phrase",
]
