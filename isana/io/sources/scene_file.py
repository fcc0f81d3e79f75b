"""Reading simulator scene files (JSON, format in ``docs/SOURCES.md``)."""

from __future__ import annotations

import json
from pathlib import Path

from isana.errors import InputFileError
from isana.sim.scene import Scene, scene_from_dict

__all__ = ["load_scene"]


def load_scene(path: str | Path) -> Scene:
    """The scene in a JSON file; InputFileError (file, what is wrong, what to do) when unusable."""
    p = Path(path)
    if not p.is_file():
        raise InputFileError(
            f'{p}: no such scene file; check the path (a JSON file with an "obstacles" list)'
        )
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputFileError(f"{p}: not UTF-8 text; expected a JSON scene file") from None
    except json.JSONDecodeError as err:
        raise InputFileError(
            f'{p}:{err.lineno}: not valid JSON ({err.msg}); expected a scene object {{"obstacles": [...]}}'
        ) from None
    except OSError as err:
        raise InputFileError(f"{p}: cannot read the scene file ({err.strerror})") from None
    scene = scene_from_dict(data, source=str(p))
    return Scene(obstacles=scene.obstacles, name=scene.name or p.stem)
