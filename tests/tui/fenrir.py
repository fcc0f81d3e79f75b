"""Run a program under the Fenrir screen reader (PTY mode), its speech appended to a file.

Set-up as ../shared/SCREEN_READER.md measured it: Fenrir's PTY settings with sound off, the
generic speech driver calling a two-line script that appends each utterance to a file, Fenrir's
stdin on a pty we own (it reads the window size there) and that pty read all the time.
"""

from __future__ import annotations

import configparser
import contextlib
import fcntl
import os
import pty
import shlex
import shutil
import signal
import struct
import termios
import threading
import time
from pathlib import Path

__all__ = ["FENRIR", "Fenrir", "have_fenrir"]

FENRIR = "/usr/bin/fenrir"
PTY_CONF = Path("/etc/fenrirscreenreader/settings/settings-pty.conf")
#: Fenrir's review keys, as escape sequences on its pty
READ_LINE = "\x1b[1;3B"  # Alt+Down: read the line the review cursor is on
#: what Fenrir says first on a machine without python3-enchant
NOISE = ("pychant is not installed", "Start Fenrir")


def have_fenrir() -> bool:
    """Fenrir and its PTY settings are installed."""
    return os.path.exists(FENRIR) and PTY_CONF.is_file()


def _config(tmp: Path, command: list[str], speech_file: Path) -> Path:
    speak = tmp / "speak.sh"
    speak.write_text(f'#!/bin/sh\nprintf "%s\\n" "$1" >> {shlex.quote(str(speech_file))}\n')
    speak.chmod(0o755)
    conf = configparser.ConfigParser(interpolation=None)
    conf.optionxform = str  # type: ignore[assignment,method-assign]
    conf.read(PTY_CONF)
    overrides = {
        "sound": {"enabled": "False"},
        "speech": {"driver": "genericDriver", "genericSpeechCommand": f"{speak} fenrirText",
                   "autoReadIncoming": "True"},
        "screen": {"driver": "ptyDriver"},
        "keyboard": {"driver": "ptyDriver", "keyboardLayout": "pty"},
        "general": {"shell": shlex.join(command), "newLinePause": "False",
                    "autoSpellCheck": "False"},
        "remote": {"enable": "False", "driver": "dummyDriver"},
    }
    for section, values in overrides.items():
        if not conf.has_section(section):
            conf.add_section(section)
        for key, value in values.items():
            conf.set(section, key, value)
    path = tmp / "fenrir.conf"
    with path.open("w") as fh:
        conf.write(fh)
    return path


class Fenrir:
    """``command`` under Fenrir on a pty of ``width``×``height``; :meth:`spoken` reads back."""

    def __init__(self, tmp: Path, command: list[str], *, width: int = 100, height: int = 30) -> None:
        self.speech_file = tmp / "spoken.txt"
        self.speech_file.write_text("")
        conf = _config(tmp, command, self.speech_file)
        pid, fd = pty.fork()
        if pid == 0:  # the child: Fenrir, its stdin/stdout on the pty
            os.execv(FENRIR, [FENRIR, "-e", "-s", str(conf)])
        self.pid, self.fd = pid, fd
        fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", height, width, 0, 0))
        self.output = bytearray()
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        while not self._stop.is_set():
            try:
                data = os.read(self.fd, 65536)
            except OSError:
                return
            if not data:
                return
            self.output += data

    def spoken(self) -> list[str]:
        """Every utterance so far, noise dropped."""
        lines = self.speech_file.read_text(encoding="utf-8", errors="replace").splitlines()
        return [line for line in lines if line.strip() and line.strip() not in NOISE]

    def quiet(self, seconds: float = 0.6, limit_s: float = 30.0) -> list[str]:
        """Wait until nothing new was said for ``seconds``; everything said."""
        end = time.monotonic() + limit_s
        count, since = -1, time.monotonic()
        while time.monotonic() < end:
            now = len(self.spoken())
            if now != count:
                count, since = now, time.monotonic()
            elif time.monotonic() - since >= seconds:
                break
            time.sleep(0.1)
        return self.spoken()

    def wait_said(self, text: str, limit_s: float = 40.0) -> list[str]:
        """Wait until an utterance contains ``text``."""
        end = time.monotonic() + limit_s
        while time.monotonic() < end:
            said = self.spoken()
            if any(text in line for line in said):
                return said
            time.sleep(0.1)
        raise AssertionError(f"Fenrir never said {text!r}; it said: {self.spoken()[-20:]}")

    def send(self, keys: str) -> None:
        """One key (a character or an escape sequence) to Fenrir's pty."""
        os.write(self.fd, keys.encode())
        time.sleep(0.3)

    def after(self, keys: str) -> list[str]:
        """What is said after ``keys``, once speech settles."""
        before = len(self.quiet())
        self.send(keys)
        return self.quiet()[before:]

    def close(self) -> None:
        """Stop Fenrir and the program under it."""
        self._stop.set()
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(os.getpgid(self.pid), signal.SIGTERM)
        end = time.monotonic() + 5
        while time.monotonic() < end:
            done, _status = os.waitpid(self.pid, os.WNOHANG)
            if done:
                break
            time.sleep(0.1)
        else:
            os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
        os.close(self.fd)


def which_python() -> str:
    """The interpreter running the tests (the app runs under it)."""
    import sys

    return shutil.which(sys.executable) or sys.executable
