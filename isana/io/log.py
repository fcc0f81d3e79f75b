"""Session logs: JSON lines, one record a line, flushed as written, file mode 0600.

The first line is the header ``{"type": "session", "schema": 1, "t": 0.0, ...}``; every line has
``t`` (seconds since the session's first stamp, from engine time, never the wall clock) and
``type``. The reader tolerates a truncated last line (a crash mid-write) and counts, rather than
fails on, unparsable lines elsewhere.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import json
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import IO, Any

from isana.errors import LogError, LogWriteError
from isana.jsonable import dump_json
from isana.records import SCHEMA, LogRecord, SessionHeader, parse_record

__all__ = [
    "LOG_DIR_ENV",
    "SCHEMA",
    "SessionLog",
    "SessionLogWriter",
    "default_log_dir",
    "default_log_path",
    "iter_records",
    "read_log",
]

LOG_DIR_ENV = "ISANA_LOG_DIR"
#: header fields that depend on the wall clock or machine (ignored when comparing replays)
VOLATILE_HEADER_FIELDS = ("started_at", "host", "isana_version", "argv")


def default_log_dir() -> Path:
    """The logs folder: ``$ISANA_LOG_DIR`` or ``logs/`` under the current directory."""
    return Path(os.environ.get(LOG_DIR_ENV) or "logs")


def default_log_path(prefix: str = "session") -> Path:
    """A new log path in :func:`default_log_dir` named by the wall-clock time."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    return default_log_dir() / f"{prefix}-{stamp}.jsonl"


