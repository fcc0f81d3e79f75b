"""Live sources chosen by name: ``live``, ``live:realsense``, ``live:ros2:FILE.mcap``, ``live:bridge[:URL]``.

``LIVE_SOURCES`` maps each kind to its opener (the rosbags ``STORAGE_PLUGINS`` pattern); an optional
back end that is not installed or not connected raises :class:`BackendUnavailable` with what to do.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from isana.errors import UsageError
from isana.io.sources.base import FrameSource

__all__ = ["LIVE_SOURCES", "open_live_source", "parse_live_spec"]


def _realsense(arg: str | None) -> FrameSource:
    from isana.io.sources.realsense import RealSenseSource

    return RealSenseSource(serial=arg or None)


def _ros2(arg: str | None) -> FrameSource:
    from isana.io.sources.ros2 import McapFollowSource

    if not arg:
        raise UsageError(
            "live:ros2 needs the MCAP file being recorded: live:ros2:PATH.mcap "
            "(from 'ros2 bag record -s mcap -o DIR ...', the file DIR/DIR_0.mcap)"
        )
    return McapFollowSource(Path(arg))


def _bridge(arg: str | None) -> FrameSource:
    from isana.io.sources.bridge import RosbridgeSource

    return RosbridgeSource(arg or "ws://localhost:9090")


#: kind -> opener(argument) for ``live:KIND[:ARG]``
LIVE_SOURCES: dict[str, Callable[[str | None], FrameSource]] = {
    "bridge": _bridge,
    "realsense": _realsense,
    "ros2": _ros2,
}


def parse_live_spec(spec: str) -> tuple[str, str | None]:
    """``"live"`` → (realsense, None); ``"live:ros2:a.mcap"`` → (ros2, "a.mcap"); UsageError otherwise."""
    text = spec.strip()
    if text == "live":
        return ("realsense", None)
    if not text.startswith("live:"):
        raise UsageError(
            f"live source {spec!r}: expected 'live', 'live:realsense[:SERIAL]', 'live:ros2:FILE.mcap' or "
            "'live:bridge[:ws://HOST:9090]'"
        )
    kind, _, arg = text[len("live:") :].partition(":")
    if kind not in LIVE_SOURCES:
        raise UsageError(
            f"live source kind {kind!r} is not one of {', '.join(LIVE_SOURCES)}; e.g. "
            "'live:realsense' or 'live:ros2:FILE.mcap'"
        )
    return (kind, arg or None)


def open_live_source(spec: str) -> FrameSource:
    """The live source a ``--source`` value names (see :func:`parse_live_spec`)."""
    kind, arg = parse_live_spec(spec)
    return LIVE_SOURCES[kind](arg)
