"""The command grammar: phrase syntax, the grammar file (``voices/<lang>/commands.toml``), actions.

One source for typed and spoken commands: :mod:`isana.intent.parse` reads it, :mod:`isana.hmi.asr`
renders it to JSGF for PocketSphinx and to a phrase list for Vosk.
"""

from __future__ import annotations

import itertools
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from isana.errors import InputFileError
from isana.resources import VOICES_DIR

__all__ = [
    "ACTIONS",
    "Alternatives",
    "DEFAULT_GRAMMAR_PATH",
    "DESTINATION_SLOT",
    "Grammar",
    "Node",
    "Optional",
    "Sequence_",
    "Slot",
    "Word",
    "expand",
    "load_grammar",
    "parse_phrase",
    "unique_sequences",
]

#: The actions of CONTRACT.md (`isana asr`), in its order, then the additions it allows (connectors).
ACTIONS: tuple[str, ...] = (
    "navigate",
    "where_am_i",
    "whats_around",
    "how_far",
    "repeat",
    "stop",
    "cancel",
    "confirm",
    "reset",
    "louder",
    "quieter",
    "help",
    "ride_up",
    "ride_down",
)

#: The grammar source shipped with the repository.
DEFAULT_GRAMMAR_PATH = VOICES_DIR / "en" / "commands.toml"

#: The slot name of a destination inside a phrase.
DESTINATION_SLOT = "destination"


# --------------------------------------------------------------------------- phrase syntax


@dataclass(frozen=True, slots=True)
class Word:
    """One spoken word."""

    text: str


@dataclass(frozen=True, slots=True)
class Slot:
    """A place-holder filled at run time (``<destination>``)."""

    name: str


@dataclass(frozen=True, slots=True)
class Sequence_:
    """Items said one after the other (the underscore keeps ``collections.abc.Sequence`` free)."""

    items: tuple[Node, ...]


@dataclass(frozen=True, slots=True)
class Alternatives:
    """Exactly one of the options."""

    options: tuple[Sequence_, ...]


@dataclass(frozen=True, slots=True)
class Optional:
    """Said or left out."""

    body: Alternatives


Node = Word | Slot | Sequence_ | Alternatives | Optional

#: Words are letters of any script (Hangul for voices/ko), digits, apostrophes, dots and hyphens.
_TOKEN_RE = re.compile(r"\s*(\[|\]|\(|\)|\||<[a-z_]+>|[^\W_][\w'.-]*|'[\w'.-]+)")


def parse_phrase(text: str) -> Sequence_:
    """Parse one phrase of the grammar syntax (words, ``[opt]``, ``(a | b)``, ``<slot>``).

    Raises:
        ValueError: the phrase is malformed (the message quotes it and says where).
    """
    tokens: list[str] = []
    pos = 0
    stripped = text.strip()
    while pos < len(stripped):
        match = _TOKEN_RE.match(stripped, pos)
        if match is None:
            raise ValueError(f"phrase {text!r}: unexpected character at {stripped[pos:]!r}")
        tokens.append(match.group(1))
        pos = match.end()
    if not tokens:
        raise ValueError("empty phrase")

    def parse_alternatives(i: int, closer: str | None) -> tuple[Alternatives, int]:
        options: list[Sequence_] = []
        items: list[Node] = []
        while i < len(tokens):
            tok = tokens[i]
            if tok == "|":
                if not items:
                    raise ValueError(f"phrase {text!r}: empty alternative before '|'")
                options.append(Sequence_(tuple(items)))
                items = []
                i += 1
            elif tok in ")]":
                if tok != closer:
                    raise ValueError(f"phrase {text!r}: unmatched {tok!r}")
                break
            elif tok in "([":
                inner, i = parse_alternatives(i + 1, ")" if tok == "(" else "]")
                items.append(Optional(inner) if tok == "[" else inner)
                i += 1  # the closer
            elif tok.startswith("<"):
                items.append(Slot(tok[1:-1]))
                i += 1
            else:
                items.append(Word(tok))
                i += 1
        else:
            if closer is not None:
                raise ValueError(f"phrase {text!r}: missing {closer!r}")
        if not items:
            raise ValueError(f"phrase {text!r}: empty alternative")
        options.append(Sequence_(tuple(items)))
        return Alternatives(tuple(options)), i

    top, end = parse_alternatives(0, None)
    if end != len(tokens):
        raise ValueError(f"phrase {text!r}: unmatched {tokens[end]!r}")
    if len(top.options) == 1:
        return top.options[0]
    return Sequence_((top,))


