"""Private, symlink-proof file writes and bounded, regular-file-only reads.

Files that hold a trajectory, a name or speech (session logs, settings, recordings, review
output) are written 0600 in 0700 folders, existing ones included. A write never follows a
symlink planted at the output path (``O_NOFOLLOW``), and a whole-file write goes through a
``tempfile`` in the target folder (``O_EXCL``, unpredictable name) and an atomic ``os.replace``,
so a crash leaves the old file or the new one, never half of one. Reads refuse devices, FIFOs
and oversized files before reading a byte, so ``/dev/zero`` or a pipe cannot hang a command.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from isana.errors import InputFileError, IsanaError, UsageError

__all__ = [
    "PRIVATE_DIR_MODE",
    "PRIVATE_FILE_MODE",
    "atomic_write",
    "chmod_private",
    "open_private",
    "private_dir",
    "read_regular_bytes",
    "read_regular_text",
    "regular_file",
    "write_private_bytes",
    "write_private_text",
]

PRIVATE_FILE_MODE = 0o600
PRIVATE_DIR_MODE = 0o700

_ErrorType = type[IsanaError]


def private_dir(path: str | Path, *, error: _ErrorType = UsageError) -> Path:
    """Create ``path`` (and parents) as needed and make it 0700; refuse a symlink or a non-folder."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True, mode=PRIVATE_DIR_MODE)
        st = os.lstat(p)
    except OSError as err:
        raise error(f"{p}: cannot create the folder ({err.strerror}); choose another path") from None
    if stat.S_ISLNK(st.st_mode):
        target = os.stat(p, follow_symlinks=True)
        if not stat.S_ISDIR(target.st_mode):
            raise error(f"{p}: is a symlink to something that is not a folder; choose another path")
        return p  # a user's own link to a folder: written into, not re-moded
    if not stat.S_ISDIR(st.st_mode):
        raise error(f"{p}: exists and is not a folder; choose another path")
    if stat.S_IMODE(st.st_mode) != PRIVATE_DIR_MODE and st.st_uid == os.getuid():
        with contextlib.suppress(OSError):
            os.chmod(p, PRIVATE_DIR_MODE)
    return p


def chmod_private(path: str | Path) -> None:
    """Make an existing regular file 0600 (never following a symlink)."""
    p = Path(path)
    with contextlib.suppress(OSError):
        st = os.lstat(p)
        if stat.S_ISREG(st.st_mode) and stat.S_IMODE(st.st_mode) != PRIVATE_FILE_MODE:
            os.chmod(p, PRIVATE_FILE_MODE)


def open_private(path: str | Path, *, append: bool = False, error: _ErrorType = UsageError) -> int:
    """A write descriptor on ``path``, 0600, truncated unless ``append``; refuses symlinks,
    FIFOs and sockets (checked on the opened descriptor, so nothing can be swapped in between).
    A character device named directly (``/dev/null``) is written as it is."""
    p = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags | (os.O_APPEND if append else 0), PRIVATE_FILE_MODE)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise error(f"{p}: is a symlink; refusing to write through it "
                        "(remove the link or choose another path)") from None
        if err.errno == errno.ENXIO:
            raise error(f"{p}: is a pipe or socket, not a file; choose another path") from None
        raise
    try:
        st = os.fstat(fd)
        os.set_blocking(fd, True)
        if stat.S_ISCHR(st.st_mode):
            return fd  # /dev/null, /dev/full, a terminal: named by the user, nothing to truncate
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{p}: is not a regular file; choose another path")
        if not append:
            os.ftruncate(fd, 0)
        if stat.S_IMODE(st.st_mode) != PRIVATE_FILE_MODE:
            os.fchmod(fd, PRIVATE_FILE_MODE)  # an existing file keeps its old mode otherwise
    except BaseException:
        os.close(fd)
        raise
    return fd


@contextlib.contextmanager
def atomic_write(path: str | Path, *, binary: bool = False, private: bool = True,
                 error: _ErrorType = UsageError) -> Iterator[IO[Any]]:
    """Write a whole file through a temp file in its folder and ``os.replace`` it into place.

    The temp file comes from :mod:`tempfile` (``O_EXCL``, random name, 0600); on any error it is
    removed and the old file is untouched. A symlink at ``path`` is replaced, its target never
    written. ``private=False`` gives the file the usual 0644-after-umask mode instead.
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        st = None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise error(f"{p}: is a folder; give a file name")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{p.name}.", suffix=".tmp")
    try:
        if not private:
            umask = os.umask(0)
            os.umask(umask)
            os.fchmod(fd, 0o666 & ~umask)
        fh: IO[Any] = os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8")
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_private_text(path: str | Path, text: str, *, error: _ErrorType = UsageError) -> None:
    """Atomically write ``text`` (UTF-8) to ``path`` with mode 0600."""
    with atomic_write(path, error=error) as fh:
        fh.write(text)


def write_private_bytes(path: str | Path, data: bytes, *, error: _ErrorType = UsageError) -> None:
    """Atomically write ``data`` to ``path`` with mode 0600."""
    with atomic_write(path, binary=True, error=error) as fh:
        fh.write(data)


def regular_file(path: str | Path, what: str, *, max_bytes: int | None = None,
                 error: _ErrorType = InputFileError) -> Path:
    """``path`` when it is an existing regular file (symlinks followed) no bigger than
    ``max_bytes``; else ``error`` naming it, what it is and what to do."""
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{p}: no such {what}; check the path") from None
    except OSError as err:
        raise error(f"{p}: cannot read the {what} ({err.strerror})") from None
    _check_stat(p, st, what, max_bytes, error)
    return p


def _check_stat(p: Path, st: os.stat_result, what: str, max_bytes: int | None,
                error: _ErrorType) -> None:
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{p}: is a folder, not a {what}; give the file")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{p}: is a device, pipe or socket, not a {what}; give a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise error(f"{p}: is {st.st_size:,} bytes, over the {max_bytes:,}-byte limit for a {what}")


def read_regular_bytes(path: str | Path, what: str, *, max_bytes: int,
                       error: _ErrorType = InputFileError) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``, checked on the opened descriptor
    (``O_NONBLOCK`` so a FIFO cannot block the open)."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error(f"{p}: no such {what}; check the path") from None
    except OSError as err:
        raise error(f"{p}: cannot read the {what} ({err.strerror})") from None
    try:
        _check_stat(p, os.fstat(fd), what, max_bytes, error)
        os.set_blocking(fd, True)
        chunks: list[bytes] = []
        total = 0
        while True:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:  # grew while we read it
                raise error(f"{p}: is over the {max_bytes:,}-byte limit for a {what}")
        return b"".join(chunks)
    except OSError as err:
        raise error(f"{p}: cannot read the {what} ({err.strerror})") from None
    finally:
        os.close(fd)


def read_regular_text(path: str | Path, what: str, *, max_bytes: int,
                      error: _ErrorType = InputFileError) -> str:
    """A regular UTF-8 text file of at most ``max_bytes``; ``error`` when it is not UTF-8."""
    data = read_regular_bytes(path, what, max_bytes=max_bytes, error=error)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise error(f"{Path(path)}: not UTF-8 text (byte {err.start}); expected a {what}") from None
