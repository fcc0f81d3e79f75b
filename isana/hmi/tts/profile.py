"""Voice settings (rate, volume, voice, pitch) loaded from ``voices/profiles/<name>.toml``."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from isana.errors import InputFileError, UsageError
from isana.resources import VOICES_DIR

__all__ = ["PROFILE_DIR", "VoiceProfile", "available_profiles", "load_profile"]

#: the shipped profile folder (``isana/resources/voices/profiles``).
PROFILE_DIR = VOICES_DIR / "profiles"


@dataclass(frozen=True, slots=True)
class VoiceProfile:
    """How a voice sounds: words per minute, volume and pitch in [0, 1], a voice name."""

    name: str = "default"
    rate_wpm: float = 170.0
    volume: float = 0.8
    voice: str = "en-us"
    pitch: float = 0.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate_wpm) and 40 <= self.rate_wpm <= 600):
            raise ValueError(f"voice profile {self.name!r}: rate_wpm must be 40..600, got {self.rate_wpm}")
        for field_name in ("volume", "pitch"):
            value = getattr(self, field_name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f"voice profile {self.name!r}: {field_name} must be 0..1, got {value}")

    def louder(self, step: float = 0.1) -> VoiceProfile:
        """The same profile, ``step`` louder (at most 1)."""
        return replace(self, volume=min(1.0, round(self.volume + step, 3)))

    def quieter(self, step: float = 0.1) -> VoiceProfile:
        """The same profile, ``step`` quieter (at least 0)."""
        return replace(self, volume=max(0.0, round(self.volume - step, 3)))


def available_profiles(folder: Path = PROFILE_DIR) -> list[str]:
    """Names of the profiles in ``folder``, sorted."""
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def load_profile(name_or_path: str | Path | None = None, folder: Path = PROFILE_DIR) -> VoiceProfile:
    """The profile named ``name_or_path`` (a name in ``folder`` or a TOML file path).

    ``None`` gives ``default`` from the folder, or the built-in default when the folder lacks it.
    """
    if name_or_path is None:
        path = folder / "default.toml"
        if not path.is_file():
            return VoiceProfile()
    else:
        path = Path(name_or_path)
        if path.suffix != ".toml":
            path = folder / f"{name_or_path}.toml"
        if not path.is_file():
            names = ", ".join(available_profiles(folder)) or "none"
            raise UsageError(f"{path}: no such voice profile; available in {folder}: {names}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise InputFileError(f"{path}: not a valid TOML voice profile ({err})") from None
    known = {"name", "rate_wpm", "volume", "voice", "pitch"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise InputFileError(f"{path}: unknown voice settings {unknown}; expected some of {sorted(known)}")
    try:
        return VoiceProfile(
            name=str(data.get("name", path.stem)),
            rate_wpm=float(data.get("rate_wpm", 170.0)),
            volume=float(data.get("volume", 0.8)),
            voice=str(data.get("voice", "en-us")),
            pitch=float(data.get("pitch", 0.5)),
        )
    except (TypeError, ValueError) as err:
        raise InputFileError(f"{path}: {err}") from None
