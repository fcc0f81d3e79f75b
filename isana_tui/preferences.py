"""The user's settings, kept between sessions (JSON, mode 0600).

``$ISANA_CONFIG_DIR`` or ``$XDG_CONFIG_HOME/isana`` (``~/.config/isana``) holds ``settings.json``.
A missing file means the defaults and a bad value is ignored. A file that cannot be read as
settings at all (not a regular file, too big, not JSON, nested too deep) is refused before the
app opens, naming the file: silently using defaults would save over the user's file later.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from isana.errors import InputFileError

__all__ = ["FREE_TEXT", "KNOWN", "MAX_BYTES", "VALUE_WORDS", "load_preferences", "preferences_path",
           "save_preferences", "value_words"]

#: setting -> allowed values (the settings screen's options)
KNOWN: dict[str, tuple[str, ...]] = {
    "Units": ("steps", "feet"),
    "Directions": ("clock", "leftright"),
    "Verbosity": ("terse", "normal", "chatty"),
    "Speech": ("espeak", "speechd", "pyttsx3", "text", "silent"),
    "Voice": ("default", "slow", "fast"),
    "Recognizer": ("pocketsphinx", "vosk"),
    "Cane cue spoken": ("off", "on"),
    "Cane tone": ("off", "on"),
    "Replay progress": ("every 30 s", "every 10 s", "every 60 s", "off"),
}
#: how a stored value is said and shown, where the stored word is not itself plain English
VALUE_WORDS: dict[str, str] = {"leftright": "left or right", "clock": "clock positions"}


def value_words(value: str) -> str:
    """A setting's value as words a listener understands ("left or right", not "leftright")."""
    return VALUE_WORDS.get(value, value)


#: settings typed as free text (at most this many characters)
FREE_TEXT: dict[str, int] = {"Trainee": 80}
#: a settings file is a few hundred bytes; anything over this is not one
MAX_BYTES = 64 * 1024


def preferences_path() -> Path:
    """Where the settings live."""
    base = os.environ.get("ISANA_CONFIG_DIR")
    if base:
        return Path(base) / "settings.json"
    xdg = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(xdg) / "isana" / "settings.json"


def load_preferences() -> dict[str, str]:
    """The saved settings that are still valid (unknown names and values are dropped).

    Raises :class:`InputFileError` (one line: the file, what is wrong, what to do) when the file
    exists but cannot be read as settings: not a regular file (``/dev/zero`` never hangs the
    app), too big, not UTF-8, not JSON, nested too deeply, not an object.
    """
    from isana.io.limits import load_json
    from isana.io.safe_files import read_regular_text

    path = preferences_path()
    if not os.path.lexists(path):
        return {}
    what = "settings file (fix it, or delete it to start with the defaults)"
    data: Any = load_json(read_regular_text(path, what, max_bytes=MAX_BYTES), str(path),
                          what=what)
    if not isinstance(data, dict):
        raise InputFileError(f'{path}: is not a JSON object such as {{"Units": "steps"}}; fix '
                             "it, or delete it to start with the defaults")
    out = {k: v for k, v in data.items() if k in KNOWN and v in KNOWN[k]}
    for name, limit in FREE_TEXT.items():
        value = data.get(name)
        if isinstance(value, str) and value.strip() and len(value) <= limit \
                and value.isprintable():
            out[name] = value.strip()
    return out


def save_preferences(values: dict[str, str]) -> str | None:
    """Write the settings atomically (a private temporary file renamed over the old one, so a
    symlink at the path is replaced, never followed); None, or why they could not be saved."""
    path = preferences_path()
    clean = {k: v for k, v in values.items() if k in KNOWN and v in KNOWN[k]}
    clean.update({k: v for k, v in values.items() if k in FREE_TEXT and v})
    from isana.errors import IsanaError
    from isana.io.safe_files import write_private_text

    try:
        path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        write_private_text(path, json.dumps(clean, indent=1, sort_keys=True))
    except OSError as err:
        return f"{path}: {err.strerror}"
    except IsanaError as err:
        return str(err)
    return None
