"""``isana record recover BAG``: make a recording that was cut off replayable, in place.

A ROS1 ``.bag`` killed while recording has no index; an ``.mcap`` recording leaves only its
``X.mcap.partial/`` folder with an MCAP file that has no footer; a ROS 2 folder has no
``metadata.yaml``. Each is salvaged record by record (:mod:`~isana.io.bags.salvage`) and written
again with the same topics, types and message bytes: into a temporary folder beside it first,
then moved into place, so a crash during recovery loses nothing either. A bag that opens
already is left alone ("nothing to do").
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from isana.errors import BagError
from isana.io.bags.salvage import SalvagedBag, salvage_mcap, salvage_ros1
from isana.io.safe_files import PRIVATE_DIR_MODE, PRIVATE_FILE_MODE

__all__ = ["RecoverResult", "partial_of", "recover_bag"]

_ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"


@dataclass(frozen=True)
class RecoverResult:
    """What recovery did: nothing (the bag was whole) or how much it kept."""

    path: Path
    recovered: bool
    messages: int = 0
    topics: int = 0
    duration_s: float = 0.0
    note: str = ""

    def describe(self) -> str:
        """One line for the user."""
        if not self.recovered:
            return f"{self.path}: the recording is complete; nothing to recover"
        return (f"{self.path}: recovered {self.messages} messages on {self.topics} topics "
                f"({self.duration_s:.1f} s of recording){'; ' + self.note if self.note else ''}")


def partial_of(path: Path) -> Path:
    """Where an ``.mcap`` recording lives until it is finished."""
    return path.with_name(path.name + ".partial")


def _opens(path: Path) -> bool:
    """Whether rosbags opens the bag (index or summary intact)."""
    from rosbags.highlevel import AnyReader

    try:
        with AnyReader([path]):
            return True
    except Exception:  # noqa: BLE001 - any reader failure means 'needs recovery'
        return False


def recover_bag(path: str | Path) -> RecoverResult:
    """Recover ``path`` in place (see the module doc); BagError when there is nothing to salvage."""
    p = Path(path)
    if p.suffix == ".bag":
        return _recover_ros1(p)
    if p.suffix == ".mcap":
        return _recover_mcap_file(p)
    if p.is_dir():
        return _recover_ros2_folder(p)
    if not p.exists():
        raise BagError(f"{p}: no such bag; give the path the recording was made to")
    raise BagError(f"{p}: unknown bag file type {p.suffix!r}; expected a .bag, an .mcap or a ROS 2 "
                   "bag folder")


def _regular(p: Path) -> None:
    if not p.exists():
        raise BagError(f"{p}: no such bag; give the path the recording was made to")
    if not p.is_file():
        raise BagError(f"{p}: is not a regular file; expected a recording")


def _checked(p: Path, bag: SalvagedBag) -> SalvagedBag:
    if not bag.messages:
        why = f" ({bag.stop_reason})" if bag.stop_reason else ""
        raise BagError(f"{p}: no complete message was written before the recording was cut off{why}; "
                       "there is nothing to replay")
    return bag


def _result(p: Path, bag: SalvagedBag) -> RecoverResult:
    stamps = [t for _, t, _ in bag.messages]
    used = {cid for cid, _, _ in bag.messages}
    note = "the last incomplete part was dropped" if bag.stop_reason else ""
    return RecoverResult(p, True, len(bag.messages), len(used), (max(stamps) - min(stamps)) / 1e9, note)


def _recover_ros1(p: Path) -> RecoverResult:
    _regular(p)
    with p.open("rb") as fh:
        bag = salvage_ros1(fh)
    if bag.complete and _opens(p):
        return RecoverResult(p, False)
    _checked(p, bag)
    with _workdir(p) as work:
        out = work / p.name
        _write_ros1(out, bag)
        os.replace(out, p)
    return _result(p, bag)


def _recover_mcap_file(p: Path) -> RecoverResult:
    partial = partial_of(p)
    if p.exists():
        _regular(p)
        with p.open("rb") as fh:
            bag = salvage_mcap(fh)
        if bag.complete and _opens(p):
            if partial.is_dir():
                return RecoverResult(p, False, note=f"{partial.name} is left as it is")
            return RecoverResult(p, False)
        source = p
    elif partial.is_dir():
        files = sorted(partial.glob("*.mcap"))
        if not files:
            raise BagError(f"{partial}: holds no .mcap file; nothing to recover")
        bag = _salvage_files(files)
        source = partial
    else:
        raise BagError(f"{p}: no such bag (and no {partial.name} folder of a cut-off recording)")
    _checked(source, bag)
    with _workdir(p) as work:
        folder = work / "bag"
        _write_ros2(folder, bag)
        os.replace(folder / "bag.mcap", p)
        os.chmod(p, PRIVATE_FILE_MODE)
    if source == partial:
        shutil.rmtree(partial, ignore_errors=True)
    return _result(p, bag)


def _recover_ros2_folder(p: Path) -> RecoverResult:
    if (p / "metadata.yaml").is_file() and _opens(p):
        return RecoverResult(p, False)
    files = sorted(p.glob("*.mcap"))
    if not files:
        if list(p.glob("*.db3")):
            raise BagError(f"{p}: a sqlite3 ROS 2 bag without metadata.yaml; rebuild it with "
                           f"'ros2 bag reindex {p}'")
        raise BagError(f"{p}: is a folder but holds no .mcap recording; nothing to recover")
    bag = _checked(p, _salvage_files(files))
    with _workdir(p) as work:
        _write_ros2(work / p.name, bag)
        os.rename(p, work / ".old")
        os.rename(work / p.name, p)
    return _result(p, bag)


def _salvage_files(files: list[Path]) -> SalvagedBag:
    bag = SalvagedBag()
    for f in files:
        with f.open("rb") as fh:
            part = salvage_mcap(fh)
        for cid, conn in part.connections.items():
            bag.connections.setdefault(cid, conn)
        bag.messages.extend(part.messages)
        bag.stop_reason = bag.stop_reason or part.stop_reason
        bag.compression = part.compression
    return bag


@contextlib.contextmanager
def _workdir(p: Path) -> Any:
    """A private temporary folder beside ``p`` (same file system, so renames are atomic)."""
    work = Path(tempfile.mkdtemp(dir=p.parent, prefix=f".{p.name}.recover-"))
    try:
        yield work
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _write_ros1(out: Path, bag: SalvagedBag) -> None:
    from rosbags.rosbag1 import Writer

    writer = Writer(out)
    if bag.compression in ("bz2", "lz4"):
        writer.set_compression(Writer.CompressionFormat[bag.compression.upper()])
    writer.open()
    conns: dict[int, Any] = {}
    made: dict[tuple[str, str, str, str | None, int | None], Any] = {}
    for cid, c in sorted(bag.connections.items()):
        key = (c.topic, c.msgtype, c.digest, c.callerid, c.latching)
        if key not in made:
            made[key] = writer.add_connection(c.topic, c.msgtype, msgdef=c.msgdef, md5sum=c.digest,
                                              callerid=c.callerid, latching=c.latching)
        conns[cid] = made[key]
    for cid, stamp, data in bag.messages:
        if cid in conns:
            writer.write(conns[cid], stamp, data)
    writer.close()
    os.chmod(out, PRIVATE_FILE_MODE)


def _write_ros2(folder: Path, bag: SalvagedBag) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    from isana.io.bags.messages import CdrDecoder

    writer = Writer(folder, version=8, storage_plugin=StoragePlugin.MCAP)
    compressed = bool(bag.messages) and all(d.startswith(_ZSTD_MAGIC) for _, _, d in bag.messages[:20])
    if compressed:  # per-message zstd (a ROS 2 folder recorded with compression)
        from rosbags.rosbag2 import CompressionFormat, CompressionMode

        writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    writer.open()
    decoder = CdrDecoder()
    conns: dict[int, Any] = {}
    for cid, c in sorted(bag.connections.items()):
        decoder.register(c.msgtype, c.schema_encoding, c.msgdef)
        conns[cid] = writer.add_connection(c.topic, c.msgtype, msgdef=c.msgdef or None,
                                           rihs01=decoder.rihs01(c.msgtype),
                                           serialization_format=c.encoding,
                                           typestore=None if c.msgdef else decoder.typestore)
    for cid, stamp, data in bag.messages:
        if cid in conns:
            writer.write(conns[cid], stamp, _unzstd(data) if compressed else data)
    writer.close()
    from isana.io.bags.writer import MARKER

    (folder / MARKER).write_text("a recording made by isana\n", encoding="utf-8")
    os.chmod(folder, PRIVATE_DIR_MODE)
    for child in folder.iterdir():
        os.chmod(child, PRIVATE_FILE_MODE)


def _unzstd(data: bytes) -> bytes:
    try:
        from compression import zstd  # type: ignore[import-not-found]
    except ImportError:
        from backports import zstd  # type: ignore[import-not-found,no-redef]
    return bytes(zstd.decompress(data))
