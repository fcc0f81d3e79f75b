"""Map files: round trip, unknown keys kept, damaged files refused with one clear message."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from isana.errors import MapError
from isana.io.mapfile import load_map, save_map


@pytest.fixture
def demo_path(repo_root: Path) -> Path:
    return repo_root / "maps" / "demo" / "building.json"


def test_a_map_survives_save_and_load_unchanged(demo_path: Path, tmp_path: Path) -> None:
    a = load_map(demo_path)
    save_map(a, tmp_path / "m.json")
    b = load_map(tmp_path / "m.json")
    assert a.level_numbers == b.level_numbers
    assert a.connectors == b.connectors and a.pois == b.pois and a.issues == b.issues
    for la, lb in zip(a.levels, b.levels, strict=True):
        assert la.regions == lb.regions and la.doors == lb.doors
        for g in ("walls", "furniture", "doors_mask", "region_ids"):
            assert np.array_equal(getattr(la, g), getattr(lb, g))
            assert getattr(lb, g).dtype == getattr(la, g).dtype
            assert not getattr(lb, g).flags.writeable
    assert (tmp_path / "m.json").read_bytes() == demo_path.read_bytes()


def test_unknown_top_level_keys_such_as_alignment_are_kept(demo_path: Path, tmp_path: Path) -> None:
    obj = json.loads(demo_path.read_text())
    obj["alignment"] = {"theta_rad": 0.1, "tx_m": 1.0, "ty_m": 2.0}
    (tmp_path / "a.json").write_text(json.dumps(obj))
    m = load_map(tmp_path / "a.json")
    assert m.meta["alignment"] == {"theta_rad": 0.1, "tx_m": 1.0, "ty_m": 2.0}
    save_map(m, tmp_path / "b.json")
    assert json.loads((tmp_path / "b.json").read_text())["alignment"]["tx_m"] == 1.0


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "(not valid|invalid) JSON"),
        (b"\xff\xfe\x00binary", "not UTF-8"),
        (b"[1, 2]", "not an ISANA map"),
        (b'{"format": "isana-map", "version": 99, "levels": []}', "version 99 is not supported"),
        (b'{"format": "isana-map", "version": 1, "levels": []}', "no levels"),
        (b'{"format": "isana-map", "version": 1, "levels": [{"level": 1}]}', "malformed level"),
    ],
)
def test_damaged_map_files_raise_map_error_naming_the_file(
    tmp_path: Path, content: bytes, message: str
) -> None:
    p = tmp_path / "bad.json"
    p.write_bytes(content)
    with pytest.raises(MapError, match=message) as info:
        load_map(p)
    assert str(p) in str(info.value)


def test_a_truncated_grid_is_refused(demo_path: Path, tmp_path: Path) -> None:
    obj = json.loads(demo_path.read_text())
    obj["levels"][0]["shape"] = [obj["levels"][0]["shape"][0] * 2, obj["levels"][0]["shape"][1]]
    (tmp_path / "t.json").write_text(json.dumps(obj))
    with pytest.raises(MapError, match="the level needs"):
        load_map(tmp_path / "t.json")


def test_missing_map_file_says_how_to_make_one(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="isana map build"):
        load_map(tmp_path / "none.json")


def test_saving_into_a_missing_folder_is_a_map_error(demo_path: Path, tmp_path: Path) -> None:
    with pytest.raises(MapError, match="does not exist"):
        save_map(load_map(demo_path), tmp_path / "no" / "m.json")
