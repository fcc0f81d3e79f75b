"""Issue 22: ``isana import ... -o DIR --force`` removes only a bag isana itself wrote (a folder
holding its marker), never a folder tree of the user's; a refused import leaves no empty bag."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from isana.io.bags.writer import MARKER
from tests.hardening._cli import assert_bad_input, run_cli


def _seven_scenes(folder: Path, frames: int = 2) -> Path:
    folder.mkdir()
    for i in range(frames):
        cv2.imwrite(str(folder / f"frame-{i:06d}.depth.png"), np.full((48, 64), 1500, np.uint16))
        m = np.eye(4)
        m[:3, 3] = [0.1 * i, 0.0, 0.0]
        np.savetxt(folder / f"frame-{i:06d}.pose.txt", m)
    return folder


def test_force_replaces_isanas_own_bag_folder(tmp_path: Path) -> None:
    seq = _seven_scenes(tmp_path / "seq")
    out = tmp_path / "out_bag"
    assert run_cli("import", "7scenes", seq, "-o", out).code == 0
    assert (out / MARKER).is_file() and (out / "metadata.yaml").is_file()
    again = run_cli("import", "7scenes", seq, "-o", out, "--force")
    assert again.code == 0, again.stderr
    assert (out / MARKER).is_file()


def test_force_never_deletes_a_users_folder(tmp_path: Path) -> None:
    seq = _seven_scenes(tmp_path / "seq")
    home = tmp_path / "thesis"
    (home / "chapters").mkdir(parents=True)
    (home / "chapters" / "one.tex").write_text("years of work")
    assert_bad_input(run_cli("import", "7scenes", seq, "-o", home, "--force"), "thesis",
                     match="did not write")
    assert (home / "chapters" / "one.tex").read_text() == "years of work"


def test_force_never_deletes_a_user_file_beside_isanas_own_files(tmp_path: Path) -> None:
    seq = _seven_scenes(tmp_path / "seq")
    out = tmp_path / "out_bag"
    assert run_cli("import", "7scenes", seq, "-o", out).code == 0
    (out / "notes.txt").write_text("mine")
    assert_bad_input(run_cli("import", "7scenes", seq, "-o", out, "--force"), "notes.txt")
    assert (out / "notes.txt").read_text() == "mine"


def test_a_refused_import_leaves_no_empty_bag(tmp_path: Path) -> None:
    seq = tmp_path / "seq"
    seq.mkdir()
    cv2.imwrite(str(seq / "frame-000000.depth.png"), np.full((48, 64), 1500, np.uint16))
    m = np.eye(4)
    m[0, 0] = math.nan  # no usable pose: the frame is skipped
    np.savetxt(seq / "frame-000000.pose.txt", m)
    for name in ("out.bag", "out.mcap", "out_folder"):
        result = run_cli("import", "7scenes", seq, "-o", tmp_path / name)
        assert result.code == 2, result.stderr
        assert not (tmp_path / name).exists(), name
        assert not (tmp_path / f"{name}.partial").exists(), name
