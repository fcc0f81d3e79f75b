"""``isana asr WAV... --map MAP --json``: the contract's JSON lines and its error messages."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")


def synth(path: Path, text: str, voice: str = "en-us+klatt") -> Path:
    subprocess.run(["espeak-ng", "-v", voice, "-s", "160", "-w", str(path), text], check=True)
    return path


@pytest.fixture(scope="module")
def demo_map(repo_root) -> Path:
    path = repo_root / "maps" / "demo" / "building.json"
    if not path.is_file():
        pytest.skip("the demo building map is not in this checkout")
    return path


@needs_espeak
def test_asr_prints_one_json_line_per_file_with_the_contract_keys(isana_cli, demo_map, tmp_path):
    nav = synth(tmp_path / "nav.wav", "isana take me to six oh one")
    where = synth(tmp_path / "where.wav", "where am i")
    noise = synth(tmp_path / "oog.wav", "the quick brown fox jumps over the lazy dog")
    proc = isana_cli("asr", str(nav), str(where), str(noise), "--map", str(demo_map), "--json",
                     env={"ISANA_VOSK_MODEL": ""})
    assert proc.returncode == 0, proc.stderr
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [set(obj) for obj in lines] == [{"file", "text", "intent", "confirm_first"}] * 3
    assert lines[0]["file"] == str(nav)
    assert lines[0]["intent"] == {"action": "navigate", "destination": "601"}
    assert lines[0]["confirm_first"] is True  # 601 sounds like 609, 602 ...: always confirmed
    assert lines[1]["confirm_first"] is False and lines[2]["confirm_first"] is False
    assert lines[0]["text"] == "isana take me to six oh one"
    assert lines[1]["intent"] == {"action": "where_am_i"}
    assert lines[2]["intent"] is None and lines[2]["text"] == ""


@needs_espeak
def test_asr_takes_destinations_from_the_command_line_too(isana_cli, tmp_path):
    wav = synth(tmp_path / "lobby.wav", "take me to the lobby")
    proc = isana_cli("asr", str(wav), "--destination", "Lobby", "--destination", "Cafeteria", "--json",
                     env={"ISANA_VOSK_MODEL": ""})
    assert proc.returncode == 0, proc.stderr
    line = json.loads(proc.stdout)
    assert line["intent"] == {"action": "navigate", "destination": "Lobby"}, line


@needs_espeak
def test_asr_without_a_map_uses_the_demo_building_as_the_app_does(isana_cli, tmp_path):
    wav = synth(tmp_path / "nav.wav", "isana take me to six oh one")
    proc = isana_cli("asr", str(wav), "--json", env={"ISANA_VOSK_MODEL": ""})
    assert proc.returncode == 0, proc.stderr
    line = json.loads(proc.stdout)
    assert line["intent"] == {"action": "navigate", "destination": "601"}
    assert line["confirm_first"] is True
    assert proc.stderr == ""


def test_asr_missing_wav_is_one_line_and_exit_2(isana_cli, tmp_path):
    proc = isana_cli("asr", str(tmp_path / "absent.wav"), "--json")
    assert proc.returncode == 2
    assert proc.stderr.strip().endswith("absent.wav: no such WAV file; check the path")
    assert len(proc.stderr.strip().splitlines()) == 1


def test_asr_vosk_without_a_model_says_how_to_get_one(isana_cli, tmp_path):
    wav = tmp_path / "x.wav"
    wav.write_bytes(b"RIFF")
    proc = isana_cli("asr", str(wav), "--backend", "vosk", "--json", env={"ISANA_VOSK_MODEL": ""})
    assert proc.returncode == 2
    assert "isana: the vosk backend needs a model folder" in proc.stderr
    assert "alphacephei.com/vosk/models" in proc.stderr


def test_asr_vosk_with_a_broken_model_folder_fails_cleanly(isana_cli, tmp_path):
    model = tmp_path / "model"
    for rel in ("am/final.mdl", "graph/HCLr.fst", "graph/Gr.fst", "conf/model.conf"):
        (model / rel).parent.mkdir(parents=True, exist_ok=True)
        (model / rel).write_text("not a model\n", encoding="utf-8")
    wav = tmp_path / "x.wav"
    wav.write_bytes(b"RIFF")
    proc = isana_cli("asr", str(wav), "--vosk-model", str(model), "--json")
    assert proc.returncode == 2
    assert "Vosk could not load this model" in proc.stderr.splitlines()[-1]


def test_asr_a_file_that_is_not_audio_is_refused(isana_cli, tmp_path):
    bad = tmp_path / "notes.wav"
    bad.write_text("hello", encoding="utf-8")
    proc = isana_cli("asr", str(bad), "--destination", "Lobby", "--json", env={"ISANA_VOSK_MODEL": ""})
    assert proc.returncode == 2
    assert "notes.wav: not a readable WAV file" in proc.stderr
