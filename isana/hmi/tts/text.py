"""The ``text`` backend: each utterance is one line on stdout, for users with their own reader."""

from __future__ import annotations

import contextlib
import sys
from typing import TextIO

from isana.errors import SpeechError
from isana.hmi.tts.profile import VoiceProfile

__all__ = ["TextSpeech"]


class TextSpeech:
    """Write each utterance as a plain line and flush it; the screen reader does the talking.

    An utterance is "heard" at once (``duration_s`` is 0), so the queue never holds lines back
    behind each other; priorities still order what is offered at the same instant.
    """

    name = "text"

    def __init__(self, profile: VoiceProfile | None = None, stream: TextIO | None = None,
                 prefix: str = "") -> None:
        self.profile = profile
        self._stream = stream
        self.prefix = prefix
        self.closed = False

    def apply_profile(self, profile: VoiceProfile) -> None:
        """Use ``profile`` (rate, volume, voice) from the next utterance on."""
        self.profile = profile

    @property
    def stream(self) -> TextIO:
        """Where lines go (stdout unless given)."""
        return self._stream if self._stream is not None else sys.stdout

    def duration_s(self, text: str) -> float:
        """A printed line is complete at once."""
        return 0.0

    def say(self, text: str) -> None:
        """Write ``text`` as one line (inner newlines become spaces)."""
        line = " ".join(text.split())
        try:
            self.stream.write(f"{self.prefix}{line}\n")
            self.stream.flush()
        except (OSError, ValueError) as err:
            raise SpeechError(f"text speech: cannot write to the output ({err})") from err

    def stop(self) -> None:
        """A written line cannot be taken back."""

    def is_speaking(self) -> bool:
        """Never: a line is complete once written."""
        return False

    def close(self) -> None:
        """Flush the stream; it is not closed (it is usually stdout)."""
        self.closed = True
        with contextlib.suppress(OSError, ValueError):
            self.stream.flush()
