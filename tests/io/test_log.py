"""Session log writer and reader."""

from __future__ import annotations

import json
import os
import stat

import pytest

from isana.errors import LogError, LogWriteError
from isana.io.log import SessionLogWriter, read_log


def write_sample(path):
    with SessionLogWriter(path, {"map": "maps/demo/building.json", "source": "sim"}) as log:
        log.write("pose", 0.0, x_m=1.0, y_m=2.0, yaw_rad=0.0, level=6)
        log.write("announce", 0.5, text="You are in the Lobby", priority="location", end="finished",
                  x_m=1.0, y_m=2.0)
        log.write("arrived", 9.25)


def test_the_first_line_is_the_session_header_with_schema_1(tmp_path):
    path = tmp_path / "s.jsonl"
    write_sample(path)
    first = json.loads(path.read_text().splitlines()[0])
    assert first["type"] == "session"
    assert first["schema"] == 1
    assert first["t"] == 0.0
    assert first["map"] == "maps/demo/building.json"
    assert "started_at" in first


def test_the_log_file_is_created_with_mode_0600(tmp_path):
    path = tmp_path / "s.jsonl"
    write_sample(path)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600


def test_an_existing_world_readable_file_becomes_0600(tmp_path):
    path = tmp_path / "s.jsonl"
    path.write_text("old")
    path.chmod(0o644)
    write_sample(path)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600


def test_each_record_is_on_disk_as_soon_as_it_is_written(tmp_path):
    path = tmp_path / "s.jsonl"
    log = SessionLogWriter(path, {"map": "m", "source": "sim"})
    log.write("pose", 0.1, x_m=0.0, y_m=0.0, yaw_rad=0.0, level=1)
    # read through a separate handle while the writer is still open
    assert len(path.read_text().splitlines()) == 2
    log.close()


def test_the_reader_returns_header_and_records_in_order(tmp_path):
    path = tmp_path / "s.jsonl"
    write_sample(path)
    log = read_log(path)
    assert log.header["source"] == "sim"
    assert [r["type"] for r in log.records] == ["pose", "announce", "arrived"]
    assert not log.truncated
    assert log.skipped_lines == 0
    assert log.of_type("arrived")[0]["t"] == 9.25


def test_the_reader_tolerates_a_truncated_last_line(tmp_path):
    path = tmp_path / "s.jsonl"
    write_sample(path)
    text = path.read_text()
    path.write_text(text + '{"t": 10.0, "type": "po')
    log = read_log(path)
    assert log.truncated
    assert len(log.records) == 3


def test_a_garbled_middle_line_is_counted_not_fatal(tmp_path):
    path = tmp_path / "s.jsonl"
    write_sample(path)
    lines = path.read_text().splitlines()
    lines.insert(2, "not json at all")
    path.write_text("\n".join(lines) + "\n")
    log = read_log(path)
    assert log.skipped_lines == 1
    assert not log.truncated
    assert len(log.records) == 3


def test_a_file_without_a_header_is_refused_with_a_clear_message(tmp_path):
    path = tmp_path / "s.jsonl"
    path.write_text('{"t": 0, "type": "pose"}\n')
    with pytest.raises(LogError, match="not a session header"):
        read_log(path)


def test_an_empty_or_binary_file_is_refused(tmp_path):
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    with pytest.raises(LogError, match="empty session log"):
        read_log(empty)
    binary = tmp_path / "bin.jsonl"
    binary.write_bytes(b"\xff\xfe\x00\x01" * 10)
    with pytest.raises(LogError, match="not UTF-8"):
        read_log(binary)


def test_non_finite_numbers_are_refused_rather_than_written(tmp_path):
    log = SessionLogWriter(tmp_path / "s.jsonl", {"map": "m", "source": "sim"})
    with pytest.raises(ValueError, match="non-finite"):
        log.write("pose", 1.0, x_m=float("nan"))
    log.close()


def test_a_full_disk_is_reported_as_log_write_error():
    if not os.path.exists("/dev/full"):
        pytest.skip("/dev/full is not available on this system")
    mode_before = os.stat("/dev/full").st_mode
    with pytest.raises(LogWriteError, match="could not write the session log"):
        SessionLogWriter("/dev/full", {"map": "m", "source": "sim"})
    assert os.stat("/dev/full").st_mode == mode_before
