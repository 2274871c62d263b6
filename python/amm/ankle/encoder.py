"""The rotary encoder of the ankle: Omron E6B2-CWZ1X, 1000 pulses per revolution (section 4.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import paper
from ..errors import ParameterError


@dataclass(frozen=True)
class Encoder:
    """An incremental encoder: the angle is known to one count.

    `pulses_per_rev` pulses per revolution (the paper's 1000 P/R); `decoding` counts per pulse
    (1 as the paper states the resolution; 4 for quadrature decoding of the A/B channels). A
    count is `2 pi / (pulses_per_rev * decoding)` rad (0.36 deg by default); readings truncate
    towards zero, as a counter zeroed at the rest position does.
    """

    pulses_per_rev: int = paper.ENCODER_PULSES_PER_REV
    decoding: int = 1

    def __post_init__(self) -> None:
        if not (isinstance(self.pulses_per_rev, int) and self.pulses_per_rev >= 1):
            raise ParameterError(f"invalid `pulses_per_rev`: {self.pulses_per_rev} (allowed: integer >= 1)")
        if self.decoding not in (1, 2, 4):
            raise ParameterError(f"invalid `decoding`: {self.decoding} (allowed: 1, 2 or 4)")

    @property
    def resolution(self) -> float:
        """One count, rad."""
        return 2.0 * np.pi / (self.pulses_per_rev * self.decoding)

    @property
    def resolution_deg(self) -> float:
        """One count, deg."""
        return 360.0 / (self.pulses_per_rev * self.decoding)

    def counts(self, angle: ArrayLike) -> NDArray[np.int64]:
        """Counts for true angles (rad), truncated towards zero."""
        return np.trunc(np.asarray(angle, dtype=float) / self.resolution).astype(np.int64)

    def read(self, angle: ArrayLike) -> NDArray[np.float64]:
        """The angle the controller sees, rad: a whole number of counts."""
        return self.counts(angle).astype(float) * self.resolution
