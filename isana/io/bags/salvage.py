"""Salvage a bag file that was cut off (killed, power lost): its connections and every message
written completely before the cut, read record by record without the index the writer never
wrote. ROS1 ``.bag`` (chunks none/bz2/lz4) and MCAP (chunks none/zstd/lz4) are understood.

A record that runs past the end of the file or does not parse ends the salvage there: what came
before it is kept, nothing after it is guessed.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import BinaryIO

__all__ = ["ROS1_MAGIC", "MCAP_MAGIC", "SalvagedBag", "SalvagedConnection", "salvage_mcap",
           "salvage_ros1"]

ROS1_MAGIC = b"#ROSBAG V2.0\n"
MCAP_MAGIC = b"\x89MCAP0\r\n"
#: a record bigger than this is damage, not data (a 4K depth frame is 16 MB)
_MAX_RECORD_BYTES = 256 * 1024 * 1024


@dataclass(frozen=True)
class SalvagedConnection:
    """One topic's connection as the bag declared it (msgdef as written, for a faithful copy)."""

    cid: int
    topic: str
    msgtype: str  #: normalised ``pkg/msg/Type``
    msgdef: str
    digest: str = ""  #: ROS1 md5sum
    encoding: str = "cdr"  #: MCAP message encoding
    schema_encoding: str = "ros2msg"
    callerid: str | None = None
    latching: int | None = None


@dataclass
class SalvagedBag:
    """What was recovered: connections by id, messages (cid, time ns, raw bytes) in file order."""

    connections: dict[int, SalvagedConnection] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    compression: str = "none"
    complete: bool = False  #: the file had its index/footer (nothing was cut off)
    stop_reason: str = ""


class _Cut(Exception):
    """The data ends (or breaks) here."""


def _read_exact(fh: BinaryIO, n: int) -> bytes:
    if n < 0 or n > _MAX_RECORD_BYTES:
        raise _Cut(f"a record of {n} bytes")
    data = fh.read(n)
    if len(data) != n:
        raise _Cut("the file ends inside a record")
    return data


def _normalise(msgtype: str) -> str:
    if "/msg/" in msgtype or "/" not in msgtype:
        return msgtype
    pkg, _, name = msgtype.partition("/")
    return f"{pkg}/msg/{name}"


# --------------------------------------------------------------------------- ROS1


def _ros1_fields(data: bytes) -> dict[str, bytes]:
    fields: dict[str, bytes] = {}
    pos = 0
    while pos < len(data):
        if pos + 4 > len(data):
            raise _Cut("a broken record header")
        (n,) = struct.unpack_from("<I", data, pos)
        pos += 4
        item = data[pos:pos + n]
        if len(item) != n or b"=" not in item:
            raise _Cut("a broken record header")
        key, _, value = item.partition(b"=")
        fields[key.decode("latin-1")] = value
        pos += n
    return fields


def _ros1_records(fh: BinaryIO) -> Iterator[tuple[dict[str, bytes], bytes]]:
    while True:
        head = fh.read(4)
        if not head:
            return
        if len(head) < 4:
            raise _Cut("the file ends inside a record")
        (header_len,) = struct.unpack("<I", head)
        header = _ros1_fields(_read_exact(fh, header_len))
        (data_len,) = struct.unpack("<I", _read_exact(fh, 4))
        yield header, _read_exact(fh, data_len)


def _decompress(kind: str, data: bytes, size: int) -> bytes:
    """A chunk's bytes, decompressed by the codec its header names (ROS1: none/bz2/lz4;
    MCAP: ""/zstd/lz4), checked against the size the header gave."""
    if kind in ("none", ""):
        raw = data
    elif kind == "bz2":
        import bz2

        raw = bz2.decompress(data)
    elif kind == "zstd":
        try:
            from compression import zstd  # type: ignore[import-not-found]
        except ImportError:
            from backports import zstd  # type: ignore[import-not-found,no-redef]
        raw = zstd.decompress(data)
    elif kind == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        raw = bytes(lz4.frame.decompress(data))
    else:
        raise _Cut(f"unknown chunk compression {kind!r}")
    if len(raw) != size:
        raise _Cut("a chunk of the wrong size")
    return raw


def _ros1_take(header: dict[str, bytes], data: bytes, out: SalvagedBag) -> None:
    op = header.get("op", b"\x00")[:1]
    if op == b"\x07":  # connection
        (cid,) = struct.unpack("<I", header["conn"])
        info = _ros1_fields(data)
        latching = info.get("latching")
        out.connections.setdefault(cid, SalvagedConnection(
            cid, header["topic"].decode(), _normalise(info["type"].decode()),
            info.get("message_definition", b"").decode(), info.get("md5sum", b"").decode(),
            callerid=info["callerid"].decode() if "callerid" in info else None,
            latching=int(latching.decode()) if latching else None))
    elif op == b"\x02":  # message data
        (cid,) = struct.unpack("<I", header["conn"])
        sec, nsec = struct.unpack("<II", header["time"])
        out.messages.append((cid, sec * 1_000_000_000 + nsec, data))


