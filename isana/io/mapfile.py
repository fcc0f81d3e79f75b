"""Read and write semantic map files (JSON, versioned; no ezdxf needed).

Layout (``"format": "isana-map"``, ``"version": 1``)::

    {"format", "version", "name",
     "levels": [{"level", "name", "resolution_m", "origin_x_m", "origin_y_m", "shape": [rows, cols],
                 "grids": {"walls"|"furniture"|"doors_mask": PACKED_BOOL, "region_ids": PACKED_INT32},
                 "regions": [{"id", "kind", "label", "area_m2", "centroid": [x, y],
                              "door_ids": [...], "label_point": [x, y] | null}],
                 "doors": [{"id", "x_m", "y_m", "width_m", "region_ids": [...]}]}],
     "connectors": [{"name", "kind", "x_m", "y_m", "levels": [...]}],
     "pois": [{"name", "x_m", "y_m", "level", "kind"}],
     "issues": [{"code", "message", "level", "x_m", "y_m"}],
     ...any other top-level key (e.g. "alignment") -> SemanticMap.meta, written back unchanged}

Grids are packed: bool grids as ``numpy.packbits`` and int32 grids little-endian, each
zlib-compressed and base64-encoded (``{"encoding": "zlib+base64", "dtype", "data"}``).
"""

from __future__ import annotations

import base64
import json
import math
import os
import tempfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from isana.errors import MapError
from isana.mapping.model import (
    MAX_GRID_CELLS,
    RESOLUTION_RANGE_M,
    Connector,
    Door,
    LevelMap,
    MapIssue,
    Poi,
    Region,
    SemanticMap,
)

__all__ = [
    "FORMAT",
    "MAX_TOTAL_CELLS",
    "VERSION",
    "load_map",
    "map_from_dict",
    "map_to_dict",
    "map_to_json",
    "save_map",
]

#: all levels together (a map file claiming more is refused before anything is allocated)
MAX_TOTAL_CELLS = 2 * MAX_GRID_CELLS

FORMAT = "isana-map"
VERSION = 1
_KNOWN_KEYS = {"format", "version", "name", "levels", "connectors", "pois", "issues"}
_GRIDS = ("walls", "furniture", "doors_mask", "region_ids")


def _pack(arr: np.ndarray) -> dict[str, Any]:
    if arr.dtype == bool:
        raw = np.packbits(arr.astype(np.uint8), axis=None).tobytes()
        dtype = "bool"
    else:
        raw = np.ascontiguousarray(arr, dtype="<i4").tobytes()
        dtype = "int32"
    return {
        "encoding": "zlib+base64",
        "dtype": dtype,
        "data": base64.b64encode(zlib.compress(raw, 6)).decode("ascii"),
    }


def _unpack(obj: Any, shape: tuple[int, int], where: str) -> np.ndarray:
    if not isinstance(obj, dict) or obj.get("encoding") != "zlib+base64":
        raise MapError(f"{where}: expected a packed grid {{'encoding': 'zlib+base64', ...}}")
    n = shape[0] * shape[1]
    dtype = obj.get("dtype")
    want = 4 * n if dtype == "int32" else (n + 7) // 8
    try:
        # never inflate more than the level needs: a few KB must not become gigabytes
        z = zlib.decompressobj()
        raw = z.decompress(base64.b64decode(obj["data"], validate=True), want + 1)
        if len(raw) > want or z.unconsumed_tail:
            raise MapError(f"{where}: the grid holds more data than its {shape[0]} × {shape[1]} cells")
    except (KeyError, ValueError, zlib.error, TypeError, OverflowError) as err:
        raise MapError(f"{where}: the grid data is damaged ({err})") from None
    if dtype == "bool":
        bits = np.unpackbits(np.frombuffer(raw, dtype=np.uint8), count=n) if len(raw) * 8 >= n else None
        if bits is None:
            raise MapError(f"{where}: the grid holds {len(raw) * 8} cells, the level needs {n}")
        arr = bits.astype(bool).reshape(shape)
    elif dtype == "int32":
        if len(raw) != 4 * n:
            raise MapError(f"{where}: the grid holds {len(raw) // 4} cells, the level needs {n}")
        arr = np.frombuffer(raw, dtype="<i4").astype(np.int32).reshape(shape)
    else:
        raise MapError(f"{where}: unknown grid dtype {dtype!r}")
    arr.setflags(write=False)
    return arr


