"""Fuzz: mutations of valid files and hypothesis-generated logs through ``map build``, ``detect``,
``replay`` and ``review``, 500 cases each. Every case must end in exit 0 or 2 (with a one-line
``isana`` message last on stderr), never a traceback, never an internal error, never a hang.

Slow-marked: ``pytest tests/hardening/test_fuzz.py -m slow``. A failing case names its seed;
``FUZZ_SEED=<seed>`` reruns just that one mutation.
"""

from __future__ import annotations

import json
import os
import random
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.hardening._cli import CliResult, run_cli

pytestmark = pytest.mark.slow

CASES = 500
CHUNKS = 10  # each command's cases run as CHUNKS tests of CASES / CHUNKS, so progress is visible
EXTREMES = [b"nan", b"NaN", b"inf", b"-inf", b"1e308", b"-1e308", b"1e-320", b"0", b"-0", b"99999999999",
            b"-1", b"", b"null", b"true", b'"x"', b"[]", b"{}", b"\xff\xfe", b"1" * 400]


def mutate(data: bytes, rng: random.Random) -> bytes:
    """One to four random edits a broken disk, download or editor makes."""
    out = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(8)
        n = len(out)
        i = rng.randrange(n) if n else 0
        if op == 0 and n:  # flip bits
            for _ in range(rng.randint(1, 16)):
                j = rng.randrange(n)
                out[j] ^= 1 << rng.randrange(8)
        elif op == 1:  # cut off
            del out[rng.randrange(n + 1):]
        elif op == 2 and n:  # drop a chunk
            del out[i:i + rng.randint(1, 512)]
        elif op == 3 and n:  # repeat a chunk
            out[i:i] = out[i:i + rng.randint(1, 512)]
        elif op == 4:  # random bytes in
            out[i:i] = rng.randbytes(rng.randint(1, 64))
        elif op == 5:  # a number replaced by an extreme value (text formats)
            digits = [m for m in range(max(0, i - 4000), min(n, i + 4000)) if 48 <= out[m] <= 57]
            if digits:
                j = rng.choice(digits)
                k = j
                while k < n and (48 <= out[k] <= 57 or out[k] in b".-e"):
                    k += 1
                out[j:k] = rng.choice(EXTREMES)
        elif op == 6 and n:  # zeroed block (a sparse file after a crash)
            out[i:i + rng.randint(1, 4096)] = bytes(min(n - i, rng.randint(1, 4096)))
        else:  # swap two lines (text) or two blocks
            a, b = sorted(rng.randrange(n + 1) for _ in range(2))
            c = rng.randint(1, 256)
            out[a:a + c], out[b:b + c] = out[b:b + c], out[a:a + c]
    return bytes(out)


def check(result: CliResult, seed: int) -> None:
    """The fuzz oracle: a handled outcome, said in one clear last line when it is a refusal."""
    where = f"seed {seed}: isana {' '.join(result.argv)}"
    assert "Traceback" not in result.stderr, f"{where}\n{result.stderr}"
    assert "internal error" not in result.stderr, f"{where}\n{result.stderr}"
    assert result.code in (0, 2), f"{where}: exit {result.code}\n{result.stderr}"
    if result.code == 2:
        lines = result.stderr_lines
        assert lines and lines[-1].startswith("isana"), f"{where}\n{result.stderr}"


def seeds(chunk: int, salt: int) -> list[int]:
    """The seeds of one chunk (or just ``$FUZZ_SEED``)."""
    if os.environ.get("FUZZ_SEED"):
        return [int(os.environ["FUZZ_SEED"])] if chunk == 0 else []
    per = CASES // CHUNKS
    return [salt * 1_000_000 + chunk * per + k for k in range(per)]


def fuzz(base: list[bytes], name: str, run: Callable[[Path], CliResult], tmp: Path, *, chunk: int,
         salt: int) -> dict[int, int]:
    """Run one chunk of mutations of ``base`` files; returns exit status counts."""
    counts: dict[int, int] = {}
    for seed in seeds(chunk, salt):
        rng = random.Random(seed)
        p = tmp / name
        p.write_bytes(mutate(rng.choice(base), rng))
        result = run(p)
        check(result, seed)
        counts[result.code] = counts.get(result.code, 0) + 1
    return counts


# -- map build -------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def plans(tmp_path_factory: pytest.TempPathFactory, demo_dxf: Path) -> list[bytes]:
    """A small generated plan (R12, so mutations reach the geometry) and a real demo floor."""
    import ezdxf

    doc = ezdxf.new("R12")
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    wall = {"layer": "A-WALL"}
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 6), (0, 6)], close=True, dxfattribs=wall) \
        if hasattr(msp, "add_lwpolyline") and doc.dxfversion > "AC1009" else None
    for a, b in (((0, 0), (10, 0)), ((10, 0), (10, 6)), ((10, 6), (0, 6)), ((0, 6), (0, 0)),
                 ((5, 0), (5, 2.5)), ((5, 3.5), (5, 6))):
        msp.add_line(a, b, dxfattribs=wall)
    msp.add_arc((5, 2.5), 1.0, 90, 180, dxfattribs={"layer": "A-DOOR"})
    msp.add_line((5, 2.5), (5, 3.5), dxfattribs={"layer": "A-DOOR"})
    msp.add_text("101", dxfattribs={"layer": "A-AREA-IDEN", "insert": (2, 3), "height": 0.3})
    msp.add_text("102", dxfattribs={"layer": "A-AREA-IDEN", "insert": (7, 3), "height": 0.3})
    p = tmp_path_factory.mktemp("plans") / "small.dxf"
    doc.saveas(p)
    return [p.read_bytes(), p.read_bytes(), demo_dxf.read_bytes()]


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_map_build_survives_mutated_plans(chunk: int, plans: list[bytes], tmp_path: Path) -> None:
    out = tmp_path / "map.json"
    counts = fuzz(plans, "plan.dxf", lambda p: run_cli("map", "build", p, "-o", out, timeout_s=60),
                  tmp_path, chunk=chunk, salt=1)
    assert sum(counts.values()) == len(seeds(chunk, 1))


