"""Pronunciations for words the PocketSphinx dictionary lacks: espeak-ng IPA → CMU ARPABET.

Map names hold words no dictionary knows ("Isana", "Kaplan", "Marshak"). espeak-ng's letter-to-
sound rules give their IPA; this module maps it to the 39 phones of the bundled en-us model.
"""

from __future__ import annotations

import shutil
import subprocess
import unicodedata
from collections.abc import Iterable

__all__ = ["ARPABET", "arpabet_from_ipa", "espeak_pronunciations"]

#: The phone set of the bundled en-us acoustic model (stress-free CMU ARPABET).
ARPABET = frozenset((
    "AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY", "F", "G", "HH", "IH",
    "IY", "JH", "K", "L", "M", "N", "NG", "OW", "OY", "P", "R", "S", "SH", "T", "TH", "UH", "UW", "V",
    "W", "Y", "Z", "ZH",
))

# Longest sequences first; the values are ARPABET phones.
_IPA_TO_ARPABET: tuple[tuple[str, str], ...] = tuple(
    sorted(
        {
            "aɪə": "AY ER", "aɪ": "AY", "aʊ": "AW", "eɪ": "EY", "oʊ": "OW", "əʊ": "OW", "ɔɪ": "OY",
            "ɪə": "IH R", "eə": "EH R", "ʊə": "UH R", "ɑːɹ": "AA R", "ɔːɹ": "AO R", "ɜːɹ": "ER",
            "ɚ": "ER", "ɝ": "ER", "ɜː": "ER", "ɜ": "ER", "əl": "AH L",
            "tʃ": "CH", "dʒ": "JH", "ʧ": "CH", "ʤ": "JH",
            "iː": "IY", "i": "IY", "ɪ": "IH", "ɨ": "IH", "e": "EH", "ɛ": "EH", "æ": "AE", "a": "AE",
            "ɐ": "AH", "ʌ": "AH", "ə": "AH", "ᵻ": "IH", "ɑː": "AA", "ɑ": "AA", "ɒ": "AA", "ɔː": "AO",
            "ɔ": "AO", "o": "OW", "uː": "UW", "u": "UW", "ʊ": "UH", "ɾ": "T", "ʔ": "T",
            "b": "B", "d": "D", "ð": "DH", "f": "F", "ɡ": "G", "g": "G", "h": "HH", "j": "Y",
            "k": "K", "l": "L", "ɫ": "L", "m": "M", "n": "N", "ŋ": "NG", "p": "P", "ɹ": "R", "r": "R",
            "s": "S", "ʃ": "SH", "t": "T", "θ": "TH", "v": "V", "w": "W", "z": "Z", "ʒ": "ZH",
            "x": "HH", "ç": "HH",
        }.items(),
        key=lambda kv: -len(kv[0]),
    )
)
_IGNORED = set("ˈˌː.‿-_ ") | {"\u0303", "\u0329", "\u032f"}


def arpabet_from_ipa(ipa: str) -> str | None:
    """ARPABET for one word's IPA ("ɪsˈɑːnə" → "IH S AA N AH"); None if a symbol is unknown."""
    text = unicodedata.normalize("NFC", ipa.strip())
    phones: list[str] = []
    i = 0
    while i < len(text):
        for ipa_seq, arpa in _IPA_TO_ARPABET:
            if text.startswith(ipa_seq, i):
                phones.extend(arpa.split())
                i += len(ipa_seq)
                break
        else:
            if text[i] in _IGNORED:
                i += 1
                continue
            return None
    return " ".join(phones) if phones else None


def espeak_pronunciations(words: Iterable[str], voice: str = "en-us") -> dict[str, str]:
    """ARPABET pronunciations from espeak-ng for each word it can say; {} without espeak-ng."""
    todo = sorted({w for w in words if w and all(ch.isalpha() or ch == "'" for ch in w)})
    exe = shutil.which("espeak-ng") or shutil.which("espeak")
    if not todo or exe is None:
        return {}
    try:
        proc = subprocess.run(
            [exe, "-q", "--ipa", "-v", voice, "--sep= "],
            input="\n".join(todo),
            capture_output=True,
            text=True,
            timeout=20,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return {}
    lines = [line.strip() for line in proc.stdout.splitlines() if line.strip()]
    if proc.returncode != 0 or len(lines) != len(todo):
        # Fall back to one call per word: espeak-ng may merge or split lines.
        return {w: p for w in todo if (p := _one_word(exe, w, voice))}
    out: dict[str, str] = {}
    for word, ipa in zip(todo, lines):
        pron = arpabet_from_ipa(ipa.replace(" ", ""))
        if pron:
            out[word] = pron
    return out


def _one_word(exe: str, word: str, voice: str) -> str | None:
    try:
        proc = subprocess.run(
            [exe, "-q", "--ipa", "-v", voice, word], capture_output=True, text=True, timeout=10, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return arpabet_from_ipa(proc.stdout.replace(" ", "").strip()) if proc.returncode == 0 else None