def map_to_dict(smap: SemanticMap) -> dict[str, Any]:
    """The JSON-ready dict of a map (grids packed)."""
    levels = []
    for lvl in smap.levels:
        levels.append(
            {
                "level": lvl.level,
                "name": lvl.name,
                "resolution_m": lvl.resolution_m,
                "origin_x_m": lvl.origin_x_m,
                "origin_y_m": lvl.origin_y_m,
                "shape": list(lvl.shape),
                "grids": {g: _pack(np.asarray(getattr(lvl, g))) for g in _GRIDS},
                "regions": [
                    {
                        "id": r.region_id,
                        "kind": r.kind,
                        "label": r.label,
                        "area_m2": r.area_m2,
                        "centroid": [r.centroid_x_m, r.centroid_y_m],
                        "door_ids": list(r.door_ids),
                        "label_point": None if r.label_x_m is None else [r.label_x_m, r.label_y_m],
                    }
                    for r in lvl.regions
                ],
                "doors": [
                    {
                        "id": d.door_id,
                        "x_m": d.x_m,
                        "y_m": d.y_m,
                        "width_m": d.width_m,
                        "region_ids": list(d.region_ids),
                    }
                    for d in lvl.doors
                ],
            }
        )
    out: dict[str, Any] = {"format": FORMAT, "version": VERSION, "name": smap.name, "levels": levels}
    out["connectors"] = [
        {"name": c.name, "kind": c.kind, "x_m": c.x_m, "y_m": c.y_m, "levels": list(c.levels)}
        for c in smap.connectors
    ]
    out["pois"] = [
        {"name": p.name, "x_m": p.x_m, "y_m": p.y_m, "level": p.level, "kind": p.kind} for p in smap.pois
    ]
    out["issues"] = [
        {"code": i.code, "message": i.message, "level": i.level, "x_m": i.x_m, "y_m": i.y_m}
        for i in smap.issues
    ]
    for key, value in smap.meta.items():
        if key not in _KNOWN_KEYS:
            out[key] = value
    return out


def map_to_json(smap: SemanticMap) -> str:
    """The map file's text (every string valid UTF-8)."""
    try:
        obj = _clean_strings(map_to_dict(smap))
        return json.dumps(obj, indent=1, ensure_ascii=False, allow_nan=False, default=_json_default)
    except ValueError as err:
        raise MapError(f"the map holds a value JSON cannot store ({err})") from None


def save_map(smap: SemanticMap, path: str | Path) -> None:
    """Write a map file atomically (a temporary file renamed over the target).

    Raises:
        MapError: the folder does not exist or cannot be written.
    """
    p = Path(path)
    try:
        text = json.dumps(
            _clean_strings(map_to_dict(smap)),
            indent=1,
            ensure_ascii=False,
            allow_nan=False,
            default=_json_default,
        )
    except ValueError as err:
        raise MapError(f"{p}: the map holds a value JSON cannot store ({err})") from None
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise MapError(f"{p}: folder {folder} does not exist; create it first")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".map-", suffix=".json", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
        os.chmod(tmp, _file_mode(p))
        os.replace(tmp, p)
    except OSError as err:
        raise MapError(f"{p}: cannot write the map ({err.strerror or err})") from None


