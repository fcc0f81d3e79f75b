"""The per-input-kind fuzz runner: ``python -m tests.hardening._fuzz_kinds KIND[,KIND] FIRST_SEED N DIR``.

For each case it makes one input from a valid seed file of that kind, either by byte mutation
(even seeds: :func:`tests.hardening.test_fuzz.mutate`) or by a grammar-aware edit (odd seeds:
JSON leaves, CSV/TUM/MovingAI/DXF tokens and lines replaced by extremes), runs ``isana`` on it
in this process with a time limit, and prints one JSON line: the outcome, whether stderr held a
traceback, and this process's peak RSS so far (the test checks it stays under 1 GB).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import random
import re
import resource
import sys
import wave
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from tests.hardening._cli import Hung, time_limit
from tests.hardening.test_fuzz import mutate

__all__ = ["KINDS", "run_kind"]

EXTREME_TOKENS = [
    "nan",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "1e308",
    "-1",
    "0",
    "-0",
    "1e-320",
    "99999999999999999999",
    "9" * 5000,
    "",
    "x",
    "1,5",
    "\x00",
    "é",
    "-999999",
]
EXTREME_JSON: list[object] = [
    None,
    True,
    -1,
    0,
    10**30,
    1e308,
    -1e308,
    "",
    "x" * 5000,
    [],
    {},
    [[[[[[[[[[[]]]]]]]]]]],
    "NaN",
    2**63,
    -(2**63) - 1,
    0.5,
    "é\u202e",
]


@dataclass(frozen=True)
class Kind:
    """One input kind: the seed files, the file name a case is written to, and the command."""

    filename: str
    seeds: Callable[[Path], list[bytes]]
    argv: Callable[[Path, Path], list[str]]
    grammar: str  # a key of GRAMMARS


# -- grammar-aware edits --------------------------------------------------------------------------


def _edit_json_value(value: object, rng: random.Random, depth: int = 0) -> object:
    if isinstance(value, dict) and value and depth < 8:
        key = rng.choice(sorted(value))
        out = dict(value)
        if rng.random() < 0.15:
            del out[key]
        else:
            out[key] = _edit_json_value(value[key], rng, depth + 1)
        return out
    if isinstance(value, list) and value and depth < 8:
        out_list = list(value)
        i = rng.randrange(len(out_list))
        choice = rng.random()
        if choice < 0.1:
            del out_list[i]
        elif choice < 0.2:
            out_list.extend([out_list[i]] * rng.randint(1, 50))
        else:
            out_list[i] = _edit_json_value(out_list[i], rng, depth + 1)
        return out_list
    return rng.choice(EXTREME_JSON)


_NUMBER = re.compile(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?")
BOMBS = [
    b"1e400",
    b"-1e400",
    b"9" * 5000,
    b"NaN",
    b"Infinity",
    b"-Infinity",
    b"1e308",
    b"-1",
    b"0",
    b"99999999999999999999",
    b"[" * 50000 + b"]" * 50000,
    b"2e-400",
]


def _bomb_number(text: bytes, rng: random.Random) -> bytes:
    """One number of a JSON text replaced by a bomb: an overflow, a 5,000-digit integer, a
    non-standard literal or 50,000 nested lists."""
    spans = [m.span() for m in _NUMBER.finditer(text)]
    if not spans:
        return text
    a, b = rng.choice(spans)
    return text[:a] + rng.choice(BOMBS) + text[b:]


def _dump(value: object, rng: random.Random) -> str:
    text = json.dumps(value).encode()
    if rng.random() < 0.5:
        text = _bomb_number(text, rng)
    return text.decode()


def grammar_json(data: bytes, rng: random.Random) -> bytes:
    """A valid JSON document with one to three leaves (or keys) replaced by extremes."""
    try:
        value = json.loads(data)
    except ValueError:
        return mutate(data, rng)
    for _ in range(rng.randint(1, 3)):
        value = _edit_json_value(value, rng)
    return _dump(value, rng).encode()


def grammar_jsonl(data: bytes, rng: random.Random) -> bytes:
    """JSON lines with some lines edited as in :func:`grammar_json`, dropped or repeated."""
    lines = data.decode("utf-8", "replace").splitlines()
    for _ in range(rng.randint(1, 3)):
        if not lines:
            break
        i = rng.randrange(len(lines))
        op = rng.random()
        if op < 0.15:
            del lines[i]
        elif op < 0.25:
            lines[i:i] = [lines[i]] * rng.randint(1, 20)
        else:
            lines[i] = grammar_json(lines[i].encode(), rng).decode("utf-8", "replace")
    return ("\n".join(lines) + "\n").encode()


def grammar_text(data: bytes, rng: random.Random) -> bytes:
    """Line/token formats (CSV, TUM, MovingAI, DXF): numbers replaced by extreme tokens, lines
    dropped, repeated or swapped, separators changed."""
    lines = data.decode("latin-1").split("\n")
    for _ in range(rng.randint(1, 4)):
        numeric_lines = [k for k, line in enumerate(lines) if any(ch.isdigit() for ch in line)]
        i = rng.choice(numeric_lines) if numeric_lines and rng.random() < 0.7 else rng.randrange(len(lines))
        op = rng.random()
        if op < 0.5:
            tokens = lines[i].replace(",", " , ").split(" ")
            numeric = [
                k for k, tok in enumerate(tokens) if tok.strip().lstrip("-").replace(".", "", 1).isdigit()
            ]
            if numeric:
                tokens[rng.choice(numeric)] = rng.choice(EXTREME_TOKENS)
                lines[i] = " ".join(tokens).replace(" , ", ",")
        elif op < 0.65:
            del lines[i]
        elif op < 0.8:
            lines[i:i] = [lines[i]] * rng.randint(1, 200)
        elif op < 0.9:
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines[i] = lines[i].replace(",", rng.choice([";", "\t", ", ", ""]))
    return "\n".join(lines).encode("latin-1", "replace")


_HEADER_VALUES = [0, 1, 3, 7, 8, 255, 65535, 2**31 - 1, 2**32 - 1, 20000, 100000]


def grammar_wav(data: bytes, rng: random.Random) -> bytes:
    """A RIFF/WAVE header with one field (channels, rate, byte rate, block align, bits, data
    size) set to an extreme: what declares 1 Hz over 32 KB, or 8 kHz over 16 kHz speech."""
    import struct

    out = bytearray(data)
    fields = [(22, "<H"), (24, "<I"), (28, "<I"), (32, "<H"), (34, "<H"), (40, "<I"), (4, "<I")]
    for _ in range(rng.randint(1, 2)):
        offset, fmt = rng.choice(fields)
        limit = 2 ** (8 * struct.calcsize(fmt)) - 1
        struct.pack_into(fmt, out, offset, min(limit, rng.choice(_HEADER_VALUES)))
    return bytes(out)


def grammar_png(data: bytes, rng: random.Random) -> bytes:
    """A PNG whose IHDR says another size, depth or colour type, with a valid CRC, so the
    decoder believes it (a 20000×20000 declared image in a few hundred bytes)."""
    import struct
    import zlib

    out = bytearray(data)
    field = rng.choice([(16, ">I"), (20, ">I"), (24, ">B"), (25, ">B")])
    value = rng.choice([0, 1, 2, 16, 255, 20000, 65535, 2**31 - 1])
    struct.pack_into(field[1], out, field[0], value if field[1] == ">I" else value % 256)
    struct.pack_into(">I", out, 29, zlib.crc32(bytes(out[12:29])))
    return bytes(out)


GRAMMARS = {
    "json": grammar_json,
    "jsonl": grammar_jsonl,
    "text": grammar_text,
    "wav": grammar_wav,
    "png": grammar_png,
}


# -- seed files -----------------------------------------------------------------------------------


def _resource(name: str) -> bytes:
    from importlib.resources import files

    return (files("isana.resources") / "demo" / name).read_bytes()


def _dxf_seeds(d: Path) -> list[bytes]:
    import ezdxf

    doc = ezdxf.new("R12")
    msp = doc.modelspace()
    wall = {"layer": "A-WALL"}
    for a, b in (
        ((0, 0), (10, 0)),
        ((10, 0), (10, 6)),
        ((10, 6), (0, 6)),
        ((0, 6), (0, 0)),
        ((5, 0), (5, 2.5)),
        ((5, 3.5), (5, 6)),
    ):
        msp.add_line(a, b, dxfattribs=wall)
    msp.add_arc((5, 2.5), 1.0, 90, 180, dxfattribs={"layer": "A-DOOR"})
    msp.add_text("101", dxfattribs={"layer": "A-AREA-IDEN", "insert": (2, 3), "height": 0.3})
    doc.saveas(d / "small.dxf")
    return [(d / "small.dxf").read_bytes(), _resource("level1.dxf")]


def _bag_seeds(suffix: str) -> Callable[[Path], list[bytes]]:
    def make(d: Path) -> list[bytes]:
        from isana.io.bags import BagRecorder
        from isana.types import DepthFrame, Frame, Intrinsics, Pose

        intr = Intrinsics(64, 48, 50.0, 50.0, 31.5, 23.5)
        path = d / f"seed{suffix}"
        with BagRecorder(path) as rec:
            for i in range(4):
                ns = i * 200_000_000
                depth = np.full((48, 64), 1500 + 100 * i, np.uint16)
                rec.write(
                    Frame(
                        stamp_ns=ns,
                        depth=DepthFrame(ns, depth, intr, 0.001),
                        pose=Pose(0.2 * i, 1.0, 0.1, 1, ns),
                    )
                )
        if path.is_dir():
            return [(path / f"{path.name}.mcap").read_bytes()]
        return [path.read_bytes()]

    return make


def _png_seeds(d: Path) -> list[bytes]:
    img = np.full((120, 160), 4000, np.uint16)
    img[40:100, 60:100] = 1500
    ok, png = cv2.imencode(".png", img)
    assert ok
    return [png.tobytes()]


def _wav_seeds(d: Path) -> list[bytes]:
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(16000)
        t = np.arange(8000) / 16000
        w.writeframes((np.sin(2 * math.pi * 440 * t) * 3000).astype("<i2").tobytes())
    return [buf.getvalue()]


def _session_log_seeds(d: Path) -> list[bytes]:
    from isana.cli import main

    log = d / "walk.jsonl"
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["sim", "--from", "Lobby", "--to", "101", "--headless", "--log", str(log)]) == 0
    return [log.read_bytes()]


def _tum(n: int, dx: float) -> bytes:
    return "".join(f"{100 + i * 0.1:.4f} {i * dx:.4f} 1.0 0.0 0 0 0 1\n" for i in range(n)).encode()


def _tum_dataset(d: Path) -> Path:
    folder = d / "tum_seq"
    if not folder.exists():
        (folder / "depth").mkdir(parents=True)
        lines = ["# timestamp filename"]
        for i in range(3):
            stamp = 100.0 + i * 0.1
            cv2.imwrite(str(folder / f"depth/{stamp:.6f}.png"), np.full((48, 64), 5000, np.uint16))
            lines.append(f"{stamp:.6f} depth/{stamp:.6f}.png")
        (folder / "depth.txt").write_text("\n".join(lines) + "\n")
        (folder / "groundtruth.txt").write_text("# timestamp tx ty tz qx qy qz qw\n" + _tum(10, 0.1).decode())
    return folder


def _const(*items: bytes) -> Callable[[Path], list[bytes]]:
    return lambda d: list(items)


CONTROL = b"x_src,y_src,x_map,y_map,label\n0,0,10,20,a\n4,0,10,24,b\n0,3,7,20,c\n"
SPEECH = (
    b'{"t": 0, "text": "Turn left", "priority": "guidance", "key": "turn"}\n'
    b'{"t": 0.5, "text": "Stop. Obstacle ahead.", "priority": "critical", "ttl_s": 2}\n'
    b'{"t": 1.5, "text": "You are in room 101", "priority": "location"}\n'
)
KEYS = b'{"t": 0.2, "key": "up"}\n{"t": 0.6, "key": "left"}\n{"t": 1.0, "key": "w"}\n'
SETTINGS = b'{"Units": "feet", "Directions": "clock", "Verbosity": "normal", "Trainee": "Sam"}'
MOVINGAI_MAP = b"type octile\nheight 4\nwidth 5\nmap\n.....\n.@@..\n..@..\n.....\n"
MOVINGAI_SCEN = b"version 1\n0\tm.map\t5\t4\t0\t0\t4\t3\t5.24264069\n0\tm.map\t5\t4\t1\t0\t3\t3\t3.82842712\n"


def _out(d: Path, name: str) -> str:
    return str(d / name)


KINDS: dict[str, Kind] = {
    "dxf": Kind(
        "plan.dxf", _dxf_seeds, lambda p, d: ["map", "build", str(p), "-o", _out(d, "m.json")], "text"
    ),
    "map_json": Kind(
        "map.json",
        _const(_resource("building.json")),
        lambda p, d: ["plan", str(p), "--from", "Lobby", "--to", "101", "--json"],
        "json",
    ),
    "bag": Kind(
        "walk.bag",
        _bag_seeds(".bag"),
        lambda p, d: ["replay", str(p), "--headless", "--quiet", "--log", _out(d, "r.jsonl")],
        "text",
    ),
    "mcap": Kind(
        "walk.mcap",
        _bag_seeds(".mcap"),
        lambda p, d: ["replay", str(p), "--headless", "--quiet", "--log", _out(d, "r.jsonl")],
        "text",
    ),
    "ros2": Kind(
        "ros2_bag/ros2_bag.mcap",
        _bag_seeds("_folder"),
        lambda p, d: ["replay", str(p.parent), "--headless", "--quiet", "--log", _out(d, "r.jsonl")],
        "text",
    ),
    "depth_png": Kind(
        "depth.png",
        _png_seeds,
        lambda p, d: ["detect", str(p), "--fx", "130", "--fy", "130", "--cx", "80", "--cy", "60", "--json"],
        "png",
    ),
    "wav": Kind(
        "say.wav", _wav_seeds, lambda p, d: ["asr", str(p), "--backend", "pocketsphinx", "--json"], "wav"
    ),
    "control_csv": Kind("control.csv", _const(CONTROL), lambda p, d: ["align", str(p), "--json"], "text"),
    "keys": Kind(
        "keys.jsonl",
        _const(KEYS),
        lambda p, d: [
            "sim",
            "--from",
            "Lobby",
            "--to",
            "101",
            "--keys",
            str(p),
            "--headless",
            "--quiet",
            "--log",
            _out(d, "k.jsonl"),
        ],
        "jsonl",
    ),
    "scene": Kind(
        "scene.json",
        _const(_resource("scene.json")),
        lambda p, d: [
            "sim",
            "--from",
            "Lobby",
            "--to",
            "101",
            "--obstacles",
            str(p),
            "--headless",
            "--quiet",
            "--log",
            _out(d, "s.jsonl"),
        ],
        "json",
    ),
    "speech": Kind(
        "script.jsonl",
        _const(SPEECH),
        lambda p, d: ["speak", "--script", str(p), "--backend", "silent", "--json"],
        "jsonl",
    ),
    "session_log": Kind(
        "session.jsonl", _session_log_seeds, lambda p, d: ["review", str(p), "--json"], "jsonl"
    ),
    "settings": Kind("config/settings.json", _const(SETTINGS), lambda p, d: ["<settings>"], "json"),
    "movingai": Kind(
        "m.map",
        _const(MOVINGAI_MAP),
        lambda p, d: ["plan", "--grid", str(p), "--scen", _out(d, "m.scen"), "--json"],
        "text",
    ),
    "movingai_scen": Kind(
        "m.scen",
        _const(MOVINGAI_SCEN),
        lambda p, d: ["plan", "--grid", _out(d, "good.map"), "--scen", str(p), "--json"],
        "text",
    ),
    "tum": Kind(
        "est.txt",
        _const(_tum(30, 0.11)),
        lambda p, d: ["localize", "eval", _out(d, "ref.txt"), str(p), "--json"],
        "text",
    ),
    "tum_depth": Kind(
        "tum_seq/depth.txt",
        lambda d: [(_tum_dataset(d) / "depth.txt").read_bytes()],
        lambda p, d: ["import", "tum", str(p.parent), "-o", _out(d, "tum.bag"), "--force"],
        "text",
    ),
}


def _settings_case() -> tuple[int, str]:
    from isana.errors import IsanaError
    from isana_tui.preferences import load_preferences

    try:
        load_preferences()
    except IsanaError as err:
        return 2, f"isana: {err}"
    return 0, ""


def _prepare(kind: str, folder: Path) -> None:
    (folder / "m.scen").write_bytes(MOVINGAI_SCEN)
    (folder / "good.map").write_bytes(MOVINGAI_MAP)
    (folder / "ref.txt").write_bytes(_tum(30, 0.1))
    if kind == "ros2":
        folder.joinpath("ros2_bag").mkdir(exist_ok=True)
    if kind == "tum_depth":
        _tum_dataset(folder)


def _run_case(kind: str, path: Path, folder: Path, timeout_s: float) -> dict[str, object]:
    from isana.cli import main

    spec = KINDS[kind]
    argv = spec.argv(path, folder)
    out, err = io.StringIO(), io.StringIO()
    hung = False
    try:
        with time_limit(timeout_s, kind), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code, line = _settings_case() if argv == ["<settings>"] else (main(argv), "")
    except Hung:
        code, line, hung = -1, "", True
    stderr = err.getvalue() + line
    hung = hung or "Hung" in stderr
    return {
        "code": code,
        "hung": hung,
        "traceback": "Traceback" in stderr,
        "last": (stderr.strip().splitlines() or [""])[-1][:300],
    }


def run_kind(kind: str, first_seed: int, n: int, folder: Path, timeout_s: float = 60.0) -> None:
    """Run ``n`` cases of ``kind`` and print one JSON line per case."""
    import os

    spec = KINDS[kind]
    folder.mkdir(parents=True, exist_ok=True)
    os.environ["ISANA_CONFIG_DIR"] = str(folder / "config")
    _prepare(kind, folder)
    seeds = spec.seeds(folder)
    if kind == "ros2":  # the folder's metadata.yaml names its one storage file
        meta = (folder / "seed_folder" / "metadata.yaml").read_text()
        (folder / "ros2_bag" / "metadata.yaml").write_text(meta.replace("seed_folder", "ros2_bag"))
    target = folder / spec.filename
    target.parent.mkdir(parents=True, exist_ok=True)
    for seed in range(first_seed, first_seed + n):
        rng = random.Random(seed)
        base = rng.choice(seeds)
        data = mutate(base, rng) if seed % 2 == 0 else GRAMMARS[spec.grammar](base, rng)
        target.write_bytes(data)
        result = _run_case(kind, target, folder, timeout_s)
        rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(
            json.dumps(
                {"kind": kind, "seed": seed, "bytes": len(data), "rss_mb": round(rss_mb, 1), **result}
            ),
            flush=True,
        )


if __name__ == "__main__":
    for name in sys.argv[1].split(","):  # several kinds share one process (imports paid once)
        run_kind(name, int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4]) / name)
