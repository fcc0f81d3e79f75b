"""safe_files and limits: writes never follow a symlink, modes are private, reads refuse devices
and FIFOs, and JSON bombs become one clear error."""

from __future__ import annotations

import os
import stat

import pytest

from isana.errors import InputFileError, UsageError
from isana.io.limits import LIMITS, load_json
from isana.io.safe_files import (
    atomic_write,
    open_private,
    private_dir,
    read_regular_bytes,
    read_regular_text,
    write_private_text,
)


def _mode(path: os.PathLike[str] | str) -> int:
    return stat.S_IMODE(os.lstat(path).st_mode)


def test_open_private_refuses_a_symlink_and_leaves_its_target_alone(tmp_path):
    target = tmp_path / "victim.txt"
    target.write_text("keep me")
    target.chmod(0o644)
    link = tmp_path / "out.jsonl"
    link.symlink_to(target)
    with pytest.raises(UsageError, match="symlink"):
        open_private(link)
    assert target.read_text() == "keep me"
    assert _mode(target) == 0o644


def test_open_private_makes_an_existing_file_0600_and_truncates_it(tmp_path):
    path = tmp_path / "log.jsonl"
    path.write_text("old contents")
    path.chmod(0o644)
    fd = open_private(path)
    os.write(fd, b"new")
    os.close(fd)
    assert path.read_text() == "new"
    assert _mode(path) == 0o600


def test_open_private_refuses_a_fifo_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(UsageError, match="pipe"):
        open_private(fifo)


def test_atomic_write_replaces_a_symlink_not_its_target_and_leaves_no_temp(tmp_path):
    target = tmp_path / "victim.json"
    target.write_text("{}")
    link = tmp_path / "map.json"
    link.symlink_to(target)
    write_private_text(link, '{"a": 1}')
    assert target.read_text() == "{}"
    assert not link.is_symlink() and link.read_text() == '{"a": 1}'
    assert _mode(link) == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.json", "victim.json"]


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "map.json"
    path.write_text("old")
    with pytest.raises(RuntimeError), atomic_write(path) as fh:
        fh.write("half")
        raise RuntimeError("disk gone")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["map.json"]


def test_private_dir_chmods_an_existing_folder(tmp_path):
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o755)
    folder.chmod(0o755)
    private_dir(folder)
    assert _mode(folder) == 0o700


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_reads_refuse_devices_and_symlinks_to_them(tmp_path, device):
    link = tmp_path / "settings.json"
    link.symlink_to(device)
    for path in (device, link):
        with pytest.raises(InputFileError, match="device"):
            read_regular_bytes(path, "settings file", max_bytes=1000)


def test_reads_refuse_a_fifo_without_blocking(tmp_path):
    fifo = tmp_path / "script.jsonl"
    os.mkfifo(fifo)
    with pytest.raises(InputFileError, match="pipe"):
        read_regular_text(fifo, "speech script", max_bytes=1000)


def test_reads_refuse_an_oversized_file_before_reading_it(tmp_path):
    path = tmp_path / "big.json"
    path.write_bytes(b" " * 2000)
    with pytest.raises(InputFileError, match="limit"):
        read_regular_bytes(path, "map file", max_bytes=1000)


@pytest.mark.parametrize(("text", "why"), [
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ("[" * (LIMITS.json_depth_max + 1) + "]" * (LIMITS.json_depth_max + 1), "nested too deeply"),
    ('{"t": ' + "9" * 5000 + "}", "digits"),
    ('{"t": 1e400}', "out of range"),
    ('{"t": -1e400}', "out of range"),
    ('{"t": Infinity}', "not a number JSON allows"),
    ('{"t": NaN}', "not a number JSON allows"),
    ('{"t": ', "not valid JSON"),
])
def test_load_json_refuses_bombs_with_one_clear_error(text, why):
    with pytest.raises(InputFileError, match=why) as info:
        load_json(text, "x.json", what="speech script")
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("x.json: ")


def test_load_json_accepts_ordinary_json():
    assert load_json('{"t": 1.5, "n": [1, 2, {"k": -3}]}', "x") == {"t": 1.5, "n": [1, 2, {"k": -3}]}
