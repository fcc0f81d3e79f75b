"""Control-point CSV files: ``x_src,y_src,x_map,y_map`` (+ optional ``label``, ``level``).

The source frame is the odometry / area-description frame; the map frame is the semantic map's.
A sighted helper records points during a session (:func:`append_control_point`), and
``isana align`` / ``isana replay --align`` read them back (:func:`read_control_points`).
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from isana.errors import AlignmentError, InputFileError
from isana.io.limits import LIMITS
from isana.io.safe_files import open_private, read_regular_bytes, write_private_text
from isana.localization.align import Alignment, ControlPoint, align_control_points
from isana.localization.place import locate_spoken_place

if TYPE_CHECKING:
    from isana.mapping.model import SemanticMap
    from isana.types import Pose

__all__ = [
    "COLUMNS",
    "alignment_from_csv",
    "append_control_point",
    "read_control_points",
    "record_control_point",
    "write_control_points",
]

#: the required columns, in the order written
COLUMNS = ("x_src", "y_src", "x_map", "y_map")
_OPTIONAL = ("label", "level")


#: a coordinate beyond this (metres) is no building; it would overflow the alignment's sums
MAX_ABS_M = 1.0e7


def read_control_points(path: str | Path) -> list[ControlPoint]:
    """The control points of a CSV file; :class:`InputFileError` names the bad line.

    Blank lines and lines starting with ``#`` are skipped; extra columns are ignored.
    """
    p = Path(path)
    expected = f"expected a CSV with header {','.join(COLUMNS)}"
    if not p.exists():
        raise InputFileError(f"{p}: no such control-point file; {expected}")
    data = read_regular_bytes(p, "control-point CSV", max_bytes=LIMITS.text_file_bytes_max)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputFileError(f"{p}: not UTF-8 text; {expected}") from None
    lines = [(n, line) for n, line in enumerate(text.splitlines(), 1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputFileError(f"{p}: empty control-point file; expected a header {','.join(COLUMNS)} "
                             "and one line per point")
    header_no, header_line = lines[0]
    header = [h.strip().lower() for h in _fields(p, header_no, header_line)]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise InputFileError(f"{p}:{header_no}: header {','.join(header)!s} lacks column(s) "
                             f"{', '.join(missing)}; expected {','.join(COLUMNS)}")
    index = {name: header.index(name) for name in (*COLUMNS, *_OPTIONAL) if name in header}
    points: list[ControlPoint] = []
    for lineno, line in lines[1:]:
        row = _fields(p, lineno, line)
        if len(row) > len(header) and any(cell.strip() for cell in row[len(header):]):
            raise InputFileError(
                f"{p}:{lineno}: {len(row)} fields but the header names {len(header)}; a decimal "
                "comma ('1,5')? write numbers with a point (1.5)")
        if len(row) < len(header):
            row = row + [""] * (len(header) - len(row))
        values: list[float] = []
        for name in COLUMNS:
            cell = row[index[name]].strip()
            try:
                value = float(cell)
            except ValueError:
                hint = " (a decimal comma? write 1.5, not 1,5)" if "," in cell else ""
                raise InputFileError(f"{p}:{lineno}: {name} {cell[:40]!r} is not a number{hint}; "
                                     f"expected {','.join(COLUMNS)} in metres") from None
            if not math.isfinite(value):
                raise InputFileError(f"{p}:{lineno}: {name} must be finite, found {cell!r}")
            if abs(value) > MAX_ABS_M:
                raise InputFileError(f"{p}:{lineno}: {name} {cell!r} is out of range (more than "
                                     f"{MAX_ABS_M:g} m); control points are in metres")
            values.append(value)
        label = row[index["label"]].strip() if "label" in index else ""
        level: int | None = None
        if "level" in index and row[index["level"]].strip():
            cell = row[index["level"]].strip()
            try:
                level = int(cell)
            except ValueError:
                raise InputFileError(f"{p}:{lineno}: level {cell!r} is not a whole number") from None
        points.append(ControlPoint(values[0], values[1], values[2], values[3], label, level))
    return points


def _fields(p: Path, lineno: int, line: str) -> list[str]:
    """One CSV line's fields; InputFileError for an overlong field or broken quoting."""
    limit = LIMITS.text_field_chars_max
    if len(line) > LIMITS.text_line_chars_max:
        raise InputFileError(f"{p}:{lineno}: a line of {len(line):,} characters; is this a "
                             "control-point CSV?")
    try:
        row = next(csv.reader([line]))
    except csv.Error as err:
        raise InputFileError(f"{p}:{lineno}: not a CSV line ({err})") from None
    if any(len(cell) > limit for cell in row):
        raise InputFileError(f"{p}:{lineno}: a field of more than {limit:,} characters; "
                             "is this a control-point CSV?")
    return row


def _format_rows(points: Iterable[ControlPoint], with_header: bool) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    if with_header:
        writer.writerow([*COLUMNS, *_OPTIONAL])
    for pt in points:
        writer.writerow([repr(float(pt.x_src)), repr(float(pt.y_src)), repr(float(pt.x_map)),
                         repr(float(pt.y_map)), pt.label, "" if pt.level is None else pt.level])
    return buf.getvalue()


def write_control_points(path: str | Path, points: Iterable[ControlPoint]) -> Path:
    """Write a control-point CSV (header + one line per point), replacing the file atomically."""
    p = Path(path)
    try:  # a tempfile temp + os.replace (never a predictable CP.csv.tmp), 0600: positions
        write_private_text(p, _format_rows(points, True), error=InputFileError)
    except OSError as err:
        raise InputFileError(f"{p}: cannot write control points ({err.strerror})") from None
    return p


def append_control_point(path: str | Path, point: ControlPoint) -> Path:
    """Append one recorded point, creating the file with its header when it does not exist.

    The line is flushed before returning so a crash later in the session keeps it.
    """
    p = Path(path)
    try:
        new = not p.exists() or p.stat().st_size == 0
        if not new:
            with p.open("r", encoding="utf-8-sig") as fh:
                first = fh.readline().strip().lower()
            missing = [c for c in COLUMNS if c not in first.split(",")]
            if missing:
                raise InputFileError(f"{p}: not a control-point file (header {first!r} lacks "
                                     f"{', '.join(missing)}); choose another file")
        fd = open_private(p, append=True, error=InputFileError)  # no symlink followed, 0600
        with os.fdopen(fd, "a", encoding="utf-8", newline="") as fh:
            fh.write(_format_rows([point], new))
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as err:
        raise InputFileError(f"{p}: cannot append the control point ({err.strerror})") from None
    return p


def alignment_from_csv(path: str | Path, *, allow_scale: bool = False) -> Alignment:
    """Read a control-point CSV and fit the alignment (what ``replay --align`` needs)."""
    points = read_control_points(path)
    try:
        return align_control_points(points, allow_scale=allow_scale)
    except AlignmentError as err:
        raise AlignmentError(f"{Path(path)}: {err}") from None


def record_control_point(path: str | Path, source_pose: Pose, smap: SemanticMap, spoken: str) -> ControlPoint:
    """Record where the helper says the user stands ("I am at room 601's door") against the
    pose source's own (unaligned) position, append it to ``path`` and return it.

    ``source_pose`` is in the odometry / area-description frame; its level chooses among
    same-named places. Raises ``PlanningError`` for an unknown place (with suggestions).
    """
    target = locate_spoken_place(smap, spoken, level=source_pose.level)
    point = ControlPoint(source_pose.x_m, source_pose.y_m, target.x_m, target.y_m, target.name,
                         target.level)
    append_control_point(path, point)
    return point
