"""Child process for the ``pyttsx3`` backend (``python -m isana.hmi.tts._pyttsx3_worker TAIL_S PLAYER...``).

Reads one JSON request a line on stdin (``{"id","text","rate_wpm","volume","voice"}``), renders
it with pyttsx3 into a WAV file and plays that with the given player for the WAV's duration plus
``TAIL_S``, reporting ``ready``, ``begin ID DURATION_S``, ``end ID`` or ``fail ID REASON`` lines
on its original stdout. Everything else (pyttsx3 prints "Audio saved to ...", players print
errors) goes to /dev/null. The parent kills this process's group to cut an utterance:
pyttsx3's own ``stop()`` cannot (PITFALLS.md).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
import wave


def _protocol_stream():
    """Keep the real stdout for the protocol; point fd 1 and 2 at /dev/null."""
    proto = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    return proto


def _pick_voice(engine, wanted: str) -> None:
    wanted_l = wanted.lower()
    for voice in engine.getProperty("voices"):
        names = [str(voice.id).lower(), str(voice.name).lower()]
        names += [str(lang).lower() for lang in (voice.languages or [])]
        if any(wanted_l == n or n.endswith("/" + wanted_l) for n in names):
            engine.setProperty("voice", voice.id)
            return


def _wav_seconds(path: str) -> float | None:
    try:
        with wave.open(path, "rb") as fh:
            return fh.getnframes() / float(fh.getframerate())
    except (OSError, EOFError, wave.Error):
        return None


def _render(engine, text: str, wav: str) -> float:
    """Render ``text`` into ``wav``; returns its duration.

    pyttsx3 2.99's ``runAndWait`` sometimes returns before its espeak callback has written the
    file (seen under load), so wait for a complete file, and render once more if none comes.
    """
    for _attempt in range(2):
        engine.save_to_file(text, wav)
        engine.runAndWait()
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            seconds = _wav_seconds(wav)
            if seconds is not None and seconds > 0:
                time.sleep(0.02)  # let a writer in progress finish, then read the final length
                return _wav_seconds(wav) or seconds
            time.sleep(0.02)
    raise RuntimeError("pyttsx3 wrote no audio file")


def main(argv: list[str]) -> int:
    """Serve requests until stdin closes."""
    tail_s = float(argv[1]) if len(argv) > 1 else 0.25
    player = argv[2:] or ["paplay"]
    proto = _protocol_stream()
    import pyttsx3

    engine = pyttsx3.init()
    proto.write("ready\n")
    workdir = tempfile.mkdtemp(prefix="isana-pyttsx3-")
    for line in sys.stdin:
        if not line.strip():
            continue
        req = json.loads(line)
        ident = req["id"]
        wav = os.path.join(workdir, f"u{ident}.wav")
        try:
            engine.setProperty("rate", int(req.get("rate_wpm", 170)))
            engine.setProperty("volume", float(req.get("volume", 0.8)))
            if req.get("voice"):
                _pick_voice(engine, str(req["voice"]))
            duration_s = _render(engine, req["text"], wav)
            proto.write(f"begin {ident} {duration_s:.3f}\n")
            player_proc = subprocess.Popen(
                [*player, wav], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
            )
            try:  # the sound is over after its duration; a player draining a null sink is cut
                _, err_out = player_proc.communicate(timeout=duration_s + tail_s)
            except subprocess.TimeoutExpired:
                player_proc.kill()
                player_proc.communicate()
                proto.write(f"end {ident}\n")
                continue
            if player_proc.returncode != 0:
                why = " ".join(err_out.decode("utf-8", "replace").split())[:200]
                proto.write(f"fail {ident} {player[0]} exit status {player_proc.returncode}: {why}\n")
            else:
                proto.write(f"end {ident}\n")
        except Exception as err:  # noqa: BLE001 - reported to the parent, never printed
            proto.write(f"fail {ident} {type(err).__name__}: {' '.join(str(err).split())[:200]}\n")
        finally:
            if os.path.exists(wav):
                os.unlink(wav)
    os.rmdir(workdir)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
