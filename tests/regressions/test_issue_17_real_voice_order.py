"""Issue 17, next action first, on a real voice: a voice without durations (espeak-ng, speechd)
is handed the first direction first, and is never handed a message only to be stopped at once
by another of the same step."""

from __future__ import annotations

from isana.session import SessionSpec, run_walk


class RecordingVoice:
    """A voice that, like a real one, reports no durations; it records every call."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, str]] = []

    def say(self, text: str) -> None:
        self.calls.append(("say", text))

    def stop(self) -> None:
        self.calls.append(("stop", ""))

    def is_speaking(self) -> bool:
        return False

    def close(self) -> None:
        self.calls.append(("close", ""))


def test_a_real_voice_hears_the_first_direction_first_and_nothing_cut_unheard(tmp_path):
    voice = RecordingVoice()
    result = run_walk(SessionSpec(from_place="Lobby", to_place="101", log_path=tmp_path / "w.jsonl",
                                  follow_route=True, depth_size=(160, 120)), voice=voice)
    assert result.arrived
    said = [text for call, text in voice.calls if call == "say"]
    assert said[0].startswith("Turn to") or said[0].startswith("Walk"), said[:3]
    cut_at_once = [voice.calls[i - 1][1] for i, (call, _) in enumerate(voice.calls)
                   if call == "stop" and i > 0 and voice.calls[i - 1][0] == "say"]
    assert cut_at_once == [], cut_at_once
