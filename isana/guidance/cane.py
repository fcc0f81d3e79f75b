"""The SmartCane emulation: keypad and buttons as keys, the two vibration motors as a heading cue.

Pure model (the paper's section 6.3 and Fig. 11): keys and button gestures become
:class:`~isana.types.Command` values; a heading error becomes a :class:`~isana.types.HapticCue`
(the side to turn toward, an intensity that falls as the error shrinks, nothing inside the
tolerance), a text bar, a phrase ("turn left, a little more") and optionally a stereo tone
buffer (left motor = left channel). :class:`CaneStateMachine` follows Fig. 11: Idle, a heading
guidance message, *Confirm rotation* (records the cane–user reference), guiding until the
heading is reached, Idle again. No clock, device or terminal here: the app plays the tone.

Angles: map-frame yaw, counter-clockwise from +x, so a positive heading error (target minus
current, wrapped by :func:`isana.geometry.wrap_angle_rad`) means turn left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

from isana.geometry import wrap_angle_rad
from isana.types import Action, Command, HapticCue

if TYPE_CHECKING:
    import numpy as np

__all__ = [
    "BUTTON_ACTIONS",
    "DIGIT_KEYS",
    "KEY_ACTIONS",
    "TURN_DEG",
    "ButtonDecoder",
    "ButtonEvent",
    "ButtonGesture",
    "CaneStateMachine",
    "HapticSettings",
    "command_for_gesture",
    "command_for_key",
    "cue_phrase",
    "haptic_cue",
    "render_bump_tone",
    "render_cue_tone",
    "yaw_error_rad",
]

DIGIT_KEYS: tuple[str, ...] = tuple(str(d) for d in range(10))

#: app key name (Textual's names) -> action. Digits select destination candidates.
KEY_ACTIONS: dict[str, str] = {
    **{digit: "select" for digit in DIGIT_KEYS},
    "enter": "confirm",
    "escape": "reset",
    "c": "confirm_rotation",
    "space": "repeat",
    "w": "where_am_i",
    "a": "whats_around",
    "f": "how_far",
    "h": "help",
    "s": "stop",
    "v": "push_to_talk",
    "plus": "verbosity_up",
    "minus": "verbosity_down",
    "up": "step_forward",
    "down": "step_back",
    "left": "turn_left",
    "right": "turn_right",
    "shift+left": "turn_left_90",
    "shift+right": "turn_right_90",
}

#: trainer turns: degrees per key (arrow 15°, shift+arrow 90°), carried in ``Command.value``.
TURN_DEG: dict[str, int] = {"left": 15, "right": 15, "shift+left": 90, "shift+right": 90}

#: other spellings of key names, as terminals and users type them.
_KEY_ALIASES: dict[str, str] = {
    "+": "plus", "=": "plus", "-": "minus", "_": "minus", " ": "space", "return": "enter",
    "esc": "escape", "ctrl+m": "enter", "ctrl+[": "escape", "question_mark": "h", "?": "h",
    "equals_sign": "plus", "underscore": "minus",
}


def normalize_key(key_name: str) -> str:
    """The canonical app key name for ``key_name`` (``"+"`` -> ``"plus"``, ``"Enter"`` -> ``"enter"``)."""
    raw = key_name if key_name == " " else key_name.strip()
    if raw in _KEY_ALIASES:
        return _KEY_ALIASES[raw]
    low = raw.lower()
    return _KEY_ALIASES.get(low, low)


def command_for_key(key_name: str, stamp_ns: int = 0) -> Command | None:
    """The SmartCane/trainer command for an app key, or ``None`` for keys the cane does not use.

    Digits carry the digit in ``value``; turns carry their degrees in ``value``.
    """
    key = normalize_key(key_name)
    action = KEY_ACTIONS.get(key)
    if action is None:
        return None
    value: int | None = None
    if action == "select":
        value = int(key)
    elif key in TURN_DEG:
        value = TURN_DEG[key]
    return Command(action=Action(action), source="key", stamp_ns=stamp_ns, key=key, value=value)


# -- buttons ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ButtonEvent:
    """A raw edge from the handle: ``button`` went ``down`` or ``up`` at ``stamp_ns``."""

    button: str
    kind: Literal["down", "up"]
    stamp_ns: int


@dataclass(frozen=True, slots=True)
class ButtonGesture:
    """What the decoder recognised: press, release, hold, or ``count`` clicks in a row."""

    button: str
    kind: Literal["press", "release", "hold", "click"]
    stamp_ns: int
    count: int = 1


#: (button, gesture kind, click count) -> action; hold gestures use count 1.
BUTTON_ACTIONS: dict[tuple[str, str, int], str] = {
    ("confirm", "click", 1): "confirm",
    ("confirm", "click", 2): "repeat",
    ("confirm", "click", 3): "where_am_i",
    ("confirm", "hold", 1): "confirm_rotation",
    ("reset", "click", 1): "reset",
    ("reset", "click", 2): "whats_around",
    ("reset", "hold", 1): "stop",
}


def command_for_gesture(gesture: ButtonGesture) -> Command | None:
    """The command for a decoded gesture (press/release alone mean nothing), or ``None``."""
    if gesture.kind not in ("click", "hold"):
        return None
    count = gesture.count if gesture.kind == "click" else 1
    if gesture.button in DIGIT_KEYS and gesture.kind == "click":
        return Command(Action.SELECT, source="key", stamp_ns=gesture.stamp_ns, key=gesture.button,
                       value=int(gesture.button))
    action = BUTTON_ACTIONS.get((gesture.button, gesture.kind, count))
    if action is None:
        return None
    return Command(Action(action), source="key", stamp_ns=gesture.stamp_ns, key=gesture.button, value=count)


@dataclass(slots=True)
class _ButtonState:
    down_ns: int | None = None
    held: bool = False
    clicks: int = 0
    last_up_ns: int = 0


@dataclass(slots=True)
class ButtonDecoder:
    """Press, release, hold and multi-click from stamped down/up edges, like a real handle.

    ``feed`` takes edges in time order; ``poll(now_ns)`` reports what time alone decides (a hold
    reached while the button is still down, a click series closed by silence). A press held
    ``hold_ns`` or longer is a hold (no click); releases within ``multi_click_ns`` of each
    other count as one multi-click, reported once the window closes.
    """

    hold_ns: int = 600_000_000
    multi_click_ns: int = 350_000_000
    _buttons: dict[str, _ButtonState] = field(default_factory=dict)

    def feed(self, event: ButtonEvent) -> list[ButtonGesture]:
        """Decode one edge; returns the gestures it completes (time-decided ones first)."""
        out = self.poll(event.stamp_ns)
        state = self._buttons.setdefault(event.button, _ButtonState())
        if event.kind == "down":
            if state.down_ns is not None:
                return out  # key auto-repeat or a bounce: still down
            state.down_ns = event.stamp_ns
            state.held = False
            out.append(ButtonGesture(event.button, "press", event.stamp_ns))
            return out
        if state.down_ns is None:
            return out  # an up without a down (lost edge)
        held_ns = event.stamp_ns - state.down_ns
        if not state.held and held_ns >= self.hold_ns:
            out.append(ButtonGesture(event.button, "hold", state.down_ns + self.hold_ns))
            state.held = True
        out.append(ButtonGesture(event.button, "release", event.stamp_ns))
        if not state.held:
            state.clicks += 1
            state.last_up_ns = event.stamp_ns
        state.down_ns = None
        state.held = False
        return out

    def tap(self, button: str, stamp_ns: int) -> list[ButtonGesture]:
        """A key of a terminal (no up edge): a down and an up at ``stamp_ns``."""
        pressed = self.feed(ButtonEvent(button, "down", stamp_ns))
        return pressed + self.feed(ButtonEvent(button, "up", stamp_ns))

    def poll(self, now_ns: int) -> list[ButtonGesture]:
        """Gestures decided by the passing of time up to ``now_ns``."""
        out: list[ButtonGesture] = []
        for name, state in self._buttons.items():
            if state.down_ns is not None and not state.held and now_ns - state.down_ns >= self.hold_ns:
                state.held = True
                state.clicks = 0  # a hold ends any click series
                out.append(ButtonGesture(name, "hold", state.down_ns + self.hold_ns))
            if (state.clicks and state.down_ns is None
                    and now_ns - state.last_up_ns >= self.multi_click_ns):
                out.append(ButtonGesture(name, "click", state.last_up_ns + self.multi_click_ns,
                                         count=state.clicks))
                state.clicks = 0
        out.sort(key=lambda g: g.stamp_ns)
        return out


# -- the heading cue ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class HapticSettings:
    """How the two motors guide: tolerance, full-scale error, the weakest perceptible buzz.

    Inside ``tolerance_deg`` the motors are off; the intensity grows from ``min_intensity``
    just outside it to 1 at ``full_scale_deg`` and beyond, along ``curve`` (``linear`` or
    ``smooth``, a smoothstep that changes gently near both ends).
    """

    tolerance_deg: float = 10.0
    full_scale_deg: float = 90.0
    min_intensity: float = 0.15
    curve: Literal["linear", "smooth"] = "linear"

    def __post_init__(self) -> None:
        if not (0.0 <= self.tolerance_deg < self.full_scale_deg <= 180.0):
            raise ValueError(
                f"haptic settings: need 0 <= tolerance_deg < full_scale_deg <= 180, got "
                f"{self.tolerance_deg} and {self.full_scale_deg}"
            )
        if not 0.0 <= self.min_intensity <= 1.0:
            raise ValueError(f"haptic settings: min_intensity must be 0..1, got {self.min_intensity}")
        if self.curve not in ("linear", "smooth"):
            raise ValueError(f"haptic settings: curve must be 'linear' or 'smooth', got {self.curve!r}")


def yaw_error_rad(target_yaw_rad: float, current_yaw_rad: float) -> float:
    """Target minus current yaw, wrapped to [-π, π); positive = turn left (counter-clockwise).

    For a map point rather than a yaw, use :func:`isana.geometry.heading_error_rad`.
    """
    return wrap_angle_rad(target_yaw_rad - current_yaw_rad)


def haptic_cue(heading_error_rad: float, settings: HapticSettings | None = None) -> HapticCue:
    """The motors' cue for a heading error (positive = the target is to the left)."""
    s = settings or HapticSettings()
    if not math.isfinite(heading_error_rad):
        raise ValueError(f"heading error must be finite, got {heading_error_rad!r}")
    err = wrap_angle_rad(heading_error_rad)
    magnitude_deg = round(abs(math.degrees(err)), 9)  # 10° in radians and back is still 10°
    if magnitude_deg <= s.tolerance_deg:
        return HapticCue(side="none", intensity=0.0, heading_error_rad=err)
    x = min(1.0, (magnitude_deg - s.tolerance_deg) / (s.full_scale_deg - s.tolerance_deg))
    if s.curve == "smooth":
        x = x * x * (3.0 - 2.0 * x)
    intensity = s.min_intensity + (1.0 - s.min_intensity) * x
    return HapticCue(side="left" if err > 0 else "right", intensity=round(intensity, 6),
                     heading_error_rad=err)


