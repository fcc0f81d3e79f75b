"""Text → intent, in one place: spoken (ASR) and typed (plain console) phrases alike.

The grammar comes from ``voices/en/commands.toml`` (the one source, also rendered to JSGF for
PocketSphinx and to a phrase list for Vosk by :mod:`isana.hmi.asr`). Destinations are the loaded
map's own names; :func:`destination_forms` says how people and synthetic voices speak each one
("six oh one", "six hundred and one", "the elevator" ...). Parsing is pure and deterministic:
anything that is not a command of the grammar is rejected (``None``), never guessed.
"""

from __future__ import annotations

import itertools
import re
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from isana.errors import InputFileError
from isana.resources import VOICES_DIR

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

#: The actions of CONTRACT.md (`isana asr`), in its order.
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
)

#: The grammar source shipped with the repository.
DEFAULT_GRAMMAR_PATH = VOICES_DIR / "en" / "commands.toml"

#: The slot name of a destination inside a phrase.
DESTINATION_SLOT = "destination"

#: Most spoken forms kept per destination name (bounds the grammar for names with many numbers).
MAX_FORMS_PER_NAME = 96


@dataclass(frozen=True, slots=True)
class Intent:
    """What the user asked for: one of :data:`ACTIONS`, plus the destination of ``navigate``.

    ``destination`` is the map's own name for the place (as given to :func:`parse_intent`).
    """

    action: str
    destination: str | None = None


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

_TOKEN_RE = re.compile(r"\s*(\[|\]|\(|\)|\||<[a-z_]+>|[a-z0-9'][a-z0-9'.-]*)")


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
        return _unique(out)
    parts = [expand(item) for item in node.items]
    return _unique(tuple(itertools.chain.from_iterable(combo)) for combo in itertools.product(*parts))


def _unique(seqs: Iterable[tuple[str, ...]]) -> list[tuple[str, ...]]:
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

    def sentences(self, action: str) -> list[tuple[str, ...]]:
        """Every word sequence of one action (``<destination>`` left as a slot)."""
        out: list[tuple[str, ...]] = []
        for phrase in self.actions[action]:
            out.extend(expand(phrase))
        return _unique(out)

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
    dest = data.get("destinations", {})
    synonyms: dict[str, tuple[tuple[str, ...], ...]] = {}
    for group in dest.get("synonyms", []):
        forms = tuple(tuple(g.lower().split()) for g in group)
        for form in forms:
            if len(form) == 1:
                synonyms[form[0]] = forms
    abbreviations = {k.lower(): tuple(v.lower().split()) for k, v in dest.get("abbreviations", {}).items()}
    letters = {k.lower(): tuple(v.lower().split()) for k, v in dest.get("letters", {}).items()}
    pronunciations: dict[str, tuple[str, ...]] = {}
    for word, prons in data.get("pronunciations", {}).items():
        listed = [prons] if isinstance(prons, str) else prons
        pronunciations[word.lower()] = tuple(p.upper() for p in listed)
    return Grammar(
        path=path,
        wake=seqs(wake.get("words", ["isana"]), "wake.words"),
        filler_before=seqs(filler.get("before", []), "filler.before"),
        filler_after=seqs(filler.get("after", []), "filler.after"),
        actions=actions,
        room_words=tuple(w.lower() for w in dest.get("room_words", ["room"])),
        article=str(dest.get("article", "the")).lower(),
        synonyms=synonyms,
        abbreviations=abbreviations,
        letters=letters,
        pronunciations=pronunciations,
    )


# --------------------------------------------------------------------------- numbers

_ONES = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
_TEENS = ("ten", "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen",
          "eighteen", "nineteen")
