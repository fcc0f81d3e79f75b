"""The ``speechd`` backend: speech-dispatcher (what Orca uses), spoken to over SSIP.

A small SSIP client on speech-dispatcher's Unix socket: no Python binding needed. Our
priorities map onto speech-dispatcher's native ones so that Orca and ISANA share one voice
politely (critical → ``important``, warning → ``message``, the rest → ``text``, which a screen
reader's own ``message`` may interrupt). ``stop`` sends ``CANCEL self`` (only this client's
speech; ``spd-say -C`` would cancel every client's) and waits for the ``CANCELED`` event.
Begin/end events come on a reader thread, so nothing blocks on the socket without a timeout.
"""

from __future__ import annotations

import contextlib
import os
import queue
import shutil
import socket
import subprocess
import threading
import time
from pathlib import Path

from isana.errors import BackendUnavailable, SpeechError
from isana.hmi.tts._proc import no_audio_message, probe_audio_output, spawn_quiet
from isana.hmi.tts.profile import VoiceProfile
from isana.types import Priority

__all__ = ["SSIP_PRIORITY", "SpeechdSpeech", "speechd_socket_path"]

#: our priority -> speech-dispatcher's.
SSIP_PRIORITY: dict[Priority, str] = {
    Priority.CRITICAL: "important",
    Priority.WARNING: "message",
    Priority.GUIDANCE: "text",
    Priority.LOCATION: "text",
    Priority.INFO: "text",
}

_REPLY_TIMEOUT_S = 3.0
_SPAWN_TIMEOUT_S = 10.0
_BEGIN_TIMEOUT_S = 5.0


def speechd_socket_path() -> Path:
    """Where speech-dispatcher listens: ``$SPEECHD_ADDRESS``, else the XDG runtime or cache dir."""
    address = os.environ.get("SPEECHD_ADDRESS", "")
    if address.startswith("unix_socket:"):
        return Path(address.split(":", 1)[1])
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    base = Path(runtime) if runtime else Path.home() / ".cache"
    return base / "speech-dispatcher" / "speechd.sock"


def _ssip_escape(text: str) -> bytes:
    """Text as an SSIP SPEAK body: CRLF lines, a lone '.' doubled, ended by '.'."""
    lines = [(".." + line[1:]) if line.startswith(".") else line for line in text.splitlines() or [""]]
    return ("\r\n".join(lines) + "\r\n.\r\n").encode("utf-8")