def expand(node: Node) -> list[tuple[str, ...]]:
    """Every word sequence a phrase node allows; a slot stays as ``"<name>"``."""
    if isinstance(node, Word):
        return [(node.text,)]
    if isinstance(node, Slot):
        return [(f"<{node.name}>",)]
    if isinstance(node, Optional):
        return [(), *expand(node.body)]
    if isinstance(node, Alternatives):
        out: list[tuple[str, ...]] = []
        for option in node.options:
            out.extend(expand(option))
        return unique_sequences(out)
    parts = [expand(item) for item in node.items]
    combos = itertools.product(*parts)
    return unique_sequences(tuple(itertools.chain.from_iterable(combo)) for combo in combos)


def unique_sequences(seqs: Iterable[tuple[str, ...]]) -> list[tuple[str, ...]]:
    """The sequences in their first order, each once."""
    return list(dict.fromkeys(seqs))


# --------------------------------------------------------------------------- the grammar


@dataclass(frozen=True, eq=False)
class Grammar:
    """The command grammar: wake words, fillers, phrases per action, destination rules.

    Compared and hashed by identity (it is loaded once and cached).
    """

    path: Path
    wake: tuple[tuple[str, ...], ...]
    filler_before: tuple[tuple[str, ...], ...]
    filler_after: tuple[tuple[str, ...], ...]
    actions: Mapping[str, tuple[Sequence_, ...]]
    room_words: tuple[str, ...] = ("room",)
    article: str = "the"
    synonyms: Mapping[str, tuple[tuple[str, ...], ...]] = field(default_factory=dict)
    abbreviations: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    letters: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    pronunciations: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    #: Spoken digits 0..9 (``[numbers] digits``), for languages read digit by digit; () = English.
    digits: tuple[tuple[str, ...], ...] = ()
    #: Words said after a room number (Korean "호"), optional.
    room_suffixes: tuple[str, ...] = ()
    #: Unit words for 10, 100, 1000 (``[numbers] units``): numbers also read by place value.
    units: tuple[str, ...] = ()
    #: Recognizers hear a command only after a wake word ("isana, where am i"): hands-free
    #: listening, where most of what the microphone hears is conversation (:mod:`isana.hmi.asr.wake`).
    wake_required: bool = False

    def sentences(self, action: str) -> list[tuple[str, ...]]:
        """Every word sequence of one action (``<destination>`` left as a slot)."""
        out: list[tuple[str, ...]] = []
        for phrase in self.actions[action]:
            out.extend(expand(phrase))
        return unique_sequences(out)

    def vocabulary(self) -> set[str]:
        """Every word the fixed part of the grammar uses (destinations excluded)."""
        words: set[str] = set()
        for seqs in (self.wake, self.filler_before, self.filler_after):
            for seq in seqs:
                words.update(seq)
        for action in self.actions:
            for seq in self.sentences(action):
                words.update(w for w in seq if not w.startswith("<"))
        return words


def load_grammar(path: str | Path | None = None) -> Grammar:
    """Read a grammar source (default ``voices/en/commands.toml``).

    Raises:
        InputFileError: the file is missing, not TOML, lacks an action of :data:`ACTIONS`,
            or has a malformed phrase (the message names the file and the phrase).
    """
    if path is None:
        return _default_grammar()
    return _load_grammar(Path(path))


@lru_cache(maxsize=1)
def _default_grammar() -> Grammar:
    return _load_grammar(DEFAULT_GRAMMAR_PATH)