# -- detect ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def depth_pngs(tmp_path_factory: pytest.TempPathFactory) -> list[bytes]:
    """Two synthetic depth frames: a corridor with a box, and noise with dropouts."""
    d = tmp_path_factory.mktemp("depth")
    rng = np.random.default_rng(3)
    corridor = np.full((120, 160), 4000, np.uint16)
    corridor[40:100, 60:100] = 1500
    corridor[100:, :] = np.linspace(900, 1600, 20, dtype=np.uint16)[:, None]
    noisy = rng.integers(300, 6000, (120, 160)).astype(np.uint16)
    noisy[rng.random((120, 160)) < 0.3] = 0
    out = []
    for name, img in (("corridor.png", corridor), ("noisy.png", noisy)):
        assert cv2.imwrite(str(d / name), img)
        out.append((d / name).read_bytes())
    return out


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_detect_survives_mutated_depth_images(chunk: int, depth_pngs: list[bytes], tmp_path: Path) -> None:
    counts = fuzz(depth_pngs, "depth.png",
                  lambda p: run_cli("detect", p, "--fx", "130", "--fy", "130", "--cx", "80", "--cy", "60",
                                    "--json", timeout_s=30), tmp_path, chunk=chunk, salt=2)
    assert sum(counts.values()) == len(seeds(chunk, 2))


# -- replay ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """A ROS1 bag and an MCAP of a short simulated walk (a few depth frames)."""
    d = tmp_path_factory.mktemp("bags")
    out = {}
    for name in ("walk.bag", "walk.mcap"):
        result = run_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--log", d / f"{name}.jsonl",
                         "--record", d / name, timeout_s=300)
        assert result.code == 0, result.stderr
        out[name] = (d / name).read_bytes()
    return out


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_replay_survives_mutated_bags(chunk: int, bags: dict[str, bytes], tmp_path: Path,
                                      demo_map: Path) -> None:
    for seed in seeds(chunk, 3):
        rng = random.Random(seed)
        name = rng.choice(sorted(bags))
        p = tmp_path / name
        p.write_bytes(mutate(bags[name], rng))
        result = run_cli("replay", p, "--map", demo_map, "--headless", "--log", tmp_path / "r.jsonl",
                         timeout_s=120)
        check(result, seed)
        p.unlink()


# -- review ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("chunk", range(CHUNKS // 2))
def test_review_survives_mutated_logs(chunk: int, sim_session: tuple[Path, Path], tmp_path: Path) -> None:
    base = [sim_session[0].read_bytes()]
    for seed in seeds(chunk, 4)[: CASES // CHUNKS]:
        rng = random.Random(seed)
        p = tmp_path / "session.jsonl"
        p.write_bytes(mutate(base[0], rng))
        flags = rng.choice([("--json",), ("--table",), ("--timeline",), ("--json", "--redact"),
                            ("--csv", str(tmp_path / "o.csv"))])
        check(run_cli("review", p, *flags, timeout_s=30), seed)


_scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                     st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
_values = st.recursive(_scalars, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(st.sampled_from(["x_m", "y_m", "level", "t", "kind", "text"]), inner,
                                         max_size=4), max_leaves=12)
_record = st.fixed_dictionaries(
    {"t": st.one_of(st.floats(-1e6, 1e6), _scalars),
     "type": st.sampled_from(["pose", "route", "alert", "announce", "command", "arrived", "tracks",
                              "session", "x"])},
    optional={k: _values for k in ("x_m", "y_m", "yaw_rad", "level", "waypoints", "length_m", "reason",
                                   "kind", "text", "priority", "end", "start_t", "end_t", "queued_t",
                                   "source", "action", "destination", "tracks", "key")})
_header = st.fixed_dictionaries({"t": st.just(0), "type": st.just("session"), "schema": st.just(1)},
                                optional={"map": _values, "source": _values, "level": _values,
                                          "started_at": _values, "from": _values, "to": _values})


@settings(max_examples=CASES // 2, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(header=_header, records=st.lists(_record, max_size=30), flags=st.sampled_from(
    [("--json",), ("--table",), ("--timeline",), ("--json", "--redact", "--timeline")]))
def test_review_survives_generated_logs(header: dict[str, object], records: list[dict[str, object]],
                                        flags: tuple[str, ...], tmp_path: Path) -> None:
    p = tmp_path / "generated.jsonl"
    lines = [json.dumps(header)] + [json.dumps(r) for r in records]  # json writes NaN/Infinity
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    check(run_cli("review", p, *flags, timeout_s=30), -1)
