"""The `isana` command line: exit codes, one-line errors, fast and light --help."""

from __future__ import annotations

import subprocess
import sys
import time

from isana.cli import COMMAND_MODULES


def test_help_lists_every_contract_subcommand(isana_cli):
    proc = isana_cli("--help")
    assert proc.returncode == 0
    for name in ("tui", "demo", "map", "align", "detect", "track", "plan", "speak", "asr",
                 "replay", "sim", "import", "review"):
        assert name in COMMAND_MODULES
        assert name in proc.stdout, name


def test_every_subcommand_has_help(isana_cli):
    for name in COMMAND_MODULES:
        proc = isana_cli(name, "--help")
        assert proc.returncode == 0, (name, proc.stderr)
        assert "usage:" in proc.stdout


def test_an_unknown_subcommand_is_one_line_on_stderr_and_exit_2(isana_cli):
    proc = isana_cli("frobnicate", "--plain")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


def test_a_missing_required_argument_is_exit_2_without_traceback(isana_cli):
    proc = isana_cli("align")
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


def test_help_imports_neither_numpy_nor_opencv_nor_textual():
    code = (
        "import sys, contextlib, io\n"
        "from isana.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['--help'])\n"
        "names = ('numpy', 'cv2', 'textual', 'ezdxf', 'rosbags', 'matplotlib')\n"
        "heavy = [m for m in names if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_import_isana_does_not_import_textual_or_numpy():
    code = "import sys, isana, isana.types, isana.errors, isana.geometry; " \
           "print([m for m in ('textual', 'numpy') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_help_is_at_most_about_four_times_a_bare_python_start():
    def best_of(cmd: list[str], n: int = 5) -> float:
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            subprocess.run(cmd, capture_output=True, check=True)
            times.append(time.perf_counter() - t0)
        return min(times)

    bare = best_of([sys.executable, "-c", "import json"])
    ours = best_of([sys.executable, "-m", "isana", "--help"])
    # 4x is the target; allow slack for a loaded shared machine
    assert ours <= 5.0 * bare, (ours, bare)
