"""Strapdown roll-angle integrator: roll rate in, roll angle out as a 32-bit binary angle.

phi[k+1] = phi[k] + p[k] * T, with phi in BAM32 (2**32 counts = one revolution, so the angle
wraps exactly, with no 2*pi constant to round) and p in :data:`fsw.apps.rv_roll.switching.RATE_Q`.

Scaling: the increment is ``(p_q7 * gain + 2**15) >> 16`` with ``gain`` =
round(T * 2**32 / (2*pi * 2**7) * 2**16), computed at init; at T = 1 ms the gain's relative
rounding error is below 1e-9, and each step rounds by at most 1/2 count (1.5e-9 rad).
The angle is stored modulo 2**32: wrapping is the intended behaviour of a binary angle.
"""

from __future__ import annotations

import math

from fsw.apps.rv_roll.switching import RATE_Q

BAM32_RAD = 2.0 * math.pi / 2**32  #: radians per count of a BAM32 angle
_GAIN_SHIFT = 16


class RollAngleIntegrator:
    """``step(p_q7)`` advances the BAM32 roll angle by one tick of ``period_s`` seconds."""

    __slots__ = ("phi", "_gain")

    def __init__(self, period_s: float) -> None:
        if not 0 < period_s <= 1.0:
            raise ValueError(f"tick period {period_s} s is out of (0, 1]")
        counts_per_lsb_tick = period_s * RATE_Q.lsb / BAM32_RAD
        self._gain = round(counts_per_lsb_tick * (1 << _GAIN_SHIFT))
        self.phi = 0

    def reset(self) -> None:
        self.phi = 0

    def step(self, p_q7: int) -> int:
        self.phi = (self.phi + ((p_q7 * self._gain + 32768) >> 16)) & 0xFFFFFFFF
        return self.phi

    @staticmethod
    def to_rad(phi_bam: int) -> float:
        """Signed angle in radians, in [-pi, pi). Telemetry and tests only."""
        return (phi_bam - (1 << 32) if phi_bam >= (1 << 31) else phi_bam) * BAM32_RAD