def salvage_ros1(fh: BinaryIO) -> SalvagedBag:
    """Connections and messages of a ROS1 bag, up to where it was cut off."""
    out = SalvagedBag()
    if fh.read(len(ROS1_MAGIC)) != ROS1_MAGIC:
        out.stop_reason = "not a ROS1 bag (no '#ROSBAG V2.0' line)"
        return out
    try:
        for header, data in _ros1_records(fh):
            op = header.get("op", b"\x00")[:1]
            if op == b"\x03":
                (index_pos,) = struct.unpack("<Q", header["index_pos"])
                out.complete = index_pos != 0
            elif op == b"\x05":
                kind = header["compression"].decode()
                out.compression = kind
                (size,) = struct.unpack("<I", header["size"])
                raw = _decompress(kind, data, size)
                chunk = SalvagedBag(connections=out.connections)
                import io

                for inner_header, inner_data in _ros1_records(io.BytesIO(raw)):
                    _ros1_take(inner_header, inner_data, chunk)
                out.messages.extend(chunk.messages)  # a chunk counts whole or not at all
            else:
                _ros1_take(header, data, out)
    except (_Cut, KeyError, struct.error, ValueError, OSError, EOFError) as err:
        out.stop_reason = str(err) or type(err).__name__
    return out


# --------------------------------------------------------------------------- MCAP


def _mcap_str(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    pos += 4
    if pos + n > len(buf):
        raise _Cut("a broken string")
    return buf[pos:pos + n].decode(), pos + n


def _mcap_records(fh: BinaryIO) -> Iterator[tuple[int, bytes]]:
    while True:
        op = fh.read(1)
        if not op:
            return
        (length,) = struct.unpack("<Q", _read_exact(fh, 8))
        yield op[0], _read_exact(fh, length)


def _mcap_take(op: int, rec: bytes, out: SalvagedBag, schemas: dict[int, tuple[str, str, str]]) -> None:
    if op == 0x03:  # schema
        (sid,) = struct.unpack_from("<H", rec, 0)
        name, pos = _mcap_str(rec, 2)
        encoding, pos = _mcap_str(rec, pos)
        data, _ = _mcap_str(rec, pos)
        schemas[sid] = (name, encoding, data)
    elif op == 0x04:  # channel
        cid, sid = struct.unpack_from("<HH", rec, 0)
        topic, pos = _mcap_str(rec, 4)
        encoding, pos = _mcap_str(rec, pos)
        name, schema_encoding, data = schemas.get(sid, ("", "ros2msg", ""))
        if not name:
            raise _Cut(f"channel {topic!r} names a schema that is not in the file")
        out.connections.setdefault(cid, SalvagedConnection(
            cid, topic, _normalise(name), data, encoding=encoding, schema_encoding=schema_encoding))
    elif op == 0x05:  # message
        cid, _seq, log_time = struct.unpack_from("<HIQ", rec, 0)
        out.messages.append((cid, log_time, rec[22:]))


def salvage_mcap(fh: BinaryIO) -> SalvagedBag:
    """Schemas, channels and messages of an MCAP file, up to where it was cut off."""
    import io

    out = SalvagedBag()
    if fh.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
        out.stop_reason = "not an MCAP file (bad magic)"
        return out
    schemas: dict[int, tuple[str, str, str]] = {}
    try:
        for op, rec in _mcap_records(fh):
            if op in (0x0F, 0x02):  # data end, footer: the file was finished
                out.complete = True
                break
            if op == 0x06:
                _start, _end, size, _crc = struct.unpack_from("<QQQI", rec, 0)
                kind, pos = _mcap_str(rec, 28)
                out.compression = kind or "none"
                (n,) = struct.unpack_from("<Q", rec, pos)
                raw = _decompress(kind, rec[pos + 8:pos + 8 + n], size)
                chunk = SalvagedBag(connections=out.connections)
                for inner_op, inner in _mcap_records(io.BytesIO(raw)):
                    _mcap_take(inner_op, inner, chunk, schemas)
                out.messages.extend(chunk.messages)
            else:
                _mcap_take(op, rec, out, schemas)
    except (_Cut, struct.error, UnicodeDecodeError, ValueError, OSError, EOFError) as err:
        out.stop_reason = str(err) or type(err).__name__
    return out
