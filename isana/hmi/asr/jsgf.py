"""The command grammar as JSGF for PocketSphinx, and as a phrase list for Vosk.

Both come from the one source (``voices/en/commands.toml`` via :mod:`isana.intent`) plus the
loaded map's destinations, so what the recognizer can hear is exactly what the parser accepts.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence

from isana.intent import ACTIONS, DESTINATION_SLOT, Grammar, destination_forms

__all__ = ["destination_sentences", "grammar_words", "render_jsgf", "vosk_phrases"]

_PLAIN_TOKEN = re.compile(r"^[a-z0-9'.-]+$")
_SLOT = f"<{DESTINATION_SLOT}>"


def _token(word: str) -> str:
    return word if _PLAIN_TOKEN.match(word) else '"' + word.replace('"', "") + '"'


def _alternatives(seqs: Iterable[Sequence[str]]) -> str:
    """The sequences as one JSGF expression, factored as a prefix tree.

    Shared beginnings are said once ("six (zero | oh) one | six hundred ..."), so the search
    keeps one copy of each word where the sequences agree instead of one per sequence: the
    difference between real-time and many times slower for a map's hundreds of forms.
    """
    trie: dict = {}
    for seq in seqs:
        node = trie
        for word in seq:
            node = node.setdefault(word, {})
        node[_END] = {}
    return _render_trie(trie) or "<NULL>"


_END = ""


def _render_trie(node: dict) -> str:
    alts = []
    for word, child in node.items():
        if word == _END:
            continue
        head = word if word == _SLOT else _token(word)
        tail = _render_trie(child)
        alts.append(f"{head} {tail}" if tail else head)
    if not alts:
        return ""
    if _END in node:
        return "[" + " | ".join(alts) + "]"
    return alts[0] if len(alts) == 1 else "(" + " | ".join(alts) + ")"


def destination_sentences(
    grammar: Grammar, destinations: Sequence[str], known: Callable[[str], bool] = lambda _w: True
) -> list[tuple[str, ...]]:
    """Every spoken form of every destination whose words the recognizer can say."""
    out: list[tuple[str, ...]] = []
    for name in destinations:
        for form in destination_forms(name, grammar):
            words = tuple(form.split())
            if words and all(known(w) for w in words):
                out.append(words)
    return list(dict.fromkeys(out))


def grammar_words(grammar: Grammar, destinations: Sequence[str]) -> set[str]:
    """Every word the grammar and the destinations' spoken forms use."""
    words = set(grammar.vocabulary())
    for name in destinations:
        for form in destination_forms(name, grammar):
            words.update(form.split())
    return words


def render_jsgf(
    grammar: Grammar,
    destinations: Sequence[str],
    known: Callable[[str], bool] = lambda _w: True,
    *,
    fillers: bool = True,
    garbage: Sequence[str] = (),
    garbage_weight: float = 0.01,
) -> str:
    """A JSGF grammar: wake word (optional unless ``grammar.wake_required``), politeness, one command.

    With ``garbage`` words (one per phone), a phone loop competes with the commands at weight
    ``garbage_weight``: speech the commands explain worse than a string of phones is decoded as
    garbage and rejected.

    Phrases with a word ``known`` rejects are left out. Without any usable destination the
    ``navigate`` rule is dropped.
    """
    def usable(seq: Sequence[str]) -> bool:
        return all(w == _SLOT or known(w) for w in seq)

    dest = destination_sentences(grammar, destinations, known)
    lines = ["#JSGF V1.0;", "", "grammar isana;", ""]
    rules: list[str] = []
    for action in ACTIONS:
        seqs = [s for s in grammar.sentences(action) if usable(s)]
        if action == "navigate":
            if not dest or not seqs:
                continue
            rules.append(action)
            lines.extend(_navigate_rules(seqs))
            continue
        if seqs:
            rules.append(action)
            lines.append(f"<{action}> = {_alternatives(seqs)};")
    if dest:
        lines.append(f"<{DESTINATION_SLOT}> = {_destination_expression(grammar, dest)};")
    wake = [s for s in grammar.wake if usable(s)]
    before = [s for s in grammar.filler_before if usable(s)] if fillers else []
    after = [s for s in grammar.filler_after if usable(s)] if fillers else []
    parts = []
    if wake:
        lines.append(f"<wake> = {_alternatives(wake)};")
        parts.append("<wake>" if grammar.wake_required else "[<wake>]")
    if before:
        lines.append(f"<before> = {_alternatives(before)};")
        parts.append("[<before>]")
    parts.append("(" + " | ".join(f"<{r}>" for r in rules) + ")")
    if after:
        lines.append(f"<after> = {_alternatives(after)};")
        parts.append("[<after>]")
    lines.append("")
    if garbage:
        lines.append(f"<garbage> = ({' | '.join(garbage)})+;")
        lines.append(f"public <command> = /1/ ({' '.join(parts)}) | /{garbage_weight:g}/ <garbage>;")
    else:
        lines.append("public <command> = " + " ".join(parts) + ";")
    return "\n".join(lines) + "\n"