def _clean_strings(obj: Any) -> Any:
    """Every string as valid UTF-8: names read in a wrong code page carry surrogate escapes,
    which are decoded again (the drawing's bytes as GB18030 or CP1252) or replaced."""
    if isinstance(obj, str):
        if not any("\ud800" <= ch <= "\udfff" for ch in obj):
            return obj
        try:
            raw = obj.encode("utf-8", "surrogateescape")
        except UnicodeEncodeError:  # a lone surrogate that no byte made: replace it
            return obj.encode("utf-8", "replace").decode("utf-8")
        for enc in ("utf-8", "gb18030", "cp1252"):
            try:
                return raw.decode(enc)
            except UnicodeDecodeError:
                continue
        return raw.decode("utf-8", "replace")
    if isinstance(obj, dict):
        return {_clean_strings(k): _clean_strings(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean_strings(v) for v in obj]
    return obj


def _file_mode(p: Path) -> int:
    """Keep an existing file's mode; a new file gets 0644 less the umask (mkstemp makes 0600)."""
    try:
        return p.stat().st_mode & 0o777
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (set, frozenset, tuple)):
        return list(value)
    raise TypeError(f"cannot store {type(value).__name__} in a map file")


def load_map(path: str | Path) -> SemanticMap:
    """Read a map file written by :func:`save_map` (or ``isana map build``).

    Raises:
        MapError: the file is missing, not JSON, not a map, of a newer version, or damaged.
    """
    p = Path(path)
    if not p.is_file():
        raise MapError(f"{p}: no such map file; build one with 'isana map build PLAN.dxf -o {p.name}'")
    from isana.io.limits import load_json

    try:
        raw = p.read_bytes().decode("utf-8")  # decoded here: json would guess UTF-16 from bytes
    except UnicodeDecodeError:
        raise MapError(f"{p}: not a map file (not UTF-8 text); "
                       "expected JSON from 'isana map build'") from None
    except OSError as err:
        raise MapError(f"{p}: cannot read the map ({err.strerror or err})") from None
    # the input limits refuse deep nesting, huge integers and 1e400 in one line (no
    # RecursionError or OverflowError from a damaged or hostile file)
    obj = load_json(raw, f"{p}: not a map file", what="map file from 'isana map build'",
                    error=MapError, allow_constants=True)  # fields are range-checked by name
    return map_from_dict(obj, str(p))


def map_from_dict(obj: Any, where: str = "map") -> SemanticMap:
    """A SemanticMap from the dict form; MapError naming ``where`` and the bad field."""
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise MapError(f'{where}: not an ISANA map (expected "format": "{FORMAT}")')
    version = obj.get("version")
    if not isinstance(version, int) or version > VERSION or version < 1:
        raise MapError(
            f"{where}: map version {version!r} is not supported (this ISANA reads version {VERSION})"
        )
    _check_total_cells(obj.get("levels"), where)
    try:
        levels = tuple(_level_from(lv, f"{where}: levels[{i}]") for i, lv in enumerate(obj.get("levels", [])))
        if not levels:
            raise MapError(f"{where}: the map has no levels")
        connectors = tuple(
            Connector(
                str(c["name"]), c["kind"], _num(c["x_m"]), _num(c["y_m"]), tuple(int(v) for v in c["levels"])
            )
            for c in obj.get("connectors", [])
        )
        pois = tuple(
            Poi(str(q["name"]), _num(q["x_m"]), _num(q["y_m"]), int(q["level"]), str(q.get("kind", "poi")))
            for q in obj.get("pois", [])
        )
        issues = tuple(
            MapIssue(
                str(i["code"]),
                str(i["message"]),
                _opt_int(i.get("level")),
                _opt_num(i.get("x_m")),
                _opt_num(i.get("y_m")),
            )
            for i in obj.get("issues", [])
        )
    except MapError:
        raise
    except (KeyError, TypeError, ValueError, OverflowError) as err:
        raise MapError(f"{where}: a map entry is malformed ({type(err).__name__}: {err})") from None
    for c in connectors:
        if c.kind not in ("elevator", "stairs"):
            raise MapError(f"{where}: connector {c.name!r} has unknown kind {c.kind!r}")
    meta = {k: v for k, v in obj.items() if k not in _KNOWN_KEYS}
    return SemanticMap(levels, connectors, pois, issues, str(obj.get("name", "") or ""), meta)