class SessionLogWriter:
    """Writes a session log line by line; every write is flushed to the OS before returning.

    A failure to write (disk full, folder gone) raises :class:`LogWriteError` naming the file,
    so the caller can tell the user instead of silently losing the record.
    """

    def __init__(self, path: str | Path, header: SessionHeader | Mapping[str, Any], *,
                 fsync: bool = False) -> None:
        self.path = Path(path)
        self._fsync = fsync
        self._fh: IO[str] | None = None
        self.lines_written = 0
        try:
            if self.path.parent and not self.path.parent.exists():
                self.path.parent.mkdir(parents=True, exist_ok=True)
            from isana.io.safe_files import open_private

            fd = open_private(self.path, error=LogWriteError)  # no symlink, 0600, regular file
        except LogWriteError:
            raise
        except OSError as err:
            raise LogWriteError(f"{self.path}: cannot create the session log ({err.strerror}); "
                                f"choose another folder with --log or {LOG_DIR_ENV}") from None
        self._fh = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
        if not isinstance(header, SessionHeader):
            fields = dict(header)
            header = SessionHeader(map=fields.pop("map", None), source=str(fields.pop("source", "")),
                                   trainee=fields.pop("trainee", None),
                                   started_at=fields.pop("started_at", None), fields=fields)
        if header.started_at is None:
            header = replace(header, started_at=_dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"))
        self.header = header
        record = header.to_json()
        try:
            self._write_line(record)
        except LogWriteError:
            self._abandon()
            raise

    def write(self, record_type: str, t: float, **fields: Any) -> None:
        """Append one record ``{"t": t, "type": record_type, **fields}`` and flush it."""
        record: dict[str, Any] = {"t": t, "type": record_type}
        record.update(fields)
        self._write_line(record)

    def write_record(self, record: LogRecord | Mapping[str, Any]) -> None:
        """Append a typed record (or an object that already holds ``t`` and ``type``)."""
        if isinstance(record, LogRecord):
            fields = record.to_json()
            self.write(fields.pop("type"), fields.pop("t"), **fields)
            return
        if "t" not in record or "type" not in record:
            raise ValueError("a log record needs 't' and 'type'")
        self._write_line(dict(record))

    def _write_line(self, record: Mapping[str, Any]) -> None:
        if self._fh is None:
            raise LogWriteError(f"{self.path}: the session log is already closed")
        line = dump_json(record) + "\n"
        try:
            self._fh.write(line)
            self._fh.flush()
            if self._fsync:
                os.fsync(self._fh.fileno())
        except OSError as err:
            self._abandon()
            hint = "free some disk space" if err.errno == errno.ENOSPC else "check the logs folder"
            raise LogWriteError(f"{self.path}: could not write the session log ({err.strerror}); "
                                f"{hint}") from None
        self.lines_written += 1

    def _abandon(self) -> None:
        """Drop the file handle after a failed write without raising again."""
        fh, self._fh = self._fh, None
        if fh is not None:
            # CPython closes the descriptor even when the final flush fails; the caller
            # reports the lost write, so a second error here adds nothing.
            with contextlib.suppress(OSError):
                fh.close()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._fh is not None:
            try:
                self._fh.close()
            except OSError as err:
                raise LogWriteError(f"{self.path}: could not close the session log ({err.strerror})") \
                    from None
            finally:
                self._fh = None

    def __enter__(self) -> SessionLogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass(frozen=True, slots=True)
class SessionLog:
    """A parsed session log: the header, the records after it, and what could not be read."""

    path: Path
    header: dict[str, Any]
    records: list[dict[str, Any]] = field(default_factory=list)
    truncated: bool = False
    skipped_lines: int = 0

    def of_type(self, record_type: str) -> list[dict[str, Any]]:
        """The records of one type, in order."""
        return [r for r in self.records if r.get("type") == record_type]

    def typed(self) -> list[LogRecord]:
        """The records as :mod:`isana.records` values; a malformed one raises a
        :class:`LogError` naming this file, the record type and the field."""
        out = []
        for rec in self.records:
            try:
                out.append(parse_record(rec))
            except LogError as err:
                raise LogError(f"{self.path}: {err}") from None
        return out

    def typed_header(self) -> SessionHeader:
        """The header as a :class:`~isana.records.SessionHeader`."""
        try:
            return SessionHeader.from_json(self.header)
        except LogError as err:
            raise LogError(f"{self.path}: {err}") from None


def iter_records(lines: Iterable[str]) -> Iterator[tuple[int, dict[str, Any] | None]]:
    """(line number, record or None when the line is not a JSON object with t and type)."""
    for lineno, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except (ValueError, RecursionError):  # not JSON, a 5,000-digit integer, nesting too deep
            yield lineno, None
            continue
        if not isinstance(obj, dict) or "type" not in obj or not isinstance(obj.get("t"), (int, float)):
            yield lineno, None
            continue
        yield lineno, obj


def read_log(path: str | Path) -> SessionLog:
    """Read a session log; a truncated last line is dropped and reported as ``truncated``.

    Raises :class:`LogError` when the file is missing, not text, or has no session header.
    """
    p = Path(path)
    if not p.is_file():
        raise LogError(f"{p}: no such session log; check the path")
    try:
        raw = p.read_bytes()
    except OSError as err:
        raise LogError(f"{p}: cannot read the session log ({err.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise LogError(f"{p}: not a session log (not UTF-8 text); expected JSON lines "
                       "written by isana") from None
    lines = text.split("\n")
    ends_cleanly = text.endswith("\n")
    parsed = list(iter_records(lines))
    if not parsed:
        raise LogError(f"{p}: empty session log; expected a first line "
                       '{"type":"session","schema":1,...}')
    last_lineno = max(n for n, _ in parsed)
    first_lineno, header = parsed[0]
    if header is None or header.get("type") != "session":
        raise LogError(f"{p}: line {first_lineno} is not a session header; expected "
                       '{"type":"session","schema":1,...} (is this an isana log?)')
    schema = header.get("schema")
    if schema != SCHEMA:
        raise LogError(f"{p}: session log schema {schema!r} is not supported (this isana reads "
                       f"schema {SCHEMA})")
    records: list[dict[str, Any]] = []
    skipped = 0
    truncated = False
    for lineno, rec in parsed[1:]:
        if rec is None:
            if lineno == last_lineno and not ends_cleanly:
                truncated = True
            else:
                skipped += 1
            continue
        records.append(rec)
    return SessionLog(path=p, header=dict(header), records=records, truncated=truncated,
                      skipped_lines=skipped)
