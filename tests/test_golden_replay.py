"""Golden replay: the demo recording through the whole engine gives the committed log.

The recording ``maps/demo/demo_walk.bag`` was made by the simulator on the demo building::

    isana sim --from 603 --to 616 --headless --record maps/demo/demo_walk.bag \\
        --record-depth png --record-compression bz2 --depth-size 320x240 --log /tmp/walk.jsonl

Any change to a stage that changes what the engine logs or says shows up here as a diff.
Refresh with ``pytest tests/test_golden_replay.py --update-golden`` and review ``git diff``.
"""

from __future__ import annotations

import json
from pathlib import Path

from isana.io.log import VOLATILE_HEADER_FIELDS

REPO = Path(__file__).resolve().parents[1]
BAG = "maps/demo/demo_walk.bag"
GOLDEN = REPO / "tests" / "golden" / "demo_walk.replay.jsonl"


def stable_lines(path: Path) -> list[str]:
    """The log's lines with the header's wall-clock fields removed."""
    lines = path.read_text().splitlines()
    header = json.loads(lines[0])
    for name in VOLATILE_HEADER_FIELDS:
        header.pop(name, None)
    if header.get("map"):  # written absolute; compared as given, relative to the repository
        assert Path(header["map"]).is_absolute(), header["map"]
        header["map"] = Path(header["map"]).relative_to(REPO).as_posix()
    return [json.dumps(header, sort_keys=True), *lines[1:]]


def replay(isana_cli, out: Path):
    return isana_cli("replay", BAG, "--map", "maps/demo/building.json", "--to", "616",
                     "--headless", "--quiet", "--speed", "max", "--log", str(out), timeout=300)


def test_the_demo_recording_replays_to_the_golden_log(isana_cli, tmp_path, update_golden):
    out = tmp_path / "replay.jsonl"
    proc = replay(isana_cli, out)
    assert proc.returncode == 0, proc.stderr
    if update_golden:
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        GOLDEN.write_text("\n".join(stable_lines(out)) + "\n")
    expected = GOLDEN.read_text().splitlines()
    got = stable_lines(out)
    for lineno, (want, have) in enumerate(zip(expected, got, strict=False), 1):
        assert have == want, f"line {lineno} differs from {GOLDEN.name}:\n want {want}\n have {have}"
    assert len(got) == len(expected), f"{len(got)} lines, golden has {len(expected)}"


def test_two_headless_replays_give_the_same_log(isana_cli, tmp_path):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    assert replay(isana_cli, a).returncode == 0
    assert replay(isana_cli, b).returncode == 0
    assert stable_lines(a) == stable_lines(b)


def test_the_replay_arrives_and_speaks(tmp_path, isana_cli):
    out = tmp_path / "replay.jsonl"
    assert replay(isana_cli, out).returncode == 0
    kinds = [json.loads(line)["type"] for line in out.read_text().splitlines()]
    assert "arrived" in kinds and "route" in kinds and "announce" in kinds
