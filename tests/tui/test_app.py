"""The Textual app driven through Pilot: keys, announcements, the cursor, the screens."""

from __future__ import annotations

import time

import pytest

from isana_tui.app import IsanaApp
from isana_tui.screens.help import HelpScreen
from isana_tui.screens.main import MainScreen
from isana_tui.screens.map import MapScreen
from isana_tui.screens.review import ReviewScreen
from isana_tui.screens.settings import SettingsScreen
from isana_tui.screens.transcript import TranscriptScreen
from isana_tui.session import SessionOptions
from isana_tui.widgets import FactList


class FakeClock:
    """A clock the test moves by hand, so the simulated world only moves when told."""

    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def make_app(tmp_path, **kw) -> tuple[IsanaApp, FakeClock]:
    clock = FakeClock()
    options = SessionOptions(log_path=str(tmp_path / "session.jsonl"), **kw)
    return IsanaApp(options, speech=None, no_speech=True, clock=clock), clock


def said(app: IsanaApp) -> list[str]:
    return [line.text for line in app.transcript]


async def test_w_answers_where_am_i_at_once_with_you_are(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("w")
        await pilot.pause()
        assert any(t.startswith("You are") and "Lobby" in t for t in said(app)), said(app)


async def test_the_app_starts_in_idle_with_numbered_destinations(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.pause()
        assert isinstance(app.screen, MainScreen)
        lines = app.screen.query_one(FactList).lines
        assert "Mode: Idle" in lines
        assert any(line.startswith("1. ") for line in lines)
        assert any(line.startswith("Where: You are") for line in lines)


async def test_the_real_cursor_sits_on_the_focused_fact_line(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("w")
        await pilot.pause()
        facts = app.screen.query_one(FactList)
        assert facts.has_focus
        assert app.cursor_position == facts.cursor_offset()


async def test_a_digit_then_enter_starts_navigation_and_speaks_the_route(tmp_path):
    app, clock = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("1")
        await pilot.pause()
        assert any("Press Enter" in t for t in said(app))
        await pilot.press("enter")
        clock.t += 1.0
        await pilot.pause(0.3)
        assert app.session.state.mode == "navi"
        lines = app.screen.query_one(FactList).lines
        assert any(line.startswith("Mode: Navi-aid") for line in lines)
        assert any(line.startswith("Route:") for line in lines)
        await pilot.press("escape")
        await pilot.pause()
        assert app.session.state.mode == "idle"


async def test_arrow_keys_walk_the_trainee(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.pause()
        before = app.session.state.pose
        await pilot.press("shift+left")
        await pilot.press("up")
        await pilot.pause()
        after = app.session.state.pose
        assert before is not None and after is not None
        assert abs(after.yaw_rad - before.yaw_rad) == pytest.approx(1.5708, abs=1e-3)
        assert (after.x_m, after.y_m) != (before.x_m, before.y_m)


async def test_a_blocked_step_plays_the_cane_bump_cue_at_most_once_a_second(tmp_path):
    """Issue 17: a blocked step is the short word and the cane's bump cue (the cue-tone path,
    here a real CueTone whose player is ``true``: no audio device needed), once a second."""
    from isana.hmi.cue_tone import CueTone

    app, clock = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.pause()
        tone = CueTone(["true"], folder=tmp_path)
        app.bump_tone = tone
        walker = app.session.walker
        for _ in range(40):  # walk east into the lobby's wall
            await pilot.press("up")
            if walker.bumps:
                break
        await pilot.pause()
        assert walker.bumps == 1 and tone.bumps == 1
        assert (tmp_path / "bump.wav").is_file()
        assert any(t.startswith("Wall") for t in said(app)), said(app)
        await pilot.press("up")  # the same second: blocked again, no second knock
        await pilot.pause()
        assert walker.bumps == 2 and tone.bumps == 1
        clock.t += 1.5  # a second and a half later (the app's tick brings the world there)
        await pilot.pause(0.3)
        await pilot.press("up")
        await pilot.pause()
        assert walker.bumps == 3 and tone.bumps == 2
        tone.close()


@pytest.mark.parametrize(("key", "screen"), [
    ("h", HelpScreen), ("t", TranscriptScreen), ("m", MapScreen), ("o", SettingsScreen),
    ("r", ReviewScreen),
])
async def test_every_screen_opens_by_its_key_and_escape_comes_back(tmp_path, key, screen):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press(key)
        await pilot.pause()
        assert isinstance(app.screen, screen)
        facts = app.screen.query_one(FactList)
        assert facts.has_focus and facts.lines
        assert app.cursor_position == facts.cursor_offset()
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen)


async def test_help_lists_every_key(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("h")
        await pilot.pause()
        text = "\n".join(app.screen.query_one(FactList).lines)
        for key in ("Enter:", "Escape:", "w:", "a:", "Space:", "c:", "v:", "plus:", "minus:",
                    "Up arrow:", "Shift Left arrow:", "Control Q:", "q:", "Home:", "End:",
                    "Page Up:", "period:", "left bracket:", "right bracket:", "colon:"):
            assert key in text, key


async def test_settings_change_units_and_say_so(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("o")
        await pilot.pause()
        assert app.setting_value("Units") == "steps"
        await pilot.press("right")
        await pilot.pause()
        assert app.setting_value("Units") == "feet"
        assert any(t == "Units: feet." for t in said(app))


async def test_typed_command_runs_like_a_voice_command(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("colon")
        await pilot.pause()
        for ch in "where am i":
            await pilot.press("space" if ch == " " else ch)
        await pilot.press("enter")
        await pilot.pause()
        assert any(t.startswith("You are") for t in said(app))


async def test_ctrl_q_quits_with_status_0(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("ctrl+q")
        await pilot.pause()
    assert app.return_code in (0, None)


async def test_nothing_repaints_while_idle(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.pause(0.5)
        facts = app.screen.query_one(FactList)
        before = list(facts.lines)
        repaints = []
        original = facts.refresh

        def counting_refresh(*a, **k):
            repaints.append(1)
            return original(*a, **k)

        facts.refresh = counting_refresh  # type: ignore[method-assign]
        await pilot.pause(1.0)  # ticks run, the clock does not move: nothing changes
        assert facts.lines == before
        assert repaints == []


def record_bag(tmp_path):
    """A short real bag recorded by the simulator (depth, camera info, pose)."""
    import argparse

    from isana.commands.sim import walk

    bag = tmp_path / "walk.bag"
    walk(argparse.Namespace(map=None, from_place="Lobby", to_place="101", keys=None, obstacles=None,
                            log=None, speed="max", quiet=True, record=str(bag), record_depth="raw",
                            record_compression="none", max_s=3.0), source_name="sim")
    return bag


async def test_the_field_console_replays_a_bag_with_pause_step_and_speed(tmp_path):
    bag = record_bag(tmp_path)
    clock = FakeClock()
    options = SessionOptions(map_path="maps/demo/building.json", no_log=True)
    app = IsanaApp(options, speech=None, no_speech=True, clock=clock, field_source=str(bag))
    async with app.run_test() as pilot:
        await pilot.pause()
        lines = app.screen.query_one(FactList).lines
        assert any(line.startswith("ISANA field console") for line in lines)
        assert any(line.startswith("Replay: playing") for line in lines)
        clock.t += 1.0
        await pilot.pause(0.3)
        t_played = app.session.runner.t_of(app.session.state.stamp_ns)
        assert 0.5 <= t_played <= 1.6
        await pilot.press("p")
        clock.t += 1.0
        await pilot.pause(0.3)
        assert app.session.runner.t_of(app.session.state.stamp_ns) == t_played
        await pilot.press("full_stop")
        await pilot.pause()
        assert app.session.runner.t_of(app.session.state.stamp_ns) > t_played
        await pilot.press("right_square_bracket")
        await pilot.pause()
        assert app.session.speed == 2.0
        await pilot.press("w")
        await pilot.pause()
        assert any(t.startswith("You are") for t in said(app))


async def test_a_control_point_is_recorded_from_the_app(tmp_path, monkeypatch):
    monkeypatch.setenv("ISANA_LOG_DIR", str(tmp_path))
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("n")
        await pilot.pause()
        for ch in "Lobby":
            await pilot.press(ch)
        await pilot.press("enter")
        await pilot.pause()
    rows = (tmp_path / "control_points.csv").read_text().splitlines()
    assert rows[0].startswith("x_src,y_src,x_map,y_map")
    assert len(rows) == 2


@pytest.mark.parametrize(("keys", "expected"), [
    (["a"], "Lobby"),
    (["plus"], "Verbosity 2: chatty."),
    (["minus"], "Verbosity 0: terse."),
    (["c"], "Heading set."),
    (["f"], "No destination set."),
    (["5", "escape"], "Choice cleared."),
    (["0"], "Destinations:"),
    (["pageup"], "No elevator or stairs here."),
    (["h"], "Keys:"),
    (["x"], "does nothing here"),
])
async def test_each_cane_key_is_answered_in_words(tmp_path, keys, expected):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        for key in keys:
            await pilot.press(key)
        await pilot.pause()
        if app.screen is not None and not isinstance(app.screen, MainScreen):
            await pilot.press("escape")
            await pilot.pause()
        assert any(expected in t for t in said(app)), said(app)
        facts = app.screen.query_one(FactList)
        assert app.cursor_position == facts.cursor_offset()


async def test_marking_a_place_adds_it_to_the_destinations(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("k")
        await pilot.pause()
        for ch in "Coffee":
            await pilot.press(ch)
        await pilot.press("enter")
        await pilot.pause()
        assert any(t.startswith("Marked Coffee here") for t in said(app))
        assert "Coffee" in [p.name for p in app.session.engine.destinations]


async def test_push_to_talk_without_a_microphone_says_why_and_offers_typing(tmp_path):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("v")
        await pilot.pause()
        assert any("Voice input is unavailable" in t or "Listening" in t for t in said(app))


async def test_another_building_can_be_opened_from_the_app(tmp_path, repo_root):
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("b")
        await pilot.pause()
        path = str(repo_root / "maps" / "demo" / "building.json")
        await pilot.click("#prompt-input")
        app.screen.query_one("#prompt-input").value = path
        await pilot.press("enter")
        await pilot.pause()
        app.screen.query_one("#prompt-input").value = "601"
        await pilot.press("enter")
        await pilot.pause()
        assert app.session.start.name == "601"
        assert any(t.startswith("Opened building.json") for t in said(app))
        await pilot.press("w")
        await pilot.pause()
        assert any("601" in t and t.startswith("You are") for t in said(app))


async def test_a_live_source_that_goes_quiet_is_said_as_camera_lost(tmp_path, monkeypatch):
    """A live stream (stood in for by frames from a generator) that stops is said aloud."""
    from isana.io.sources import live
    from isana.types import Frame, Pose

    class QuietCamera:
        def __init__(self, arg):
            self.closed = False

        def __iter__(self):
            for i in range(3):
                yield Frame(i * 33_000_000, pose=Pose(17.5, 3.0, 0.0, 1, i * 33_000_000))
            while not self.closed:
                time.sleep(0.05)

        def describe(self):
            return "a test camera"

        def close(self):
            self.closed = True

    monkeypatch.setitem(live.LIVE_SOURCES, "realsense", QuietCamera)
    clock = FakeClock()
    options = SessionOptions(map_path="maps/demo/building.json", no_log=True)
    app = IsanaApp(options, speech=None, no_speech=True, clock=clock, field_source="live")
    async with app.run_test() as pilot:
        await pilot.pause(0.3)
        await pilot.press("w")
        await pilot.pause()
        assert any(t.startswith("You are in the Lobby") for t in said(app))
        clock.t += 2.0
        await pilot.pause(0.4)
        assert any(t.startswith("Camera lost") for t in said(app))


def _speak_into_a_fake_microphone(tmp_path, monkeypatch, *phrases: str) -> None:
    """Real espeak-ng speech of ``phrases`` (with room tone around it) as the microphone: each
    push to talk hears the next phrase."""
    import isana.hmi.asr.microphone as mic
    from tests.tui.fake_microphone import spoken, stream_factory

    recordings = [spoken(tmp_path, phrase) for phrase in phrases]
    factory = stream_factory([audio for audio, _ in recordings], recordings[0][1])
    monkeypatch.setattr(mic, "sounddevice_stream", lambda device=None: factory)


async def _talk(pilot, app, until: str) -> None:
    await pilot.press("v")
    await pilot.pause()
    assert any("Listening" in t for t in said(app)), said(app)
    await pilot.press("v")
    for _ in range(50):
        await pilot.pause(0.1)
        if any(until in t for t in said(app)):
            break


async def test_push_to_talk_recognises_real_speech_and_runs_the_command(tmp_path, monkeypatch):
    """Real espeak-ng speech through the real PocketSphinx recognizer, fed as a fake microphone."""
    _speak_into_a_fake_microphone(tmp_path, monkeypatch, "where am I")
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await _talk(pilot, app, "You are in the Lobby,")
        assert any(t.startswith("Heard: where am i") for t in said(app)), said(app)
        assert any(t.startswith("You are in the Lobby,") for t in said(app))


async def test_a_spoken_destination_is_confirmed_before_the_route_starts(tmp_path, monkeypatch):
    """Issue 20: a destination heard by voice (room numbers close to each other) is asked back;
    the route starts only after Enter. espeak-ng's default voice scores room-number navigations
    below the shipped bar (docs/VOICE.md), so this trainer lowers it (``--min-confidence``): a
    doubtful destination is then heard, and asked back, never taken."""
    _speak_into_a_fake_microphone(tmp_path, monkeypatch, "take me to room one oh five")
    app = IsanaApp(SessionOptions(log_path=str(tmp_path / "session.jsonl")), speech=None,
                   no_speech=True, clock=FakeClock(), min_confidence=0.02)
    async with app.run_test() as pilot:
        await _talk(pilot, app, "press Enter")
        assert any("press Enter" in t for t in said(app)), said(app)
        assert app.session.state.mode == "idle"
        await pilot.press("enter")
        await pilot.pause(0.3)
        assert app.session.state.mode == "navi", said(app)


async def test_a_spoken_destination_is_confirmed_by_saying_yes(tmp_path, monkeypatch):
    """Issue 20, by voice: the destination is asked back, "reset" said meanwhile is not acted on
    (only yes / no are heard while the answer is awaited), and "yes" starts the route. One
    recognizer serves every press."""
    _speak_into_a_fake_microphone(tmp_path, monkeypatch, "take me to room one oh five", "reset", "yes")
    import isana.hmi.asr as asr_pkg

    opened = []
    real_open = asr_pkg.open_recognizer

    def counting_open(*args, **kwargs):
        opened.append(args)
        return real_open(*args, **kwargs)

    monkeypatch.setattr(asr_pkg, "open_recognizer", counting_open)
    app = IsanaApp(SessionOptions(log_path=str(tmp_path / "session.jsonl")), speech=None,
                   no_speech=True, clock=FakeClock(), min_confidence=0.02)
    async with app.run_test() as pilot:
        await _talk(pilot, app, "press Enter")
        assert any("Say yes" in t for t in said(app)), said(app)
        before = len(said(app))
        await _talk(pilot, app, "did not understand")
        assert any("did not understand" in t for t in said(app)[before:]), said(app)
        assert app.session.state.mode == "idle" and app.session.state.pending is not None
        await _talk(pilot, app, "Heard: yes")
        await pilot.pause(0.3)
        assert app.session.state.mode == "navi", said(app)
        assert len(opened) == 1


def test_a_full_disk_mid_session_is_said_once_and_guidance_goes_on(tmp_path):
    import os

    from isana_tui.session import TrainerSession, TranscriptVoice

    if not os.path.exists("/dev/full"):
        pytest.skip("/dev/full is not available")
    clock = FakeClock()
    session = TrainerSession(SessionOptions(log_path=str(tmp_path / "s.jsonl")),
                             backend=TranscriptVoice(), clock=clock)
    session.log._fh.close()
    session.log._fh = open("/dev/full", "w", buffering=1)  # the disk fills up now  # noqa: SIM115
    session.press("w")
    for _ in range(10):
        clock.t += 0.2
        session.advance()
    texts = [line.text for line in session.transcript]
    assert sum(t.startswith("The session log stopped") for t in texts) == 1
    assert any(t.startswith("You are in the Lobby,") for t in texts)
    session.press("a")
    session.close()


async def test_settings_are_kept_for_the_next_session(tmp_path, monkeypatch):
    monkeypatch.setenv("ISANA_CONFIG_DIR", str(tmp_path / "cfg"))
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("o")
        await pilot.press("right")  # units: feet
        await pilot.pause()
    saved = (tmp_path / "cfg" / "settings.json")
    assert oct(saved.stat().st_mode & 0o777) == "0o600"
    app2, _ = make_app(tmp_path)
    async with app2.run_test() as pilot:
        await pilot.pause()
        assert app2.setting_value("Units") == "feet"


async def test_a_broken_settings_file_is_refused_in_one_line(tmp_path, monkeypatch):
    """Defaults would silently save over the user's file later: the file is named instead."""
    cfg = tmp_path / "cfg"
    cfg.mkdir()
    (cfg / "settings.json").write_text("{not json")
    monkeypatch.setenv("ISANA_CONFIG_DIR", str(cfg))
    app, _ = make_app(tmp_path)
    async with app.run_test() as pilot:
        await pilot.pause()
    assert app.return_code == 2
    assert (cfg / "settings.json").read_text() == "{not json"