def _navigate_rules(seqs: Sequence[Sequence[str]]) -> list[str]:
    """``<navigate>`` with ``<destination>`` referenced once per distinct ending.

    A JSGF rule reference is copied into the search graph at each use, so "take me to", "go to"
    ... each followed by the whole destination list would multiply the graph by their number.
    """
    by_tail: dict[tuple[str, ...], list[tuple[str, ...]]] = {}
    for seq in seqs:
        i = list(seq).index(_SLOT)
        by_tail.setdefault(tuple(seq[i + 1 :]), []).append(tuple(seq[:i]))
    lines = []
    parts = []
    for k, (tail, heads) in enumerate(by_tail.items()):
        lead = f"<navigate_lead_{k}>"
        lines.append(f"{lead} = {_alternatives(heads)};")
        parts.append(" ".join([lead, _SLOT, *(_token(w) for w in tail)]))
    lines.append("<navigate> = " + " | ".join(parts) + ";")
    return lines


def _destination_expression(grammar: Grammar, forms: Sequence[tuple[str, ...]]) -> str:
    """All destination forms, with a leading "room"/"the" said once as an optional word."""
    all_forms = set(forms)
    prefixes = set(grammar.room_words) | {grammar.article}
    groups: dict[str | None, list[tuple[str, ...]]] = {}
    covered: set[tuple[str, ...]] = set()
    for form in forms:
        if len(form) > 1 and form[0] in prefixes and form[1:] in all_forms:
            groups.setdefault(form[0], []).append(form[1:])
            covered.add(form)
            covered.add(form[1:])
    rest = [f for f in forms if f not in covered]
    parts = [f"[{_token(word)}] {_alternatives(group)}" for word, group in groups.items() if word]
    if rest:
        parts.append(_alternatives(rest))
    return " | ".join(parts)


def vosk_phrases(
    grammar: Grammar,
    destinations: Sequence[str],
    wake: bool = True,
    unknown: bool = True,
    known: Callable[[str], bool] = lambda _w: True,
) -> list[str]:
    """The grammar spelled out as phrases for ``KaldiRecognizer(model, rate, json.dumps(list))``.

    Fillers are left out (they would multiply the list); the wake word is an optional prefix
    (every phrase's, when ``grammar.wake_required``);
    ``"[unk]"`` lets Vosk say "something else" so out-of-grammar speech is rejected. Phrases
    with a word ``known`` rejects (not in the model's vocabulary) are left out.
    """
    dest = [" ".join(d) for d in destination_sentences(grammar, destinations, known)]
    base: list[str] = []
    for action in ACTIONS:
        for seq in grammar.sentences(action):
            if not all(w == _SLOT or known(w) for w in seq):
                continue
            if _SLOT in seq:
                i = seq.index(_SLOT)
                head, tail = " ".join(seq[:i]), " ".join(seq[i + 1 :])
                base.extend(" ".join(p for p in (head, d, tail) if p) for d in dest)
            else:
                base.append(" ".join(seq))
    phrases = [] if grammar.wake_required and grammar.wake else list(base)
    if wake or grammar.wake_required:
        for w in grammar.wake[:1]:
            phrases.extend(" ".join((*w, p)) for p in base)
    if unknown:
        phrases.append("[unk]")
    return list(dict.fromkeys(phrases))
