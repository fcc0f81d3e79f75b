"""Issue 16: a normal (non-editable) install shipped none of the wording, grammar, voice profiles
or the demo building. Build the wheel, put only it on the path, run ``isana sim --headless`` from
an empty temporary folder: the walk arrives and the log names the demo building inside the wheel."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile

import pytest


@pytest.mark.slow
def test_a_wheel_install_runs_a_headless_sim_from_a_temporary_folder(repo_root, tmp_path):
    wheels = tmp_path / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
                            str(repo_root)], capture_output=True, text=True, timeout=600, check=False)
    if build.returncode != 0:
        pytest.skip(f"cannot build a wheel here (no build backend from the index): {build.stderr[-300:]}")
    (wheel,) = wheels.glob("isana-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(site)
    assert (site / "isana" / "resources" / "voices" / "en" / "guidance.toml").is_file()
    assert (site / "isana" / "resources" / "demo" / "building.json").is_file()
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site)}  # the wheel's isana before the editable one
    proc = subprocess.run([sys.executable, "-m", "isana", "sim", "--from", "Lobby", "--to", "101",
                           "--headless", "--log", "walk.jsonl", "--max-s", "120"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "arrived" in proc.stdout.lower()
    header = json.loads((work / "walk.jsonl").read_text().splitlines()[0])
    assert header["map"].startswith(str(site)), header["map"]
