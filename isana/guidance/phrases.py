"""Route-guidance wording: kept as a name for :mod:`isana.guidance.wording`, where the phrase
loader, the phrasebook and the direction helpers now live (one wording module)."""

from __future__ import annotations

from isana.guidance.wording import FEET_PER_M, Phrasebook, clock_hour, leftright_band, load_phrasebook

__all__ = [
    "FEET_PER_M",
    "Phrasebook",
    "clock_hour",
    "leftright_band",
    "load_phrasebook",
]
