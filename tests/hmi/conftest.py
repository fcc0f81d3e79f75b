"""Shared fixtures for the speech and recognition tests: a real PulseAudio null sink."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Iterator

import pytest


def pactl(*args: str, timeout: float = 5.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["pactl", *args], capture_output=True, text=True, timeout=timeout, check=False)


@pytest.fixture(scope="session")
def null_sink() -> Iterator[str]:
    """A PulseAudio null sink for this test session; children play there (PULSE_SINK)."""
    if shutil.which("pulseaudio") is None or shutil.which("pactl") is None or shutil.which("parec") is None:
        pytest.skip("PulseAudio (pulseaudio, pactl, parec) is not installed: apt install pulseaudio")
    started = False
    if pactl("info").returncode != 0:
        subprocess.run(["pulseaudio", "-D", "--exit-idle-time=-1"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=20, check=False)
        started = True
        deadline = time.monotonic() + 10
        while pactl("info").returncode != 0:
            if time.monotonic() > deadline:
                pytest.skip("pulseaudio -D did not start a server within 10 s")
            time.sleep(0.1)
    name = f"isana_tts_test_{os.getpid()}"
    loaded = pactl("load-module", "module-null-sink", f"sink_name={name}")
    if loaded.returncode != 0:
        pytest.skip(f"could not load module-null-sink: {loaded.stderr.strip()}")
    old = os.environ.get("PULSE_SINK")
    os.environ["PULSE_SINK"] = name
    try:
        yield name
    finally:
        if old is None:
            os.environ.pop("PULSE_SINK", None)
        else:
            os.environ["PULSE_SINK"] = old
        pactl("unload-module", loaded.stdout.strip())
        if started:
            subprocess.run(["pulseaudio", "--kill"], timeout=10, check=False)