def _load_grammar(path: Path) -> Grammar:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError(
            f"{path}: command grammar not found; expected voices/en/commands.toml from the ISANA source tree"
        ) from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputFileError(f"{path}: cannot read the command grammar ({err})") from None
    except tomllib.TOMLDecodeError as err:
        raise InputFileError(f"{path}: not valid TOML ({err}); fix the command grammar") from None

    def seqs(values: object, where: str) -> tuple[tuple[str, ...], ...]:
        if not isinstance(values, list) or not all(isinstance(v, str) for v in values):
            raise InputFileError(f"{path}: {where} must be a list of strings")
        return tuple(tuple(v.lower().split()) for v in values)

    actions_raw = data.get("actions")
    if not isinstance(actions_raw, dict):
        raise InputFileError(f"{path}: no [actions] table; expected one list of phrases per action")
    missing = [a for a in ACTIONS if a not in actions_raw]
    unknown = sorted(set(actions_raw) - set(ACTIONS))
    if missing or unknown:
        raise InputFileError(
            f"{path}: [actions] must list exactly {list(ACTIONS)}; missing {missing}, unknown {unknown}"
        )
    actions: dict[str, tuple[Sequence_, ...]] = {}
    for action in ACTIONS:
        phrases = actions_raw[action]
        if not isinstance(phrases, list) or not phrases or not all(isinstance(p, str) for p in phrases):
            raise InputFileError(f"{path}: actions.{action} must be a non-empty list of phrases")
        parsed = []
        for phrase in phrases:
            try:
                parsed.append(parse_phrase(phrase.lower()))
            except ValueError as err:
                raise InputFileError(f"{path}: actions.{action}: {err}") from None
        actions[action] = tuple(parsed)
        slots = {w for seq in itertools.chain.from_iterable(expand(p) for p in parsed) for w in seq
                 if w.startswith("<")}
        allowed = {f"<{DESTINATION_SLOT}>"} if action == "navigate" else set()
        if slots - allowed:
            raise InputFileError(f"{path}: actions.{action}: unknown slot(s) {sorted(slots - allowed)}")
    navigate_without_slot = [
        " ".join(seq) for seq in itertools.chain.from_iterable(expand(p) for p in actions["navigate"])
        if f"<{DESTINATION_SLOT}>" not in seq
    ]
    if navigate_without_slot:
        raise InputFileError(
            f"{path}: actions.navigate: every phrase needs <destination>; "
            f"{navigate_without_slot[0]!r} has none"
        )

    wake = data.get("wake", {})
    filler = data.get("filler", {})
    return Grammar(
        path=path,
        wake=seqs(wake.get("words", ["isana"]), "wake.words"),
        filler_before=seqs(filler.get("before", []), "filler.before"),
        filler_after=seqs(filler.get("after", []), "filler.after"),
        actions=actions,
        digits=_digit_words(data.get("numbers", {}).get("digits", []), path),
        units=tuple(str(u).lower() for u in data.get("numbers", {}).get("units", [])),
        **_destination_rules(data),
    )


def _destination_rules(data: Mapping[str, Any]) -> dict[str, Any]:
    """The ``[destinations]`` and ``[pronunciations]`` tables as :class:`Grammar` fields."""
    dest = data.get("destinations", {})
    synonyms: dict[str, tuple[tuple[str, ...], ...]] = {}
    for group in dest.get("synonyms", []):
        forms = tuple(tuple(g.lower().split()) for g in group)
        for form in forms:
            if len(form) == 1:
                synonyms[form[0]] = forms
    pronunciations: dict[str, tuple[str, ...]] = {}
    for word, prons in data.get("pronunciations", {}).items():
        listed = [prons] if isinstance(prons, str) else prons
        pronunciations[word.lower()] = tuple(p.upper() for p in listed)
    return {
        "room_words": tuple(w.lower() for w in dest.get("room_words", ["room"])),
        "article": str(dest.get("article", "the")).lower(),
        "synonyms": synonyms,
        "abbreviations": _word_table(dest.get("abbreviations", {})),
        "letters": _word_table(dest.get("letters", {})),
        "pronunciations": pronunciations,
        "room_suffixes": tuple(w.lower() for w in dest.get("room_suffixes", [])),
    }


def _word_table(table: Mapping[str, str]) -> dict[str, tuple[str, ...]]:
    return {k.lower(): tuple(v.lower().split()) for k, v in table.items()}


def _digit_words(raw: object, path: Path) -> tuple[tuple[str, ...], ...]:
    """``[numbers] digits``: ten entries, each a word or a list of words (alternatives)."""
    if raw == []:
        return ()
    if not isinstance(raw, list) or len(raw) != 10:
        raise InputFileError(f"{path}: numbers.digits must list the words for 0..9 (ten entries)")
    out = []
    for entry in raw:
        words = [entry] if isinstance(entry, str) else entry
        if not isinstance(words, list) or not words or not all(isinstance(w, str) and w for w in words):
            raise InputFileError(f"{path}: numbers.digits: each entry is a word or a list of words")
        out.append(tuple(w.lower() for w in words))
    return tuple(out)
