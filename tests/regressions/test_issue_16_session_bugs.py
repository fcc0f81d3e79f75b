"""Issue 16 bugs met by users, through the real trainer session (the app's and plain mode's):
`-`/`+` change the speech queue's verbosity, "louder"/"quieter" the voice's volume, and after
Settings ▸ Speech the new backend speaks (the old one hears nothing more)."""

from __future__ import annotations

import json

import pytest

from isana.hmi.tts import SilentSpeech
from isana.hmi.tts.profile import VoiceProfile
from isana_tui.session import SessionOptions, TrainerSession


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def trainer(tmp_path):
    clock = Clock()
    voice = SilentSpeech(VoiceProfile(volume=0.5))
    session = TrainerSession(SessionOptions(log_path=str(tmp_path / "s.jsonl")), backend=voice,
                             clock=clock)
    yield session, voice, clock
    session.close()


def test_minus_lowers_the_queues_verbosity_and_plus_raises_it(trainer):
    session, _voice, _clock = trainer
    assert session.queue.settings.verbosity == 1
    assert session.press("minus")
    assert session.queue.settings.verbosity == 0
    assert session.engine.settings.verbosity == 0
    session.press("plus")
    session.press("plus")
    assert session.queue.settings.verbosity == 2


def test_louder_and_quieter_change_the_voices_volume(trainer):
    session, voice, _clock = trainer
    assert session.say_phrase("louder")
    assert voice.profile is not None and voice.profile.volume == pytest.approx(0.6)
    session.say_phrase("quieter")
    session.say_phrase("quieter")
    assert voice.profile.volume == pytest.approx(0.4)


def test_after_switching_speech_the_new_backend_speaks_and_the_old_is_silent(trainer, tmp_path):
    session, old, clock = trainer
    new = SilentSpeech()
    previous = session.set_voice(new)
    assert previous is old and session.queue.voice is new and session.backend is new
    before = len(old.said)
    clock.t += 5.0
    session.advance()
    session.press("w")
    clock.t += 10.0
    session.advance()
    assert any(text.startswith("You are") for text in new.said), new.said
    assert len(old.said) == before
    # louder now reaches the new voice
    session.say_phrase("louder")
    assert new.profile is not None and new.profile.volume > VoiceProfile().volume - 1e-9


def test_the_apps_assignment_of_the_backend_switches_for_real(trainer):
    session, _old, _clock = trainer
    new = SilentSpeech()
    session.backend = new  # what Settings ▸ Speech does
    assert session.queue.voice is new and session.speech.voice is new


def test_sim_and_replay_write_the_trainee_and_an_absolute_map_path(isana_cli, tmp_path):
    log = tmp_path / "walk.jsonl"
    proc = isana_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--quiet",
                     "--trainee", "Alex", "--max-s", "3", "--log", str(log), timeout=300)
    assert proc.returncode == 0, proc.stderr
    header = json.loads(log.read_text().splitlines()[0])
    assert header["trainee"] == "Alex" and header["map"].startswith("/")
    out = tmp_path / "replay.jsonl"
    proc = isana_cli("replay", "maps/demo/demo_walk.bag", "--map", "maps/demo/building.json",
                     "--headless", "--quiet", "--trainee", "Bo", "--log", str(out), timeout=300)
    assert proc.returncode == 0, proc.stderr
    header = json.loads(out.read_text().splitlines()[0])
    assert header["trainee"] == "Bo" and header["map"].startswith("/") and header["map"].endswith(
        "building.json")


def test_a_blank_trainee_name_is_one_line_and_exit_2(isana_cli, tmp_path):
    proc = isana_cli("sim", "--from", "Lobby", "--to", "101", "--headless", "--trainee", " ",
                     "--log", str(tmp_path / "x.jsonl"))
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "--trainee" in proc.stderr and not (tmp_path / "x.jsonl").exists()
