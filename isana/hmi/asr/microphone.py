"""Push-to-talk from a microphone (sounddevice, the optional ``isana[mic]`` extra).

``start()`` opens the input stream and collects blocks from its callback thread; ``stop()``
closes it and hands the samples to the recognizer. The stream is injectable so the whole path
is tested without a sound card.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from isana.errors import BackendUnavailable, UsageError
from isana.hmi.asr.audio import DECODER_RATE_HZ
from isana.hmi.asr.base import Recognition, Recognizer

__all__ = ["InputStream", "PushToTalk", "close_stream", "sounddevice_stream"]

#: Shortest recording worth decoding; shorter presses are answered as not understood.
MIN_RECORDING_S = 0.2


class InputStream(Protocol):
    """The part of ``sounddevice.InputStream`` push-to-talk uses."""

    def start(self) -> None: ...
    def stop(self) -> None: ...
    def close(self) -> None: ...


StreamFactory = Callable[[int, Callable[[np.ndarray, int, Any, Any], None]], InputStream]


def close_stream(stream: InputStream | None) -> None:
    """Stop and close an input stream (closed even when stopping fails); None is nothing to do."""
    if stream is None:
        return
    try:
        stream.stop()
    finally:
        stream.close()


def sounddevice_stream(device: int | str | None = None) -> StreamFactory:
    """A factory opening a mono int16 ``sounddevice.InputStream`` on ``device``.

    Raises:
        BackendUnavailable: sounddevice or its PortAudio library is missing.
    """
    try:
        import sounddevice
    except ImportError:
        raise BackendUnavailable(
            "sounddevice is not installed: pip install 'isana[mic]'; or give WAV files to `isana asr`"
        ) from None
    except OSError as err:  # the PortAudio shared library is missing
        raise BackendUnavailable(
            f"the PortAudio library is missing ({err}): apt install libportaudio2"
        ) from None

    def open_stream(rate_hz: int, callback: Callable[[np.ndarray, int, Any, Any], None]) -> InputStream:
        try:
            return sounddevice.InputStream(
                samplerate=rate_hz, channels=1, dtype="int16", device=device, callback=callback
            )
        except sounddevice.PortAudioError as err:
            raise BackendUnavailable(f"no usable microphone ({err}); check the input device") from None

    return open_stream


class PushToTalk:
    """Hold to talk: ``start()`` when the key goes down, ``stop()`` when it comes up."""

    def __init__(
        self,
        recognizer: Recognizer,
        rate_hz: int = DECODER_RATE_HZ,
        stream_factory: StreamFactory | None = None,
        max_s: float = 15.0,
    ) -> None:
        self.recognizer = recognizer
        self.rate_hz = int(rate_hz)
        self.max_s = float(max_s)
        self._factory = stream_factory
        self._stream: InputStream | None = None
        self._blocks: list[np.ndarray] = []
        self._n = 0
        self._lock = threading.Lock()

    @property
    def listening(self) -> bool:
        """True between ``start()`` and ``stop()``."""
        return self._stream is not None

    def _callback(self, indata: np.ndarray, frames: int, _time: Any, _status: Any) -> None:
        with self._lock:
            if self._n < self.max_s * self.rate_hz:
                self._blocks.append(np.array(indata, dtype=np.int16).reshape(-1))
                self._n += frames

    def start(self) -> None:
        """Open the microphone and start recording.

        Raises:
            UsageError: already recording.
            BackendUnavailable: no sounddevice / PortAudio / input device.
        """
        if self._stream is not None:
            raise UsageError("push-to-talk is already recording; call stop() first")
        factory = self._factory or sounddevice_stream()
        with self._lock:
            self._blocks = []
            self._n = 0
        stream = factory(self.rate_hz, self._callback)
        stream.start()
        self._stream = stream

    def stop(self) -> Recognition:
        """Stop recording and recognize what was said (rejected when too short).

        Raises:
            UsageError: not recording.
        """
        stream = self._stream
        if stream is None:
            raise UsageError("push-to-talk is not recording; call start() first")
        self._stream = None
        close_stream(stream)
        with self._lock:
            samples = np.concatenate(self._blocks) if self._blocks else np.zeros(0, dtype=np.int16)
            self._blocks = []
        if len(samples) < MIN_RECORDING_S * self.rate_hz:
            return Recognition("", None, 0.0, heard="", duration_s=len(samples) / self.rate_hz)
        return self.recognizer.recognize_pcm(samples, self.rate_hz)

    def cancel(self) -> None:
        """Stop recording and throw the audio away."""
        stream, self._stream = self._stream, None
        close_stream(stream)
        with self._lock:
            self._blocks = []
