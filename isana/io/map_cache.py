"""A cache of built maps keyed by the plans' content hashes and the build settings.

Building a large plan twice reuses the first result: the key is a SHA-256 over each DXF's
bytes, its level number and every setting that changes the result (units, layer rules,
resolution, door-min, the map format version and this cache's schema). Entries are ordinary
map files under ``$ISANA_CACHE_DIR`` (default ``$XDG_CACHE_HOME/isana/maps`` or
``~/.cache/isana/maps``); a damaged entry is ignored and rebuilt.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path

from isana.errors import MapError
from isana.io.mapfile import VERSION, load_map, save_map
from isana.mapping.model import SemanticMap

__all__ = ["cache_dir", "cache_key", "file_sha256", "load_cached", "store_cached"]

_SCHEMA = 3  # bump when the builder's output changes for the same inputs


def cache_dir() -> Path:
    """Where cached maps live."""
    env = os.environ.get("ISANA_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "isana" / "maps"


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes (MapError when it cannot be read)."""
    h = hashlib.sha256()
    p = Path(path)
    try:
        with p.open("rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
    except OSError as err:
        raise MapError(f"{p}: cannot read the file ({err.strerror or err})") from None
    return h.hexdigest()


def cache_key(paths: Sequence[str | Path], settings: dict[str, object]) -> str:
    """The key of one build: file hashes in order plus the settings."""
    payload = {
        "files": [file_sha256(p) for p in paths],
        "settings": settings,
        "format": VERSION,
        "schema": _SCHEMA,
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def load_cached(key: str) -> SemanticMap | None:
    """The cached map for a key, or None (missing or unreadable entries are a miss)."""
    p = cache_dir() / f"{key}.json"
    if not p.is_file():
        return None
    try:
        return load_map(p)
    except MapError:
        return None


def store_cached(key: str, smap: SemanticMap) -> Path | None:
    """Save a built map under its key; returns the path, or None when the cache is not writable."""
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        save_map(smap, folder / f"{key}.json")
    except (OSError, MapError):
        return None
    return folder / f"{key}.json"