def _check_total_cells(levels: Any, where: str) -> None:
    """Refuse a map whose levels together claim more cells than any build makes."""
    if not isinstance(levels, list):
        return
    total = 0
    for lv in levels:
        try:
            rows, cols = (int(v) for v in lv["shape"])
        except (KeyError, TypeError, ValueError, OverflowError):
            continue  # reported with its level below
        total += max(rows, 0) * max(cols, 0)
    if total > MAX_TOTAL_CELLS:
        raise MapError(
            f"{where}: its levels claim {total} grid cells together, more than {MAX_TOTAL_CELLS}; "
            "the file is damaged or not from 'isana map build'"
        )


def _num(v: Any) -> float:
    f = float(v)
    if not math.isfinite(f):
        raise ValueError(f"non-finite number {v!r}")
    return f


def _opt_num(v: Any) -> float | None:
    return None if v is None else _num(v)


def _opt_int(v: Any) -> int | None:
    return None if v is None else int(v)


def _level_from(lv: Any, where: str) -> LevelMap:
    if not isinstance(lv, dict):
        raise MapError(f"{where}: expected an object")
    try:
        shape_list = lv["shape"]
        shape = (int(shape_list[0]), int(shape_list[1]))
        if shape[0] <= 0 or shape[1] <= 0:
            raise ValueError(f"bad grid shape {shape_list!r}")
        if shape[0] * shape[1] > MAX_GRID_CELLS:
            raise MapError(
                f"{where}: a {shape[0]} × {shape[1]} grid is larger than any map this program builds "
                f"({MAX_GRID_CELLS} cells); the file is damaged or not from 'isana map build'"
            )
        res = _num(lv["resolution_m"])
        if not RESOLUTION_RANGE_M[0] <= res <= RESOLUTION_RANGE_M[1]:
            raise MapError(
                f"{where}: resolution_m {res:g} is outside "
                f"{RESOLUTION_RANGE_M[0]:g}..{RESOLUTION_RANGE_M[1]:g} m; the file is damaged"
            )
        grids = {g: _unpack(lv["grids"][g], shape, f"{where}.grids.{g}") for g in _GRIDS}
        regions = tuple(
            Region(
                region_id=int(r["id"]),
                kind=r["kind"],
                label=None if r.get("label") is None else str(r["label"]),
                area_m2=_num(r["area_m2"]),
                centroid_x_m=_num(r["centroid"][0]),
                centroid_y_m=_num(r["centroid"][1]),
                door_ids=tuple(int(d) for d in r.get("door_ids", [])),
                label_x_m=None if r.get("label_point") is None else _num(r["label_point"][0]),
                label_y_m=None if r.get("label_point") is None else _num(r["label_point"][1]),
            )
            for r in lv.get("regions", [])
        )
        doors = tuple(
            Door(
                int(d["id"]),
                _num(d["x_m"]),
                _num(d["y_m"]),
                _num(d["width_m"]),
                tuple(int(x) for x in d.get("region_ids", [])),
            )
            for d in lv.get("doors", [])
        )
    except MapError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, OverflowError) as err:
        raise MapError(f"{where}: malformed level ({type(err).__name__}: {err})") from None
    for i, r in enumerate(regions):
        if r.region_id != i or r.kind not in ("room", "hallway", "unknown"):
            raise MapError(f"{where}: region {i} has id {r.region_id} / kind {r.kind!r}; the file is damaged")
    return LevelMap(
        level=int(lv["level"]),
        resolution_m=res,
        origin_x_m=_num(lv["origin_x_m"]),
        origin_y_m=_num(lv["origin_y_m"]),
        walls=grids["walls"],
        furniture=grids["furniture"],
        doors_mask=grids["doors_mask"],
        region_ids=grids["region_ids"],
        regions=regions,
        doors=doors,
        name=str(lv.get("name", "") or ""),
    )
