"""Hands-free listening: the microphone stays open and "isana, <command>" is heard any time.

The stream's callback only queues the blocks (it runs on the audio thread and must not block);
one worker thread cuts them into utterances (:class:`~isana.hmi.asr.segmenter.UtteranceSegmenter`),
decodes each with ``listen`` (usually :meth:`isana.hmi.asr.wake.WakeFilter.listen`; the app picks
the recognizer per utterance, e.g. only yes / no while a destination waits) and hands every
result to ``on_result`` — the app decides what to say (nothing for overheard conversation). The
stream and the recognizer are injectable, so the whole path is tested without a sound card.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from isana.errors import IsanaError, UsageError
from isana.hmi.asr import microphone
from isana.hmi.asr.audio import DECODER_RATE_HZ
from isana.hmi.asr.microphone import InputStream, StreamFactory
from isana.hmi.asr.segmenter import SegmenterSettings, UtteranceSegmenter
from isana.hmi.asr.wake import WakeResult

__all__ = ["HandsFree"]

#: blocks waiting for the worker beyond this (about 20 s of audio) are dropped, oldest kept
_MAX_QUEUED_BLOCKS = 2000


class HandsFree:
    """Listen until :meth:`stop`; every utterance's :class:`WakeResult` goes to ``on_result``.

    ``listen`` (samples, rate -> WakeResult) is called from the worker thread only, so its
    recognizer must not be used elsewhere while listening. ``on_error`` gets an
    :class:`IsanaError` raised while decoding (listening goes on).
    """

    def __init__(
        self,
        listen: Callable[[np.ndarray, int], WakeResult],
        on_result: Callable[[WakeResult], None],
        *,
        rate_hz: int = DECODER_RATE_HZ,
        stream_factory: StreamFactory | None = None,
        settings: SegmenterSettings | None = None,
        on_error: Callable[[IsanaError], None] | None = None,
    ) -> None:
        self._listen = listen
        self.rate_hz = int(rate_hz)
        self._on_result = on_result
        self._on_error = on_error
        self._factory = stream_factory
        self._settings = settings
        self._blocks: queue.Queue[np.ndarray | None] = queue.Queue()
        self._stream: InputStream | None = None
        self._worker: threading.Thread | None = None
        self.dropped_blocks = 0

    @property
    def listening(self) -> bool:
        """True between :meth:`start` and :meth:`stop`."""
        return self._stream is not None

    def _callback(self, indata: np.ndarray, _frames: int, _time: Any, _status: Any) -> None:
        if self._blocks.qsize() >= _MAX_QUEUED_BLOCKS:
            self.dropped_blocks += 1
            return
        self._blocks.put(np.array(indata, dtype=np.int16).reshape(-1))

    def start(self) -> None:
        """Open the microphone and start listening.

        Raises:
            UsageError: already listening.
            BackendUnavailable: no sounddevice / PortAudio / input device.
        """
        if self._stream is not None:
            raise UsageError("hands-free listening is already on; call stop() first")
        factory = self._factory or microphone.sounddevice_stream()
        self._blocks = queue.Queue()
        segmenter = UtteranceSegmenter(self.rate_hz, self._settings)
        worker = threading.Thread(target=self._run, args=(segmenter,), name="isana-hands-free", daemon=True)
        stream = factory(self.rate_hz, self._callback)
        worker.start()
        self._worker = worker
        try:
            stream.start()
        except BaseException:
            self._blocks.put(None)
            raise
        self._stream = stream

    def stop(self, timeout_s: float = 5.0) -> None:
        """Close the microphone; the utterance being said is decoded, then the worker ends."""
        stream, self._stream = self._stream, None
        microphone.close_stream(stream)
        worker, self._worker = self._worker, None
        if worker is not None:
            self._blocks.put(None)
            worker.join(timeout_s)

    def _run(self, segmenter: UtteranceSegmenter) -> None:
        while True:
            block = self._blocks.get()
            utterances = segmenter.flush() if block is None else segmenter.push(block)
            for utterance in utterances:
                self._decode(utterance.pcm)
            if block is None:
                return

    def _decode(self, pcm: np.ndarray) -> None:
        try:
            result = self._listen(pcm, self.rate_hz)
        except IsanaError as err:
            if self._on_error is not None:
                self._on_error(err)
            return
        self._on_result(result)
