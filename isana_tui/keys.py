"""The one key table: cane keys, trainer keys, app keys and the keys of the list screens.

The screens' bindings, the Help screen, the spoken help and the plain mode all read this table,
so a key is named the same way everywhere, in words ("period", "left bracket", "Page Up"),
never by a toolkit's internal name.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["KEYS", "KeyInfo", "help_lines", "key_from_text", "key_words", "keys_in", "spoken_help"]

#: words for the toolkit's key names; a key not here is its own word ("w", "1")
WORDS: dict[str, str] = {
    "enter": "Enter", "escape": "Escape", "space": "Space", "tab": "Tab",
    "plus": "plus", "minus": "minus", "question_mark": "question mark", "colon": "colon",
    "full_stop": "period", "left_square_bracket": "left bracket",
    "right_square_bracket": "right bracket", "up": "Up arrow", "down": "Down arrow",
    "left": "Left arrow", "right": "Right arrow", "shift+left": "Shift Left arrow",
    "shift+right": "Shift Right arrow", "pageup": "Page Up", "pagedown": "Page Down",
    "home": "Home", "end": "End", "ctrl+q": "Control Q",
}
#: what a user may type for a key in plain mode (besides the toolkit's names)
TYPED: dict[str, str] = {
    "+": "plus", "-": "minus", " ": "space", "?": "question_mark", ":": "colon", ".": "full_stop",
    "period": "full_stop", "[": "left_square_bracket", "]": "right_square_bracket",
    "page up": "pageup", "page down": "pagedown", "return": "enter", "esc": "escape",
}


@dataclass(frozen=True, slots=True)
class KeyInfo:
    """One row of the table: the keys it binds, what they do, where, and the action run.

    ``group`` is where the key acts: ``cane`` and ``trainer`` (main screen, passed to the
    session), ``app`` (main screen, an app action), ``field`` (field console), ``list`` (every
    list screen), ``review``, ``settings`` and ``prompt``. ``action`` is the app action (for
    ``app`` and ``field``) or the screen action; None for cane and trainer keys.
    """

    keys: tuple[str, ...]
    does: str
    group: str
    action: str | None = None
    words: str | None = None

    @property
    def name(self) -> str:
        """The key(s) in words, as help and plain mode say them."""
        return self.words or " or ".join(key_words(k) for k in self.keys)


_DIGITS = tuple(str(n) for n in range(1, 10))

KEYS: tuple[KeyInfo, ...] = (
    KeyInfo(_DIGITS, "choose destination 1 to 9 of the page", "cane", words="1 to 9"),
    KeyInfo(("0",), "next page of destinations", "cane"),
    KeyInfo(("enter",), "confirm the destination", "cane"),
    KeyInfo(("escape",), "reset: clear the choice or stop navigating", "cane"),
    KeyInfo(("w",), "where am I", "cane"),
    KeyInfo(("a",), "what is around", "cane"),
    KeyInfo(("f",), "how far", "cane"),
    KeyInfo(("space",), "repeat the last instruction", "cane"),
    KeyInfo(("c",), "confirm rotation (set heading)", "cane"),
    KeyInfo(("s",), "stop navigating", "cane"),
    KeyInfo(("plus",), "more verbose", "cane"),
    KeyInfo(("minus",), "less verbose", "cane"),
    KeyInfo(("up",), "trainer: step forward", "trainer"),
    KeyInfo(("left",), "trainer: turn left 15 degrees", "trainer"),
    KeyInfo(("right",), "trainer: turn right 15 degrees", "trainer"),
    KeyInfo(("shift+left",), "trainer: turn left 90 degrees", "trainer"),
    KeyInfo(("shift+right",), "trainer: turn right 90 degrees", "trainer"),
    KeyInfo(("pageup",), "trainer: ride the elevator or stairs up", "trainer"),
    KeyInfo(("pagedown",), "trainer: ride the elevator or stairs down", "trainer"),
    KeyInfo(("h", "question_mark"), "help: every key", "app", "help"),
    KeyInfo(("t",), "transcript of everything said", "app", "transcript"),
    KeyInfo(("m",), "map of the floor", "app", "map"),
    KeyInfo(("r",), "review sessions", "app", "review"),
    KeyInfo(("o",), "settings", "app", "settings"),
    KeyInfo(("colon",), "type a command, as you would say it", "app", "command"),
    KeyInfo(("k",), "mark this place with a name", "app", "mark"),
    KeyInfo(("v",), "push to talk: press, speak, press again", "app", "listen"),
    KeyInfo(("l",), "hands-free listening on or off: say ISANA, then a command", "app", "hands_free"),
    KeyInfo(("n",), "record a control point here (for aligning a building)", "app",
            "control_point"),
    KeyInfo(("b",), "trainer: open another building and choose where to start", "app",
            "building"),
    KeyInfo(("p",), "field console: pause or resume the replay", "field", "pause"),
    KeyInfo(("full_stop",), "field console: one frame forward", "field", "step"),
    KeyInfo(("right_square_bracket",), "field console: replay faster", "field", "faster"),
    KeyInfo(("left_square_bracket",), "field console: replay slower", "field", "slower"),
    KeyInfo(("q",), "says how to quit (on other screens it goes back)", "app", "quit_hint"),
    KeyInfo(("ctrl+q",), "quit", "app", "quit"),
    KeyInfo(("up",), "previous line", "list", "cursor(-1)"),
    KeyInfo(("down",), "next line", "list", "cursor(1)"),
    KeyInfo(("pageup",), "a screenful up", "list", "page(-1)"),
    KeyInfo(("pagedown",), "a screenful down", "list", "page(1)"),
    KeyInfo(("home",), "first line", "list", "cursor(-100000)"),
    KeyInfo(("end",), "last line", "list", "cursor(100000)"),
    KeyInfo(("escape", "q"), "go back", "list", "back"),
    KeyInfo(("left",), "settings: previous value", "settings", "change(-1)"),
    KeyInfo(("right", "enter"), "settings: next value (Enter types a name)", "settings",
            "change(1)"),
    KeyInfo(("enter",), "review: open the session on the line", "review", "open"),
    KeyInfo(("n",), "review: next event", "review", "step(1)"),
    KeyInfo(("p",), "review: previous event", "review", "step(-1)"),
    KeyInfo(("e",), "review: next walking error", "review", "next_error"),
    KeyInfo(("enter",), "prompt: done", "prompt", None),
    KeyInfo(("escape",), "prompt: cancel", "prompt", "cancel"),
)

_GROUP_TITLES = (
    ("cane", "SmartCane keys, main screen:"), ("trainer", "Trainer keys, main screen:"),
    ("app", "App keys, main screen:"), ("field", "Field console keys:"),
    ("list", "On every list screen (help, transcript, map, settings, review):"),
    ("settings", "Settings screen:"), ("review", "Review screen:"), ("prompt", "Typing prompts:"),
)


def key_words(key: str) -> str:
    """A toolkit key name in words: ``full_stop`` -> ``period``, ``pageup`` -> ``Page Up``."""
    if key in WORDS:
        return WORDS[key]
    if key.startswith("ctrl+") and len(key) == 6:
        return f"Control {key[-1].upper()}"
    return key


def key_from_text(text: str) -> str | None:
    """The toolkit key a typed word or character names (plain mode), or None."""
    low = text.strip().lower() if text.strip() else text
    if low in TYPED:
        return TYPED[low]
    for info in KEYS:
        for key in info.keys:
            if low in (key, key_words(key).lower()):
                return key
    return None


def keys_in(*groups: str) -> list[KeyInfo]:
    """The rows of the table that act in these groups."""
    return [info for info in KEYS if info.group in groups]


def help_lines() -> list[str]:
    """Every key, one a line, grouped by where it acts (the Help screen and plain mode)."""
    lines: list[str] = []
    for group, title in _GROUP_TITLES:
        lines.append(title)
        lines += [f"{info.name}: {info.does}" for info in keys_in(group)]
    return lines


def spoken_help() -> str:
    """The keys of the main screen in one spoken paragraph (h says it)."""
    parts = [f"{info.name}, {info.does.split(': ', 1)[-1]}"
             for info in keys_in("cane", "trainer", "app", "field")]
    return "Keys: " + "; ".join(parts) + ". Press Escape to leave a screen."
