"""The one exception tree of ISANA.

::

    IsanaError
     ├── UsageError(ValueError)          bad flags or arguments the parser could not catch
     ├── MapError(ValueError)            unusable floor plan or map file
     ├── AlignmentError(ValueError)      too few / degenerate control points
     ├── DepthError(ValueError)          unusable depth image or intrinsics
     ├── InputFileError(ValueError)      malformed JSONL/CSV inputs (detections, scripts, keys)
     ├── PlanningError(ValueError)       unknown place, no route
     ├── BagError(ValueError)            unreadable bag, missing topics
     ├── LogError(ValueError)            unreadable session log
     ├── LogWriteError(OSError)          the session log could not be written (disk full ...)
     ├── SpeechError(RuntimeError)       a speech backend failed while speaking
     ├── SensorLost(RuntimeError)        a source stopped delivering frames
     └── BackendUnavailable(RuntimeError) an optional backend or model is not installed

Every leaf also subclasses a builtin so callers outside ISANA can catch it naturally.
The command line turns any ``IsanaError`` into one line on stderr and exit status 2.
"""

from __future__ import annotations

__all__ = [
    "AlignmentError",
    "BackendUnavailable",
    "BagError",
    "DepthError",
    "InputFileError",
    "IsanaError",
    "LogError",
    "LogWriteError",
    "MapError",
    "PlanningError",
    "SensorLost",
    "SpeechError",
    "UsageError",
]


class IsanaError(Exception):
    """Root of every error ISANA raises on purpose."""


class UsageError(IsanaError, ValueError):
    """A command was called with arguments that do not fit together."""


class MapError(IsanaError, ValueError):
    """A floor plan or map file cannot be used."""


class AlignmentError(IsanaError, ValueError):
    """Control points do not determine a transform."""


class DepthError(IsanaError, ValueError):
    """A depth image or its intrinsics cannot be used."""


class InputFileError(IsanaError, ValueError):
    """A JSON-lines or CSV input (detections, speech script, keys, scene) is malformed."""


class PlanningError(IsanaError, ValueError):
    """An unknown place or no route between two places."""


class BagError(IsanaError, ValueError):
    """A bag cannot be read or lacks what the command needs."""


class LogError(IsanaError, ValueError):
    """A session log cannot be read."""


class LogWriteError(IsanaError, OSError):
    """The session log could not be written; the session record would be lost."""


class SpeechError(IsanaError, RuntimeError):
    """A speech backend failed while speaking."""


class SensorLost(IsanaError, RuntimeError):
    """A frame source stopped delivering frames."""


class BackendUnavailable(IsanaError, RuntimeError):
    """An optional backend, model or device is not available on this machine."""
