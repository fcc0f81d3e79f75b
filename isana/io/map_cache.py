"""A cache of built maps keyed by the plans' content, the build options and the program version.

Building a large plan twice reuses the first result. The key is a SHA-256 over each DXF's
bytes, its level number, every option that changes the result (units, layer rules,
resolution, door-min, recover mode, ...), the map format version, this cache's schema and the
program's version. Each entry carries its key and an HMAC-SHA256 of its map text made with a
secret kept in the cache folder: an entry that was edited, copied under another key or made
by another installation is refused (and rebuilt), never returned. The folder is 0700, its
files 0600. Entries live under ``$ISANA_CACHE_DIR`` (default ``$XDG_CACHE_HOME/isana/maps`` or
``~/.cache/isana/maps``).
"""

from __future__ import annotations

import contextlib
import hashlib
import hmac
import json
import os
import secrets
from collections.abc import Sequence
from pathlib import Path

from isana.errors import MapError
from isana.io.mapfile import VERSION, map_from_dict, map_to_json
from isana.mapping.model import SemanticMap

__all__ = ["MAX_ENTRY_BYTES", "cache_dir", "cache_key", "file_sha256", "load_cached", "store_cached"]

_SCHEMA = 5  # bump when the builder's output changes for the same inputs
_ENTRY_FORMAT = "isana-map-cache"
MAX_ENTRY_BYTES = 512 * 1024 * 1024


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


def _program_version() -> str:
    from isana import __version__

    return str(__version__)


def cache_key(paths: Sequence[str | Path], settings: dict[str, object]) -> str:
    """The key of one build: file hashes in order, the options, formats and program version."""
    payload = {
        "files": [file_sha256(p) for p in paths],
        "settings": settings,
        "format": VERSION,
        "schema": _SCHEMA,
        "program": _program_version(),
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def _secret(folder: Path, create: bool) -> bytes | None:
    """The cache folder's HMAC secret (32 random bytes in a 0600 file), made on first store."""
    from isana.io.safe_files import write_private_bytes

    p = folder / ".secret"
    try:
        data = p.read_bytes()
        if len(data) == 32:
            return data
    except OSError:
        pass
    if not create:
        return None
    data = secrets.token_bytes(32)
    write_private_bytes(p, data, error=MapError)
    return data


def _mac(secret: bytes, key: str, text: str) -> str:
    return hmac.new(secret, key.encode() + b"\n" + text.encode("utf-8"), hashlib.sha256).hexdigest()


def load_cached(key: str) -> SemanticMap | None:
    """The cached map for a key, or None: missing, damaged, edited or foreign entries are a miss."""
    folder = cache_dir()
    p = folder / f"{key}.json"
    try:
        if not p.is_file() or p.is_symlink() or p.stat().st_size > MAX_ENTRY_BYTES:
            return None
        entry = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    secret = _secret(folder, create=False)
    if secret is None or not isinstance(entry, dict) or entry.get("format") != _ENTRY_FORMAT:
        return None
    text = entry.get("map")
    mac = entry.get("hmac")
    if entry.get("key") != key or not isinstance(text, str) or not isinstance(mac, str):
        return None
    if not hmac.compare_digest(mac, _mac(secret, key, text)):
        return None
    try:
        return map_from_dict(json.loads(text), str(p))
    except (MapError, json.JSONDecodeError):
        return None


def store_cached(key: str, smap: SemanticMap) -> Path | None:
    """Save a built map under its key; returns the path, or None when the cache is not writable."""
    from isana.io.safe_files import private_dir, write_private_text

    folder = cache_dir()
    try:
        private_dir(folder, error=MapError)
        secret = _secret(folder, create=True)
        if secret is None:
            return None
        text = map_to_json(smap)
        entry = {"format": _ENTRY_FORMAT, "key": key, "hmac": _mac(secret, key, text), "map": text}
        p = folder / f"{key}.json"
        write_private_text(p, json.dumps(entry, ensure_ascii=False), error=MapError)
    except (OSError, MapError):
        with contextlib.suppress(OSError):
            (folder / f"{key}.json").unlink()
        return None
    return p