def cue_phrase(cue: HapticCue) -> str:
    """The cue in words, for speaking: from "turn around to your left" to "straight ahead"."""
    if cue.side == "none":
        return "straight ahead"
    magnitude_deg = round(abs(math.degrees(cue.heading_error_rad)), 6)
    if magnitude_deg >= 135.0:
        return f"turn around, to your {cue.side}"
    if magnitude_deg >= 60.0:
        return f"turn {cue.side}"
    if magnitude_deg >= 25.0:
        return f"keep turning {cue.side}"
    return f"turn {cue.side}, a little more"


def render_cue_tone(cue: HapticCue, duration_s: float = 0.25, sample_rate_hz: int = 22050,
                    frequency_hz: float = 220.0, pulse_hz: float = 8.0) -> np.ndarray:
    """A stereo buffer (n, 2) in [-1, 1] standing for the motors: the side's channel buzzes.

    Loudness follows the cue's intensity; the buzz pulses at ``pulse_hz`` like a motor. Silence
    (all zeros) inside the tolerance. Write it with ``isana.hmi.tts.tones.write_wav``.
    """
    import numpy as np

    n = max(1, round(duration_s * sample_rate_hz))
    out = np.zeros((n, 2), dtype=np.float32)
    if cue.side == "none" or cue.intensity <= 0.0:
        return out
    t = np.arange(n, dtype=np.float64) / sample_rate_hz
    carrier = np.sin(2.0 * np.pi * frequency_hz * t)
    envelope = 0.5 * (1.0 - np.cos(2.0 * np.pi * pulse_hz * t))  # motor pulses, 0..1
    ramp = np.minimum(1.0, np.minimum(t, t[-1] - t) / 0.005 + 1e-9)  # 5 ms fades: no clicks
    channel = 0 if cue.side == "left" else 1
    out[:, channel] = (0.8 * cue.intensity * carrier * envelope * ramp).astype(np.float32)
    return out


