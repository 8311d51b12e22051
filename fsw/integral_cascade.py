"""Integrator with conditional integration in series with a fixed-point section cascade.

The flight form of every controller of seed 001 that has an integrator (pressure, the three
heading axes): ``C(z) = 1/(1 - z^-1) * R(z)`` (the split is derived in
:mod:`tools.rollout.design`). Per step::

    w[n] = sat(w[n-1] + e[n], -w_max, w_max)   unless held
    y[n] = sat(round(R(w)[n] * 2**-out_shift), -out_max, out_max)

Anti-windup is a clamp on the integrator at ``w_max``, where its DC contribution alone is the
output limit (``g * w_max = limit``, ``g`` the DC gain of R), plus a hold the caller may set.
The obvious alternative, holding the integrator while the *output* sits at a limit, is wrong
for these controllers: their large high-frequency gain (the derivative action of the
improper heading laws, kept by the roll-off) saturates the output on every step of the 100 Hz
heading, the held integrator lets the derivative lobe swing the output to the other limit,
and the loop chatters between the limits at 500 Hz (we tried it: the float twin did the
same). The clamp cannot be fooled by the transient: the integrator can hold the output at
its limit and no further.

Scaling and overflow behaviour: ``e`` is an integer at ``table.in_frac`` bits of the input
unit; ``w`` is exact (an integer sum, no rounding); R is a :class:`fsw.filters.SosCascade`
scaled for ``|w| <= w_max`` (no internal overflow, rounding error < 1 LSB of its output word
per section, see :mod:`fsw.filters`); the output is at ``table.out_frac`` bits of the output
unit, rounded to nearest (or shifted left when the cascade word is coarser), and saturated.
"""

from __future__ import annotations

from fsw.coefficients import Series
from fsw.filters import SosCascade


class IntegralCascade:
    """``step(e, hold) -> y``: integer in, integer out; see the module docstring."""

    __slots__ = ("table", "cascade", "w", "w_max", "rsh", "half", "lsh", "out_max", "dirn",
                 "sat", "y", "sat_count")

    def __init__(self, table: Series) -> None:
        self.table = table
        self.cascade = SosCascade(table.cascade)
        self.w_max = table.w_max
        self.rsh = max(0, table.out_shift)
        self.half = (1 << self.rsh) >> 1
        self.lsh = max(0, -table.out_shift)
        self.out_max = table.out_max
        self.dirn = table.direction
        self.w = 0
        self.sat = 0
        self.y = 0
        self.sat_count = 0

    def reset(self) -> None:
        """Integrator and cascade to zero (output 0): the state of a disabled axis."""
        self.cascade.reset()
        self.w = 0
        self.sat = 0
        self.y = 0

    def step(self, e: int, hold: int = 0) -> int:
        """One sample: error ``e`` (in_frac bits) in, output (out_frac bits) out."""
        if not hold:
            w = self.w + e
            if w > self.w_max:
                w = self.w_max
            elif w < -self.w_max:
                w = -self.w_max
            self.w = w
        y = self.cascade.step(self.w)
        if self.rsh:
            y = (y + self.half) >> self.rsh
        else:
            y = y << self.lsh
        if y > self.out_max:
            y = self.out_max
            self.sat = 1
            self.sat_count += 1
        elif y < -self.out_max:
            y = -self.out_max
            self.sat = -1
            self.sat_count += 1
        else:
            self.sat = 0
        self.y = y
        return y
