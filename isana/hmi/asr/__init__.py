"""Speech recognition backends behind one small protocol, chosen by name.

``open_recognizer(None, names)`` gives PocketSphinx (bundled model, JSGF grammar) unless a Vosk
model folder is configured (``vosk_model=`` or ``ISANA_VOSK_MODEL``), in which case Vosk. Both
hear exactly the grammar of ``voices/en/commands.toml`` plus the map's destinations, and answer
with a :class:`Recognition` whose ``intent`` is ``None`` when the speech was not a command.
Backends are imported only when opened.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from isana.errors import BackendUnavailable, UsageError
from isana.hmi.asr.base import Recognition, Recognizer
from isana.hmi.asr.command import voice_command

__all__ = [
    "BackendUnavailable",
    "RECOGNIZERS",
    "Recognition",
    "Recognizer",
    "VOSK_MODEL_ENV",
    "default_backend",
    "open_recognizer",
    "voice_command",
]

#: Environment variable naming a Vosk model folder.
VOSK_MODEL_ENV = "ISANA_VOSK_MODEL"


def _open_pocketsphinx(destinations: Sequence[str], vosk_model: str | None, **kwargs: Any) -> Recognizer:
    from isana.hmi.asr.pocketsphinx_backend import PocketSphinxRecognizer

    return PocketSphinxRecognizer(destinations, **kwargs)


def _open_vosk(destinations: Sequence[str], vosk_model: str | None, **kwargs: Any) -> Recognizer:
    from isana.hmi.asr.vosk_backend import MODEL_HINT, VoskRecognizer

    if not vosk_model:
        raise BackendUnavailable(
            f"the vosk backend needs a model folder and none is configured: {MODEL_HINT}"
        )
    return VoskRecognizer(destinations, vosk_model, **kwargs)


#: Backend name -> opener(destinations, vosk_model, **options).
RECOGNIZERS: dict[str, Callable[..., Recognizer]] = {
    "pocketsphinx": _open_pocketsphinx,
    "vosk": _open_vosk,
}


def default_backend(vosk_model: str | None = None) -> str:
    """``"vosk"`` when a model folder is given or in ``ISANA_VOSK_MODEL``, else ``"pocketsphinx"``."""
    return "vosk" if (vosk_model or os.environ.get(VOSK_MODEL_ENV)) else "pocketsphinx"


def open_recognizer(
    name: str | None,
    destinations: Sequence[str],
    vosk_model: str | Path | None = None,
    **options: Any,
) -> Recognizer:
    """A recognizer for ``destinations`` (the map's own names).

    Raises:
        UsageError: ``name`` is not a key of :data:`RECOGNIZERS`.
        BackendUnavailable: the backend, its model or a Vosk model folder is missing (the
            message says how to get it).
    """
    model = str(vosk_model) if vosk_model else (os.environ.get(VOSK_MODEL_ENV) or None)
    backend = name or default_backend(model)
    opener = RECOGNIZERS.get(backend)
    if opener is None:
        raise UsageError(f"unknown speech recognizer {backend!r}; choose one of {sorted(RECOGNIZERS)}")
    return opener(list(dict.fromkeys(destinations)), model, **options)
