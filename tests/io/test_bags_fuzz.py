"""Damaged bags: whatever the bytes, reading ends in frames or one BagError, never another exception."""

from __future__ import annotations

import logging
import random
from pathlib import Path

import pytest

from isana.errors import BagError
from isana.io.bags import open_bag_source
from tests.io.test_bags import walking_bag


def damage_and_read(tmp_path: Path, name: str, trials: int, seed: int) -> tuple[int, int]:
    bag = walking_bag(tmp_path / name, seconds=0.6)
    target = bag if bag.is_file() else next(bag.glob("*.db3"))
    data = target.read_bytes()
    rng = random.Random(seed)
    refused = read = 0
    for _ in range(trials):
        damaged = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        if rng.random() < 0.3:
            damaged = damaged[: rng.randrange(len(damaged))]
        target.write_bytes(bytes(damaged))
        try:
            with open_bag_source(bag) as source:
                for frame in source:
                    assert frame.stamp_ns >= 0
            read += 1
        except BagError as err:
            assert "\n" not in str(err) and str(err).startswith(str(bag))
            refused += 1
    return refused, read


@pytest.mark.parametrize("name", ["fuzz.bag", "fuzz.mcap", "fuzz_db3"])
def test_randomly_damaged_bags_give_frames_or_one_bag_error(tmp_path: Path, name: str, caplog) -> None:
    caplog.set_level(logging.ERROR, logger="isana.io.sources")
    refused, read = damage_and_read(tmp_path, name, trials=25, seed=1)
    assert refused + read == 25


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fuzz.bag", "fuzz.mcap", "fuzz_db3"])
def test_many_randomly_damaged_bags_give_frames_or_one_bag_error(tmp_path: Path, name: str, caplog) -> None:
    caplog.set_level(logging.ERROR, logger="isana.io.sources")
    refused, read = damage_and_read(tmp_path, name, trials=400, seed=2)
    assert refused > 0 and refused + read == 400
