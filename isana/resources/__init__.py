"""Files shipped inside the package: wording and grammar (``voices/``) and the demo building (``demo/``).

Found through :mod:`importlib.resources`, so a wheel install works as well as the source tree
(the repository's top-level ``voices`` and ``maps/demo`` are links to these folders).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["DEMO_DIR", "VOICES_DIR", "resource_path"]


def resource_path(*parts: str) -> Path:
    """The path of a file shipped in ``isana/resources`` (pip installs packages unzipped)."""
    return Path(str(files(__name__).joinpath(*parts)))


#: wording, grammar and voice profiles, one folder per language plus ``profiles``
VOICES_DIR = resource_path("voices")
#: the embedded demo building: DXF floors, built map, scene, demo recording
DEMO_DIR = resource_path("demo")
