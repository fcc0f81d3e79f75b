"""The user's settings, kept between sessions (JSON, mode 0600).

``$ISANA_CONFIG_DIR`` or ``$XDG_CONFIG_HOME/isana`` (``~/.config/isana``) holds ``settings.json``.
A missing or unreadable file means the defaults; a bad value is ignored, never fatal: a blind
user must not be locked out of the app by a settings file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["KNOWN", "load_preferences", "preferences_path", "save_preferences"]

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
}


def preferences_path() -> Path:
    """Where the settings live."""
    base = os.environ.get("ISANA_CONFIG_DIR")
    if base:
        return Path(base) / "settings.json"
    xdg = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(xdg) / "isana" / "settings.json"


def load_preferences() -> dict[str, str]:
    """The saved settings that are still valid (unknown names and values are dropped)."""
    path = preferences_path()
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: v for k, v in data.items() if k in KNOWN and v in KNOWN[k]}


def save_preferences(values: dict[str, str]) -> str | None:
    """Write the settings; returns None, or why they could not be saved (said to the user)."""
    path = preferences_path()
    clean = {k: v for k, v in values.items() if k in KNOWN and v in KNOWN[k]}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(clean, fh, indent=1, sort_keys=True)
    except OSError as err:
        return f"{path}: {err.strerror}"
    return None