def render_bump_tone(duration_s: float = 0.12, sample_rate_hz: int = 22050,
                     frequency_hz: float = 110.0) -> np.ndarray:
    """The cane's bump cue for a blocked step: a short low knock on both channels (both
    motors at once, unlike a heading cue's one side), falling off in about 30 ms."""
    import numpy as np

    n = max(1, round(duration_s * sample_rate_hz))
    t = np.arange(n, dtype=np.float64) / sample_rate_hz
    knock = np.sin(2.0 * np.pi * frequency_hz * t) * np.exp(-t / 0.03)
    ramp = np.minimum(1.0, np.minimum(t, t[-1] - t) / 0.002 + 1e-9)  # no click at either end
    mono = (0.9 * knock * ramp).astype(np.float32)
    return np.stack([mono, mono], axis=1)


# -- Fig. 11 ----------------------------------------------------------------------------------


@dataclass(slots=True)
class CaneStateMachine:
    """The SmartCane's states (Fig. 11): ``idle`` → ``heading`` → ``guiding`` → ``idle``.

    ``request_heading`` (from the system) announces a target yaw; ``confirm_rotation`` (the
    user's ``c``) records the cane–user reference (the current cane heading versus the user's)
    and starts guiding; ``update`` gives the motors' cue and returns to ``idle`` once the
    heading is reached; ``reset`` stops everything.
    """

    settings: HapticSettings = field(default_factory=HapticSettings)
    state: Literal["idle", "heading", "guiding"] = "idle"
    target_yaw_rad: float | None = None
    reference_rad: float = 0.0

    def request_heading(self, target_yaw_rad: float) -> None:
        """A heading guidance message arrives; the user may confirm rotation."""
        self.target_yaw_rad = target_yaw_rad
        self.state = "heading" if self.state == "idle" else self.state

    def confirm_rotation(self, cane_yaw_rad: float, user_yaw_rad: float | None = None) -> float:
        """Record the cane–user reference (``user - cane``, 0 when only one heading is known)."""
        self.reference_rad = 0.0 if user_yaw_rad is None else yaw_error_rad(user_yaw_rad, cane_yaw_rad)
        if self.target_yaw_rad is not None:
            self.state = "guiding"
        return self.reference_rad

    def update(self, cane_yaw_rad: float) -> HapticCue:
        """The cue for the current cane heading; ``none`` unless guiding."""
        if self.state != "guiding" or self.target_yaw_rad is None:
            return HapticCue("none", 0.0, 0.0)
        user_yaw = cane_yaw_rad + self.reference_rad
        cue = haptic_cue(yaw_error_rad(self.target_yaw_rad, user_yaw), self.settings)
        if cue.side == "none":
            self.state = "idle"
            self.target_yaw_rad = None
        return cue

    def reset(self) -> None:
        """Back to idle, no target."""
        self.state = "idle"
        self.target_yaw_rad = None
