"""Destination names → their spoken and written forms, and the index the parser looks them up in."""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

from isana.intent.grammar import Grammar, load_grammar, unique_sequences
from isana.intent.numbers import digit_forms, number_forms, place_value_forms

__all__ = ["DestinationIndex", "MAX_FORMS_PER_NAME", "destination_forms", "destination_index",
           "normalize_text", "spoken_forms"]

#: Most spoken forms kept per destination name (bounds the grammar for names with many numbers).
MAX_FORMS_PER_NAME = 96


_SPLIT_RE = re.compile(r"[^\w']+")
_ALNUM_RE = re.compile(r"(?:[^\W\d_]|')+|[0-9]+")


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
        if not grammar.digits:
            return number_forms(token)
        return unique_sequences(digit_forms(token, grammar.digits)
                                + place_value_forms(token, grammar.digits, grammar.units))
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
    return unique_sequences(forms)


def spoken_forms(name: str, grammar: Grammar) -> list[tuple[str, ...]]:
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
    elif first.isalpha() and len(first) > 1 and grammar.article:
        prefixes = [(), (grammar.article,)]
    else:  # "E15 344", "B-2": no article
        prefixes = [()]
    per_token = [_token_forms(tok, acronym, grammar) for tok, acronym in chunks]
    forms: list[tuple[str, ...]] = []
    for combo in itertools.product(*per_token):
        body = tuple(itertools.chain.from_iterable(combo))
        for prefix in prefixes:
            forms.append((*prefix, *body))
            if first.isdigit() and not prefix:
                forms.extend((*body, w) for w in grammar.room_suffixes)
            if len(forms) >= MAX_FORMS_PER_NAME * len(prefixes):
                break
        if len(forms) >= MAX_FORMS_PER_NAME * len(prefixes):
            break
    return unique_sequences(forms)


def destination_forms(name: str, grammar: Grammar | None = None) -> list[str]:
    """Every spoken form of a destination name, most canonical first.

    ``"601"`` → "six zero one", "room six zero one", "six oh one", "six hundred and one" ...;
    ``"Elevator"`` → "elevator", "the elevator", "lift" ...; ``"E15 344"`` → "e fifteen three four four" ...
    """
    g = grammar or load_grammar()
    return [" ".join(form) for form in spoken_forms(name, g)]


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
    elif tokens[0].isalpha() and len(tokens[0]) > 1 and grammar.article:
        forms.append((grammar.article, *tokens))
    return forms


@dataclass(frozen=True)
class DestinationIndex:
    by_form: Mapping[tuple[str, ...], frozenset[str]]
    by_written: Mapping[tuple[str, ...], frozenset[str]]


@lru_cache(maxsize=16)
def destination_index(destinations: tuple[str, ...], grammar: Grammar) -> DestinationIndex:
    by_form: dict[tuple[str, ...], set[str]] = {}
    by_written: dict[tuple[str, ...], set[str]] = {}
    for name in destinations:
        for form in spoken_forms(name, grammar):
            by_form.setdefault(form, set()).add(name)
        for form in _written_forms(name, grammar):
            by_written.setdefault(form, set()).add(name)
    return DestinationIndex(
        by_form={k: frozenset(v) for k, v in by_form.items()},
        by_written={k: frozenset(v) for k, v in by_written.items()},
    )