_TENS = ("", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety")


def _two_digit_words(n: int) -> tuple[str, ...]:
    """10..99 (or 1..9) as one says it: "twelve", "forty", "forty two"."""
    if n < 10:
        return (_ONES[n],)
    if n < 20:
        return (_TEENS[n - 10],)
    tens, ones = divmod(n, 10)
    return (_TENS[tens],) if ones == 0 else (_TENS[tens], _ONES[ones])


def _digit_by_digit(digits: str) -> list[tuple[str, ...]]:
    """"601" → "six zero one", "six oh one" (every zero as "zero" or "oh")."""
    options = [("zero", "oh") if d == "0" else (_ONES[int(d)],) for d in digits]
    return [tuple(combo) for combo in itertools.product(*options)]


def _pair_forms(digits: str) -> list[tuple[str, ...]]:
    """A two-digit group after a leading group: "12" → "twelve", "05" → "oh five"."""
    n = int(digits)
    if digits[0] == "0":
        return [("oh", _ONES[n]), ("zero", _ONES[n])] if n else [("hundred",)]
    return [_two_digit_words(n)]


def number_forms(digits: str) -> list[tuple[str, ...]]:
    """Every common way to say a run of digits in a room or place name.

    ``"601"`` → "six zero one", "six oh one", "six hundred one", "six hundred and one";
    ``"612"`` → also "six twelve"; ``"1203"`` → "twelve oh three", "one thousand two hundred three"...
    The first form is the digit-by-digit one with "zero".
    """
    if not digits.isdigit():
        raise ValueError(f"not a run of digits: {digits!r}")
    forms: list[tuple[str, ...]] = list(_digit_by_digit(digits))
    n = int(digits)
    if digits[0] == "0" and len(digits) > 1:
        return _unique(forms)  # "007": said digit by digit only
    if len(digits) == 2:
        forms.insert(0, _two_digit_words(n))
    elif len(digits) == 3:
        hundreds, rest = divmod(n, 100)
        head = (_ONES[hundreds],)
        if rest == 0:
            forms.append((*head, "hundred"))
        else:
            rest_words = _two_digit_words(rest)
            forms.append((*head, "hundred", *rest_words))
            forms.append((*head, "hundred", "and", *rest_words))
            if rest >= 10:
                forms.append((*head, *rest_words))  # "six twelve", "six forty"
    elif len(digits) == 4:
        high, low = divmod(n, 100)
        high_words = _two_digit_words(high)
        if low == 0:
            forms.append((*high_words, "hundred"))  # "fifteen hundred"
        else:
            for low_words in _pair_forms(digits[2:]):
                forms.append((*high_words, *low_words))  # "twelve oh three", "twelve forty"
        thousands, rest = divmod(n, 1000)
        hundreds, last = divmod(rest, 100)
        words: tuple[str, ...] = (_ONES[thousands], "thousand")
        if hundreds:
            words = (*words, _ONES[hundreds], "hundred")
        if last:
            forms.append((*words, *_two_digit_words(last)))
            forms.append((*words, "and", *_two_digit_words(last)))
        else:
            forms.append(words)
    return _unique(forms)


# --------------------------------------------------------------------------- destinations

_SPLIT_RE = re.compile(r"[^a-z0-9']+")
_ALNUM_RE = re.compile(r"[a-z']+|[0-9]+")


def normalize_text(text: str) -> tuple[str, ...]:
    """Lower-case word tokens; punctuation dropped, letters and digits split ("E15-344" → e 15 344)."""
    lowered = text.lower().replace("\u2019", "'").replace("\u2018", "'")
    tokens: list[str] = []
    for chunk in _SPLIT_RE.split(lowered):
        for found in _ALNUM_RE.findall(chunk):
            tok = found.strip("'")
            if tok:
                tokens.append(tok)
    return tuple(tokens)


def _name_chunks(name: str) -> list[tuple[str, bool]]:
    """(token, was_upper_acronym) for each token of a destination name."""
    out: list[tuple[str, bool]] = []
    raw = re.split(r"[^A-Za-z0-9'&+]+", name.replace("\u2019", "'"))
    for piece in raw:
        for found in re.findall(r"[A-Za-z']+|[0-9]+|&|\+", piece):
            tok = found.strip("'")
            if not tok:
                continue
            acronym = tok.isalpha() and tok.isupper() and 2 <= len(tok) <= 4
            out.append((tok.lower(), acronym))
    return out


def _token_forms(token: str, acronym: bool, grammar: Grammar) -> list[tuple[str, ...]]:
    if token.isdigit():
        return number_forms(token)
    if token in grammar.abbreviations:
        token = " ".join(grammar.abbreviations[token])
        if " " in token:
            return [tuple(token.split())]
    if len(token) == 1 and token.isalpha():
        return [grammar.letters.get(token, (token,))]
    forms: list[tuple[str, ...]] = []
    forms.extend(grammar.synonyms.get(token, ((token,),)))
    if acronym:
        forms.append(tuple(grammar.letters.get(ch, (ch,))[0] for ch in token))
    return _unique(forms)


def _spoken_forms(name: str, grammar: Grammar) -> list[tuple[str, ...]]:
    chunks = _name_chunks(name)
    if not chunks:
        return []
    first = chunks[0][0]
    prefixes: list[tuple[str, ...]]
    if first in grammar.room_words or first == grammar.article:
        chunks = chunks[1:]
        prefixes = [(first,), ()] if chunks else [(first,)]
        if not chunks:
            chunks = [(first, False)]
            prefixes = [()]
    elif first.isdigit():
        prefixes = [(), *((w,) for w in grammar.room_words)]
    elif first.isalpha() and len(first) > 1:
        prefixes = [(), (grammar.article,)]
    else:  # "E15 344", "B-2": no article
        prefixes = [()]
    per_token = [_token_forms(tok, acronym, grammar) for tok, acronym in chunks]
    forms: list[tuple[str, ...]] = []
    for combo in itertools.product(*per_token):
        body = tuple(itertools.chain.from_iterable(combo))
        for prefix in prefixes:
            forms.append((*prefix, *body))
            if len(forms) >= MAX_FORMS_PER_NAME * len(prefixes):
                break
        if len(forms) >= MAX_FORMS_PER_NAME * len(prefixes):
            break
    return _unique(forms)


def destination_forms(name: str, grammar: Grammar | None = None) -> list[str]:
    """Every spoken form of a destination name, most canonical first.

    ``"601"`` → "six zero one", "room six zero one", "six oh one", "six hundred and one" ...;
    ``"Elevator"`` → "elevator", "the elevator", "lift" ...; ``"E15 344"`` → "e fifteen three four four" ...
    """
    g = grammar or load_grammar()
    return [" ".join(form) for form in _spoken_forms(name, g)]


def _written_forms(name: str, grammar: Grammar) -> list[tuple[str, ...]]:
    """How a name is typed: its own tokens, with and without "room"/"the"."""
    tokens = normalize_text(name)
    if not tokens:
        return []
    forms = [tokens]
    if tokens[0] in grammar.room_words or tokens[0] == grammar.article:
        if len(tokens) > 1:
            forms.append(tokens[1:])
    elif tokens[0].isdigit():
        forms.extend((w, *tokens) for w in grammar.room_words)
    elif tokens[0].isalpha() and len(tokens[0]) > 1:
        forms.append((grammar.article, *tokens))
    return forms


@dataclass(frozen=True)
class _DestinationIndex:
    by_form: Mapping[tuple[str, ...], frozenset[str]]
    by_written: Mapping[tuple[str, ...], frozenset[str]]


@lru_cache(maxsize=16)
def _destination_index(destinations: tuple[str, ...], grammar: Grammar) -> _DestinationIndex:
    by_form: dict[tuple[str, ...], set[str]] = {}
    by_written: dict[tuple[str, ...], set[str]] = {}
    for name in destinations:
        for form in _spoken_forms(name, grammar):
            by_form.setdefault(form, set()).add(name)
        for form in _written_forms(name, grammar):
            by_written.setdefault(form, set()).add(name)
    return _DestinationIndex(
        by_form={k: frozenset(v) for k, v in by_form.items()},
        by_written={k: frozenset(v) for k, v in by_written.items()},
    )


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


def _lookup_destination(rest: tuple[str, ...], index: _DestinationIndex) -> str | None:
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
    index = _destination_index(tuple(destinations), g)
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
