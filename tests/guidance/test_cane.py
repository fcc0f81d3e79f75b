"""The SmartCane model: keys, button gestures, the heading cue's intensity curve, Fig. 11."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isana.guidance.cane import (
    KEY_ACTIONS,
    ButtonDecoder,
    ButtonEvent,
    CaneStateMachine,
    HapticSettings,
    command_for_gesture,
    command_for_key,
    cue_phrase,
    haptic_cue,
    render_cue_tone,
    yaw_error_rad,
)

MS = 1_000_000


@pytest.mark.parametrize(("key", "action", "value"), [
    ("w", "where_am_i", None), ("a", "whats_around", None), ("space", "repeat", None),
    ("enter", "confirm", None), ("escape", "reset", None), ("c", "confirm_rotation", None),
    ("v", "push_to_talk", None), ("plus", "verbosity_up", None), ("+", "verbosity_up", None),
    ("minus", "verbosity_down", None), ("-", "verbosity_down", None), ("7", "select", 7),
    ("0", "select", 0), ("up", "step_forward", None), ("left", "turn_left", 15),
    ("right", "turn_right", 15), ("shift+left", "turn_left_90", 90), ("shift+right", "turn_right_90", 90),
    ("down", "step_back", None),
])
def test_each_cane_key_becomes_its_command(key, action, value) -> None:
    cmd = command_for_key(key, stamp_ns=42)
    assert cmd is not None
    assert (cmd.action, cmd.value, cmd.source, cmd.stamp_ns) == (action, value, "key", 42)


def test_keys_the_cane_does_not_use_give_no_command() -> None:
    assert command_for_key("q") is None
    assert command_for_key("ctrl+q") is None
    assert set(KEY_ACTIONS) >= {str(d) for d in range(10)}


def test_a_quick_press_and_release_is_one_click_once_the_window_closes() -> None:
    dec = ButtonDecoder(hold_ns=600 * MS, multi_click_ns=350 * MS)
    out = dec.feed(ButtonEvent("confirm", "down", 0)) + dec.feed(ButtonEvent("confirm", "up", 100 * MS))
    assert [g.kind for g in out] == ["press", "release"]
    assert dec.poll(300 * MS) == []
    (click,) = dec.poll(500 * MS)
    assert (click.kind, click.count, click.stamp_ns) == ("click", 1, 450 * MS)
    cmd = command_for_gesture(click)
    assert cmd is not None and cmd.action == "confirm"


def test_two_and_three_quick_clicks_are_a_double_and_a_triple_click() -> None:
    dec = ButtonDecoder()
    dec.tap("confirm", 0)
    dec.tap("confirm", 200 * MS)
    (double,) = dec.poll(2000 * MS)
    assert (double.kind, double.count) == ("click", 2)
    assert command_for_gesture(double).action == "repeat"
    for t in (3000, 3100, 3200):
        dec.tap("confirm", t * MS)
    (triple,) = dec.poll(4000 * MS)
    assert triple.count == 3 and command_for_gesture(triple).action == "where_am_i"


def test_holding_a_button_is_a_hold_not_a_click() -> None:
    dec = ButtonDecoder(hold_ns=600 * MS)
    dec.feed(ButtonEvent("confirm", "down", 0))
    assert dec.feed(ButtonEvent("confirm", "down", 100 * MS)) == []  # auto-repeat ignored
    (hold,) = dec.poll(700 * MS)
    assert (hold.kind, hold.stamp_ns) == ("hold", 600 * MS)
    out = dec.feed(ButtonEvent("confirm", "up", 900 * MS))
    assert [g.kind for g in out] == ["release"]
    assert dec.poll(5000 * MS) == []
    assert command_for_gesture(hold).action == "confirm_rotation"


def test_a_hold_is_found_on_release_without_a_poll() -> None:
    dec = ButtonDecoder(hold_ns=600 * MS)
    dec.feed(ButtonEvent("reset", "down", 0))
    out = dec.feed(ButtonEvent("reset", "up", 800 * MS))
    assert [g.kind for g in out] == ["hold", "release"]
    assert command_for_gesture(out[0]).action == "stop"


def test_a_keypad_digit_click_selects_a_candidate() -> None:
    dec = ButtonDecoder()
    dec.tap("3", 0)
    (click,) = dec.poll(1000 * MS)
    cmd = command_for_gesture(click)
    assert (cmd.action, cmd.value) == ("select", 3)


def test_the_cue_is_silent_inside_the_tolerance_and_names_the_side_outside() -> None:
    s = HapticSettings(tolerance_deg=10)
    assert haptic_cue(math.radians(9.9), s).side == "none"
    assert haptic_cue(math.radians(-10.0), s).intensity == 0.0
    assert haptic_cue(math.radians(30), s).side == "left"  # counter-clockwise target: turn left
    assert haptic_cue(math.radians(-30), s).side == "right"
    assert haptic_cue(math.radians(350), s).side == "none"  # wraps to 10° right: on the tolerance


def test_the_intensity_curve_runs_from_min_intensity_to_full_scale() -> None:
    s = HapticSettings(tolerance_deg=10, full_scale_deg=90, min_intensity=0.2)
    assert haptic_cue(math.radians(10.0001), s).intensity == pytest.approx(0.2, abs=1e-4)
    assert haptic_cue(math.radians(50), s).intensity == pytest.approx(0.6)
    assert haptic_cue(math.radians(90), s).intensity == pytest.approx(1.0)
    assert haptic_cue(math.radians(170), s).intensity == 1.0
    smooth = HapticSettings(tolerance_deg=10, full_scale_deg=90, min_intensity=0.0, curve="smooth")
    assert haptic_cue(math.radians(30), smooth).intensity == pytest.approx(0.15625)
    assert haptic_cue(math.radians(50), smooth).intensity == pytest.approx(0.5)


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(min_value=-math.pi, max_value=math.pi), st.floats(min_value=-math.pi, max_value=math.pi),
       st.sampled_from(["linear", "smooth"]))
def test_intensity_never_grows_as_the_error_shrinks(a, b, curve) -> None:
    s = HapticSettings(curve=curve)
    small, large = sorted((a, b), key=abs)
    ci, cj = haptic_cue(small, s), haptic_cue(large, s)
    assert 0.0 <= ci.intensity <= cj.intensity <= 1.0
    if cj.side != "none" and abs(large) < math.pi - 1e-9:  # at 180° either side is right
        assert cj.side == ("left" if large > 0 else "right")


def test_yaw_error_wraps_to_the_short_way_round() -> None:
    assert yaw_error_rad(math.radians(10), math.radians(350)) == pytest.approx(math.radians(20))
    assert yaw_error_rad(math.radians(-170), math.radians(170)) == pytest.approx(math.radians(20))
    assert yaw_error_rad(math.radians(170), math.radians(-170)) == pytest.approx(math.radians(-20))
    assert abs(yaw_error_rad(math.pi, 0.0)) == pytest.approx(math.pi)


@pytest.mark.parametrize(("deg", "phrase"), [
    (170, "turn around, to your left"), (90, "turn left"), (-40, "keep turning right"),
    (15, "turn left, a little more"), (3, "straight ahead"),
])
def test_the_cue_has_a_spoken_form(deg, phrase) -> None:
    assert cue_phrase(haptic_cue(math.radians(deg))) == phrase


def test_the_tone_buzzes_only_the_side_to_turn_toward_and_louder_for_larger_errors() -> None:
    far = render_cue_tone(haptic_cue(math.radians(80)))
    near = render_cue_tone(haptic_cue(math.radians(-20)))
    quiet = render_cue_tone(haptic_cue(0.0))
    assert far.shape[1] == 2 and far.dtype == np.float32
    assert np.abs(far[:, 1]).max() == 0.0 and np.abs(far[:, 0]).max() > 0.3
    assert np.abs(near[:, 0]).max() == 0.0 and 0 < np.abs(near[:, 1]).max() < np.abs(far[:, 0]).max()
    assert not quiet.any()
    assert np.abs(far).max() <= 1.0


def test_the_cane_state_machine_follows_fig_11() -> None:
    cane = CaneStateMachine()
    assert cane.update(0.0).side == "none" and cane.state == "idle"
    cane.request_heading(math.radians(90))
    assert cane.state == "heading"
    assert cane.update(0.0).side == "none"  # no guidance before Confirm rotation
    offset = cane.confirm_rotation(cane_yaw_rad=math.radians(10), user_yaw_rad=0.0)
    assert offset == pytest.approx(math.radians(-10))
    assert cane.state == "guiding"
    first = cane.update(math.radians(10))  # user at 0°, target 90°: strongly left
    later = cane.update(math.radians(70))  # user at 60°
    assert first.side == later.side == "left" and later.intensity < first.intensity
    assert cane.update(math.radians(98)).side == "none"  # user at 88°: reached
    assert cane.state == "idle"
    cane.request_heading(0.0)
    cane.reset()
    assert (cane.state, cane.target_yaw_rad) == ("idle", None)


def test_bad_haptic_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="need 0 <= tolerance_deg < full_scale_deg"):
        HapticSettings(tolerance_deg=30, full_scale_deg=20)
    with pytest.raises(ValueError, match="curve must be 'linear' or 'smooth'"):
        HapticSettings(curve="cubic")


def test_the_bump_cue_is_a_short_knock_on_both_motors():
    import numpy as np

    from isana.guidance.cane import render_bump_tone

    buf = render_bump_tone(sample_rate_hz=22050)
    assert buf.shape == (round(0.12 * 22050), 2)
    assert np.array_equal(buf[:, 0], buf[:, 1])  # both sides at once, unlike a heading cue
    assert 0.3 < float(np.abs(buf).max()) <= 1.0
    assert abs(float(buf[0, 0])) < 1e-3 and abs(float(buf[-1, 0])) < 1e-3  # no clicks
    assert float(np.abs(buf[-500:]).max()) < 0.05  # it dies away: a knock, not a buzz
