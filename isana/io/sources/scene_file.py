"""Reading simulator scene files (JSON, format in ``docs/SOURCES.md``)."""

from __future__ import annotations

import json
from pathlib import Path

from isana.errors import InputFileError
from isana.io.limits import LIMITS, load_json
from isana.io.safe_files import read_regular_text
from isana.sim.scene import Scene, scene_from_dict

__all__ = ["load_scene"]


def load_scene(path: str | Path) -> Scene:
    """The scene in a JSON file; InputFileError (file, what is wrong, what to do) when unusable.

    The file must be a regular file within the JSON size limit, and its JSON within the input
    limits (no deep nesting, no 5,000-digit integers, no 1e400): :mod:`isana.io.limits`.
    """
    p = Path(path)
    if not p.exists():
        raise InputFileError(
            f'{p}: no such scene file; check the path (a JSON file with an "obstacles" list)'
        )
    text = read_regular_text(p, "scene file", max_bytes=LIMITS.json_file_bytes_max)
    try:  # a syntax error named by its line, as a scene's author reads it
        json.loads(text)
    except json.JSONDecodeError as err:
        raise InputFileError(
            f'{p}:{err.lineno}: not valid JSON ({err.msg}); expected a scene object {{"obstacles": [...]}}'
        ) from None
    except (ValueError, RecursionError):
        pass  # a number or nesting bomb: load_json names it
    data = load_json(text, str(p), what='scene object {"obstacles": [...]}', allow_constants=True)
    scene = scene_from_dict(data, source=str(p))
    return Scene(obstacles=scene.obstacles, name=scene.name or p.stem)
