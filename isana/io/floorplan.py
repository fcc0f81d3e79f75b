"""Read a DXF floor plan into a :class:`~isana.mapping.plan.FloorPlan` (the only ezdxf importer,
with its parts :mod:`isana.io.dxf_units`, :mod:`isana.io.dxf_reader`, :mod:`isana.io.dxf_shapes`).

Every entity a floor plan uses becomes polylines in metres in the map frame: LINE, LWPOLYLINE
(bulges too), POLYLINE, ARC, CIRCLE, ELLIPSE, SPLINE, SOLID/TRACE, HATCH boundaries, INSERT
(blocks exploded with their transforms, nested, MINSERT grids and ATTRIBs), TEXT and MTEXT
(formatting codes stripped). Object coordinate systems (extrusion (0, 0, -1) on mirrored
blocks) are resolved through ezdxf's OCS and block matrices before anything is kept.

A damaged file is read again with ``ezdxf.recover``; what it repaired becomes map issues.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from isana.errors import MapError
from isana.io import dxf_load
from isana.io.dxf_reader import PROGRESS_STEP, EntityReader, short_error
from isana.io.dxf_units import (
    INSUNITS,
    PLAUSIBLE_EXTENT_M,
    UNIT_SCALES,
    UnitJudgement,
    gather_evidence,
    judge_units,
)
from isana.mapping.model import MapIssue
from isana.mapping.plan import FloorPlan

#: the most modelspace entities a plan may have (ezdxf reads about 15,000 a second)
MAX_ENTITIES = 2_000_000

__all__ = [
    "MAX_ENTITIES",
    "UNIT_SCALES",
    "parse_layer_rules",
    "read_floorplan",
]


#: categories a ``--layers`` rule may name
LAYER_CATEGORIES = ("wall", "door", "label", "furniture", "stairs", "elevator", "ignore")


def parse_layer_rules(text: str | Sequence[str] | None) -> tuple[tuple[str, str], ...]:
    """``"wall=A-WALL|Walls,door=Doors"`` -> ``(("wall", "A-WALL"), ("wall", "Walls"), ...)``.

    Patterns are case-insensitive shell globs (``A-WALL*``). MapError on an unknown category.
    """
    if text is None:
        return ()
    parts: list[str] = []
    for chunk in [text] if isinstance(text, str) else list(text):
        parts += [p for p in chunk.split(",") if p.strip()]
    rules: list[tuple[str, str]] = []
    for part in parts:
        if "=" not in part:
            raise MapError(
                f"--layers {part!r}: expected CATEGORY=LAYER (categories: {', '.join(LAYER_CATEGORIES)})"
            )
        cat, _, names = part.partition("=")
        cat = cat.strip().lower()
        if cat.endswith("s") and cat[:-1] in LAYER_CATEGORIES:
            cat = cat[:-1]
        if cat not in LAYER_CATEGORIES:
            raise MapError(
                f"--layers {part!r}: unknown category {cat!r}; use one of {', '.join(LAYER_CATEGORIES)}"
            )
        for name in names.split("|"):
            if name.strip():
                rules.append((cat, name.strip()))
    return tuple(rules)


@contextmanager
def map_errors(path: Path) -> Iterator[None]:
    """Turn ezdxf's and the OS's errors into one MapError naming the file."""
    import ezdxf

    try:
        yield
    except MapError:
        raise
    except OSError as err:
        raise MapError(f"{path}: cannot read the file ({err.strerror or err})") from None
    except (ezdxf.DXFError, UnicodeDecodeError, EOFError, ValueError, TypeError, KeyError, IndexError) as err:
        raise MapError(
            f"{path}: not a readable DXF file ({short_error(err)}); export it again as DXF"
        ) from err


def read_floorplan(
    path: str | Path,
    units: str | None = None,
    layers: str | Sequence[str] | Sequence[tuple[str, str]] | None = None,
    *,
    recover: bool = False,
    strict_extent: bool = False,
    progress: Callable[[str], None] | None = None,
) -> FloorPlan:
    """Read one DXF floor into a FloorPlan in metres.

    The unit is judged from the geometry (door swings, wall thicknesses, text and room sizes)
    with ``$INSUNITS`` as a hint; ``units`` (mm, cm, m, in, ft) forces it. ``layers`` are
    ``--layers`` rules (a string, or ``(category, pattern)`` pairs) stored for the classifier.
    A file ezdxf cannot read normally is read again with ``ezdxf.recover`` (or at once with
    ``recover=True``). A plan that is under 3 m or over 2 km across in the unit judged gets an
    ``implausible_extent`` issue; with ``strict_extent`` (the command line) it is refused
    unless ``units`` forced that unit. A plan of more than MAX_ENTITIES modelspace entities is
    refused; ``progress`` gets a line now and then while a large one is read.

    Raises:
        MapError: the file is missing, empty, not DXF, damaged beyond recovery, only external
            references, or not a plausible building in the unit judged.
    """
    p = Path(path)
    rules = _coerce_rules(layers)
    if units is not None and units not in UNIT_SCALES:
        raise MapError(f"--units {units!r}: expected one of {', '.join(UNIT_SCALES)}")
    data = _read_bytes(p)
    digest = hashlib.sha256(data).hexdigest()
    issues: list[MapIssue] = []
    with _captured_ezdxf_log() as log_lines, _gc_paused():
        doc = _open_document(p, data, recover, issues)
        with map_errors(p):
            total = _entity_count(doc, p)
            judged = _drawing_units(doc, units, issues, p, strict_extent)
            reader = EntityReader(doc, judged.metres_per_unit, plan_extent_m=judged.extent_m)
            report = None
            if progress is not None and total > PROGRESS_STEP:
                say = progress

                def report(n: int) -> None:
                    say(f"{p.name}: read {n} of {total} entities")

            reader.read_layout(doc.modelspace(), report)
    issues += reader.issues
    if log_lines:
        issues.append(
            MapIssue("dxf_warnings", f"{p.name}: ezdxf reported {len(log_lines)} problems while reading")
        )
        issues += [
            MapIssue("dxf_warning", f"{p.name}: {short_error(Exception(line))}") for line in log_lines[:20]
        ]
    if not reader.shapes and not reader.texts:
        raise MapError(_empty_reason(p, doc, data))
    return FloorPlan(
        source=str(p),
        shapes=tuple(reader.shapes),
        texts=tuple(reader.texts),
        units=judged.unit,
        metres_per_unit=judged.metres_per_unit,
        sha256=digest,
        layers=tuple(sorted(reader.layers_used)),
        layer_rules=rules,
        entity_counts=dict(sorted(reader.counts.items())),
        issues=tuple(issues),
        unit_reason=judged.reason,
    )


def _entity_count(doc: Any, p: Path) -> int:
    """Modelspace entities; MapError beyond MAX_ENTITIES (a plan that would take minutes)."""
    total = len(doc.modelspace())
    if total > MAX_ENTITIES:
        raise MapError(
            f"{p}: the drawing holds {total} entities, more than the {MAX_ENTITIES} a floor plan "
            "may have; delete hatches, furniture and other floors in CAD, or export one floor"
        )
    return total


def _empty_reason(p: Path, doc: Any, data: bytes) -> str:
    """Why modelspace gave nothing: only XREFs (named, with what to do), a cut-short file, or empty."""
    xrefs = []
    for block in doc.blocks:
        b = block.block
        if b is not None and (b.is_xref or b.is_xref_overlay):
            path = str(b.dxf.get("xref_path", "") or "").replace("\\", "/")
            xrefs.append(f"{block.name} ({path})" if path else str(block.name))
    refs = {str(e.dxf.name) for e in doc.modelspace().query("INSERT")}
    if xrefs:
        used = [x for x in xrefs if x.split(" (", 1)[0] in refs] or xrefs
        return (
            f"{p}: the plan is only external references (XREFs), and their drawings are not in this "
            f"file: {'; '.join(used[:8])}; bind the XREFs in CAD (or export each as DXF) and try again"
        )
    if b"EOF" not in data[-64:].upper():
        return (
            f"{p}: the DXF file is truncated (no EOF marker) and nothing in it is readable; export it again"
        )
    return f"{p}: the drawing's modelspace holds no geometry; is this the right file?"


@contextmanager
def _gc_paused() -> Iterator[None]:
    """No cyclic garbage collection while a drawing is read: ezdxf's document is millions of
    live objects that every full collection would walk again (measured: a third of the read on
    a 50,000-entity plan); what the read leaves is collected as usual afterwards."""
    import gc

    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


@contextmanager
def _captured_ezdxf_log() -> Iterator[list[str]]:
    """Collect ezdxf's log messages (it warns while recovering) instead of letting them reach stderr:
    the command line prints one line, and the map lists them as issues."""
    import logging

    lines: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            if record.levelno >= logging.WARNING:
                lines.append(record.getMessage())

    logger = logging.getLogger("ezdxf")
    handler = _Collect()
    old_propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield lines
    finally:
        logger.removeHandler(handler)
        logger.propagate = old_propagate


def _coerce_rules(layers: Any) -> tuple[tuple[str, str], ...]:
    if layers is None:
        return ()
    if isinstance(layers, str):
        return parse_layer_rules(layers)
    items = list(layers)
    if all(isinstance(i, str) for i in items):
        return parse_layer_rules(items)
    out = []
    for item in items:
        cat, pat = item
        out += list(parse_layer_rules(f"{cat}={pat}"))
    return tuple(out)


def _read_bytes(p: Path) -> bytes:
    if not p.exists():
        raise MapError(f"{p}: no such file; check the path")
    if not p.is_file():
        raise MapError(f"{p}: is not a file (expected a DXF floor plan)")
    try:
        data = p.read_bytes()
    except OSError as err:
        raise MapError(f"{p}: cannot read the file ({err.strerror or err})") from None
    if not data.strip():
        raise MapError(f"{p}: the file is empty; expected a DXF floor plan")
    return data


def _looks_like_dxf(data: bytes) -> bool:
    if data.startswith(b"AutoCAD Binary DXF"):
        return True
    head = data[:4096]
    if b"\x00" in head:
        return False
    text = head.decode("latin-1").upper()
    return "SECTION" in text or "EOF" in text.strip()[-8:]


def _open_document(p: Path, data: bytes, recover: bool, issues: list[MapIssue]) -> Any:
    from ezdxf import recover as dxf_recover

    if not _looks_like_dxf(data):
        raise MapError(f"{p}: not a DXF file (no SECTION header found); export the plan as DXF")
    if not recover:
        try:
            return dxf_load.readfile(p)
        except OSError as err:
            raise MapError(f"{p}: cannot read the file ({err.strerror or err})") from None
        except Exception:  # noqa: BLE001 - any damage: fall back to the recover module below
            pass
    try:
        doc, auditor = dxf_recover.readfile(str(p))
    except Exception as err:  # noqa: BLE001 - any failure of recovery means unusable input
        raise MapError(f"{p}: not a readable DXF file, even in recover mode ({short_error(err)})") from None
    fixes = list(getattr(auditor, "fixes", []))
    errors = list(getattr(auditor, "errors", []))
    issues.append(
        MapIssue(
            "recovered",
            f"{p.name}: damaged DXF read in recover mode ({len(fixes)} fixes, {len(errors)} unfixed errors)",
        )
    )
    for entry in (fixes + errors)[:20]:
        issues.append(MapIssue("recover_fix", f"{p.name}: {short_error(Exception(entry.message))}"))
    return doc


def _drawing_units(
    doc: Any, units: str | None, issues: list[MapIssue], p: Path, strict: bool
) -> UnitJudgement:
    """The unit the geometry shows (``$INSUNITS`` a hint, ``--units`` forces); an implausible
    extent is refused unless forced, and then reported."""
    code = doc.header.get("$INSUNITS", 0)
    try:
        header = INSUNITS.get(int(code))
    except (TypeError, ValueError):
        header = None
    judged = judge_units(gather_evidence(doc), header, units)
    lo, hi = PLAUSIBLE_EXTENT_M
    if judged.extent_m > 0 and not lo <= judged.extent_m <= hi:
        size = "too small" if judged.extent_m < lo else "too large"
        what = (
            f"in {judged.unit} the plan is {judged.extent_m:.3g} m across, {size} for a building "
            f"({lo:g} m to {hi / 1000:g} km)"
        )
        if strict and units is None:
            raise MapError(f"{p}: {what}; pass --units mm|cm|m|in|ft if you know the unit")
        kept = "kept because --units says so" if units else "check the unit (--units)"
        issues.append(MapIssue("implausible_extent", f"{p.name}: {what}; {kept}"))
    if judged.disagrees:
        issues.append(MapIssue("units_from_geometry", f"{p.name}: {judged.reason}"))
    elif judged.header_unit is None and units is None:
        issues.append(MapIssue("units_guessed", f"{p.name}: {judged.reason}; pass --units to be sure"))
    return judged