class SpeechdSpeech:
    """Speak through speech-dispatcher; starts the daemon when it is not running."""

    name = "speechd"

    def __init__(self, profile: VoiceProfile | None = None, socket_path: Path | None = None,
                 client_name: str = "isana") -> None:
        self.profile = profile or VoiceProfile()
        self.socket_path = socket_path or speechd_socket_path()
        if probe_audio_output() is None:
            raise BackendUnavailable(no_audio_message("speech-dispatcher"))
        self._sock = self._connect()
        self._replies: queue.Queue[list[str]] = queue.Queue()
        self._lock = threading.Lock()
        self._state = threading.Condition()
        self._current_id: str | None = None
        self._said_at = 0.0
        self._begun: set[str] = set()
        self._finished: set[str] = set()
        self._broken: str | None = None
        self.closed = False
        self._reader = threading.Thread(target=self._read_loop, name="isana-speechd", daemon=True)
        self._reader.start()
        self._expected_end = 0.0
        self.overruns = 0  #: utterances whose end speech-dispatcher never reported
        user = os.environ.get("USER", "user")
        self._command(f"SET self CLIENT_NAME {user}:{client_name}:main")
        self._check_modules()
        self._command("SET self NOTIFICATION all on")
        self.apply_profile(self.profile)
        self._priority = "text"
        self._command("SET self PRIORITY text")

    # -- connection --------------------------------------------------------------------------

    def _connect(self) -> socket.socket:
        deadline = time.monotonic() + _SPAWN_TIMEOUT_S
        spawned = False
        while True:
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            sock.settimeout(_REPLY_TIMEOUT_S)
            try:
                sock.connect(str(self.socket_path))
                return sock
            except (FileNotFoundError, ConnectionRefusedError):
                sock.close()
            except OSError as err:
                sock.close()
                raise BackendUnavailable(f"speech-dispatcher socket {self.socket_path}: {err}") from None
            if not spawned:
                self._spawn_daemon()
                spawned = True
            if time.monotonic() > deadline:
                raise BackendUnavailable(
                    f"speech-dispatcher did not start listening on {self.socket_path} within "
                    f"{_SPAWN_TIMEOUT_S:g} s; check 'speech-dispatcher -s -l 4', "
                    "or use the 'espeak' speech backend"
                )
            time.sleep(0.05)

    def _spawn_daemon(self) -> None:
        exe = shutil.which("speech-dispatcher")
        if exe is None:
            raise BackendUnavailable(
                "speech-dispatcher is not installed: 'apt install speech-dispatcher "
                "speech-dispatcher-espeak-ng', or use the 'espeak' speech backend"
            )
        self.socket_path.parent.mkdir(parents=True, exist_ok=True)
        proc = spawn_quiet([exe, "--spawn", "--communication-method", "unix_socket",
                            "--socket-path", str(self.socket_path)])
        try:
            proc.wait(timeout=_SPAWN_TIMEOUT_S)  # --spawn forks the daemon and returns
        except (subprocess.TimeoutExpired, KeyboardInterrupt):
            proc.kill()  # never leave a half-started daemon behind
            raise

    def _read_loop(self) -> None:
        buffer = b""
        block: list[str] = []
        sock = self._sock
        sock.settimeout(None)
        while True:
            try:
                chunk = sock.recv(4096)
            except OSError as err:
                self._fail(f"connection lost ({err})")
                return
            if not chunk:
                self._fail("speech-dispatcher closed the connection")
                return
            buffer += chunk
            while b"\r\n" in buffer:
                raw, buffer = buffer.split(b"\r\n", 1)
                line = raw.decode("utf-8", "replace")
                block.append(line)
                if len(line) >= 4 and line[3] == " ":
                    if line.startswith("7"):
                        self._on_event(block)
                    else:
                        self._replies.put(block)
                    block = []

    def _fail(self, why: str) -> None:
        with self._state:
            self._broken = why
            self._state.notify_all()
        self._replies.put([f"000 {why}"])

    def _on_event(self, block: list[str]) -> None:
        code = block[-1][:3]
        msg_id = block[0][4:] if len(block) >= 2 else ""
        with self._state:
            if code == "701":
                self._begun.add(msg_id)
            elif code in ("702", "703"):
                self._finished.add(msg_id)
            self._state.notify_all()

    def _command(self, line: str, body: bytes | None = None) -> list[str]:
        if self._broken:
            raise SpeechError(f"speech-dispatcher: {self._broken}")
        with self._lock:
            try:
                self._sock.sendall(line.encode("utf-8") + b"\r\n")
                reply = self._reply()
                if body is not None:
                    if not reply[-1].startswith("230"):
                        raise SpeechError(f"speech-dispatcher refused {line!r}: {reply[-1]}")
                    self._sock.sendall(body)
                    reply = self._reply()
            except OSError as err:
                raise SpeechError(f"speech-dispatcher: cannot send ({err})") from err
        if not reply[-1].startswith("2"):
            raise SpeechError(f"speech-dispatcher refused {line!r}: {reply[-1]}")
        return reply

    def _reply(self) -> list[str]:
        try:
            return self._replies.get(timeout=_REPLY_TIMEOUT_S)
        except queue.Empty:
            raise SpeechError(f"speech-dispatcher did not answer within {_REPLY_TIMEOUT_S:g} s") from None

    def _check_modules(self) -> None:
        """Refuse a speech-dispatcher with no synthesizer: its 'dummy' module plays a canned
        clip and never reports the end, so every utterance would seem to last for ever."""
        try:
            reply = self._command("LIST OUTPUT_MODULES")
        except SpeechError:
            return  # an old daemon without the command: the end-of-speech watchdog still holds
        modules = {line[4:].strip() for line in reply[:-1]} - {"", "dummy"}
        if not modules:
            self.close()
            raise BackendUnavailable(
                "speech-dispatcher has no speech synthesizer module (only 'dummy'): "
                "'apt install speech-dispatcher-espeak-ng', or use the 'espeak' speech backend")

    # -- the protocol ------------------------------------------------------------------------

    def apply_profile(self, profile: VoiceProfile) -> None:
        """Rate, volume, pitch and language from ``profile`` (SSIP scales are -100..100)."""
        self.profile = profile
        rate = max(-100, min(100, round((profile.rate_wpm - 170.0) / 1.7)))
        self._command(f"SET self RATE {rate}")
        self._command(f"SET self VOLUME {round(profile.volume * 200 - 100)}")
        self._command(f"SET self PITCH {round(profile.pitch * 200 - 100)}")
        language = profile.voice.split("-")[0] or "en"
        with contextlib.suppress(SpeechError):  # an unknown language keeps the default voice
            self._command(f"SET self LANGUAGE {language}")

    def set_priority(self, priority: Priority) -> None:
        """Use speech-dispatcher's native priority for the next ``say``."""
        wanted = SSIP_PRIORITY[Priority(priority)]
        if wanted != self._priority:
            self._command(f"SET self PRIORITY {wanted}")
            self._priority = wanted

    def say(self, text: str, priority: Priority | None = None) -> None:
        """Queue ``text`` on speech-dispatcher; returns once it is accepted."""
        if self.closed:
            raise SpeechError("speech-dispatcher speech was closed")
        if priority is not None:
            self.set_priority(priority)
        reply = self._command("SPEAK", _ssip_escape(text))
        msg_id = reply[0][4:] if len(reply) >= 2 else ""
        with self._state:
            self._current_id = msg_id
            self._said_at = time.monotonic()
            self._expected_end = self._said_at + _BEGIN_TIMEOUT_S + 2.0 * self._spoken_s(text) + 2.0

    def _spoken_s(self, text: str) -> float:
        """About how long ``text`` takes at the profile's rate (words or characters, the longer)."""
        rate = max(60.0, float(self.profile.rate_wpm))
        return max(len(text.split()) * 60.0 / rate, len(text) * 10.0 / rate) + 0.5

    def stop(self) -> None:
        """Cancel this client's speech and wait (briefly) for speech-dispatcher to confirm."""
        with self._state:
            msg_id = self._current_id
        if msg_id is None or self.closed:
            return
        self._command("CANCEL self")
        with self._state:
            self._state.wait_for(lambda: msg_id in self._finished or self._broken is not None,
                                 timeout=_REPLY_TIMEOUT_S)
            self._current_id = None

    def is_speaking(self) -> bool:
        """Whether the last message has neither ended nor been cancelled.

        Never true for ever: a message whose end speech-dispatcher has not reported long after
        it should have ended (twice its length, plus the start-up allowance) is cancelled and
        counted in ``overruns``, so the speech queue moves on.
        """
        if self._overran():
            return False
        with self._state:
            if self._broken:
                raise SpeechError(f"speech-dispatcher: {self._broken}")
            msg_id = self._current_id
            if msg_id is None:
                return False
            if msg_id in self._finished:
                self._current_id = None
                return False
            if msg_id not in self._begun and time.monotonic() - self._said_at > _BEGIN_TIMEOUT_S:
                self._current_id = None
                raise SpeechError(
                    f"speech-dispatcher accepted a message but did not start it within "
                    f"{_BEGIN_TIMEOUT_S:g} s (no audio output?)"
                )
            return True

    def _overran(self) -> bool:
        with self._state:
            late = (self._current_id is not None and self._current_id not in self._finished
                    and time.monotonic() > self._expected_end)
            if late:
                self._current_id = None
                self.overruns += 1
        if late:
            with contextlib.suppress(SpeechError):
                self._command("CANCEL self")  # stop whatever is still playing it
        return late

    def close(self) -> None:
        """Cancel, say QUIT and close the socket (the daemon stays for other clients)."""
        if self.closed:
            return
        with contextlib.suppress(SpeechError):
            self.stop()
        with contextlib.suppress(SpeechError):
            self._command("QUIT")
        self.closed = True
        with contextlib.suppress(OSError):
            self._sock.shutdown(socket.SHUT_RDWR)
        self._sock.close()
        self._reader.join(timeout=1.0)
