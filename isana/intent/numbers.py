"""Numbers in place names as people say them: "601" → "six oh one", "six hundred and one" ..."""

from __future__ import annotations

import itertools

from isana.intent.grammar import unique_sequences

__all__ = ["digit_forms", "number_forms", "place_value_forms"]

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
        return unique_sequences(forms)  # "007": said digit by digit only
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
    return unique_sequences(forms)


def digit_forms(digits: str, words: tuple[tuple[str, ...], ...]) -> list[tuple[str, ...]]:
    """A run of digits read one by one with a language's digit words (``words[d]``: alternatives).

    Korean room numbers: "601" → "육 공 일", "육 영 일". At most 16 combinations.
    """
    if not digits.isdigit():
        raise ValueError(f"not a run of digits: {digits!r}")
    options = [words[int(d)] for d in digits]
    return unique_sequences(itertools.islice((tuple(c) for c in itertools.product(*options)), 16))


def place_value_forms(
    digits: str, words: tuple[tuple[str, ...], ...], units: tuple[str, ...]
) -> list[tuple[str, ...]]:
    """A number read by place value with a language's digit and unit words (``units``: 10, 100, ...).

    Sino-Korean room numbers (units 십 백 천): "601" → "육 백 일", "612" → "육 백 십 이",
    "1203" → "천 이 백 삼"; a one before a unit is not said (백, not 일 백) and zeros are silent.
    No form for a leading zero, zero itself or more digits than the units reach.
    """
    if not digits.isdigit():
        raise ValueError(f"not a run of digits: {digits!r}")
    if digits[0] == "0" or len(digits) > len(units) + 1:
        return []
    parts: list[tuple[tuple[str, ...], ...]] = []
    for pos, ch in enumerate(digits):
        place, d = len(digits) - 1 - pos, int(ch)
        if d == 0:
            continue
        if place == 0:
            parts.append(tuple((w,) for w in words[d]))
            continue
        if d != 1:
            parts.append(tuple((w,) for w in words[d]))
        parts.append(((units[place - 1],),))
    combos = itertools.islice(itertools.product(*parts), 16)
    return unique_sequences(tuple(itertools.chain.from_iterable(c)) for c in combos)
