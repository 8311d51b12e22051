"""The integer tables a flight filter or controller is built from: what the flight image holds.

Design happens at design time (``hil design <app>``, :mod:`tools.design`): Tustin, section
pairing and quantizing there produce these plain integer records, written into the app's
generated, checked-in ``fsw/apps/<app>/coefficients.py``. The flight process only reads them
(no numpy, no scipy): a kernel's init copies the integers into its ``__slots__`` state.

The design tools extend each record with what it came from (roots, bounds, warnings), so a
design-time table can be handed to the same kernels in tests.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Section:
    """One direct-form-I section of :class:`fsw.filters.SosCascade` (all integers).

    Numerator ``b`` at ``fb`` fractional bits, shifted left by ``sh`` into the accumulator;
    denominator ``a = (a1, a2)`` at ``fa`` bits (Q2.fa; ``fa = 0`` for a marginal section with
    integer coefficients); error-feedback taps ``k``; ``guard`` extra fractional bits of the
    feedback state; input and output at ``in_frac`` / ``out_frac`` fractional bits of their
    units; the output saturates at ``[-out_max - 1, out_max]``.
    """

    b: tuple[int, int, int]
    fb: int
    sh: int
    a: tuple[int, int]
    fa: int
    k: tuple[int, int]
    guard: int
    in_frac: int
    out_frac: int
    out_max: int
    marginal: bool


@dataclass(frozen=True)
class Cascade:
    """Sections in series; the input is at ``in_frac`` bits with ``|x| <= in_max``."""

    sections: tuple[Section, ...]
    in_frac: int
    in_max: int

    @property
    def out_frac(self) -> int:
        return self.sections[-1].out_frac if self.sections else self.in_frac


@dataclass(frozen=True)
class Series:
    """Clamped exact integrator in series with a cascade (:class:`fsw.integral_cascade.IntegralCascade`).

    The integrator state (the running sum of inputs at ``in_frac`` bits) is clamped to
    ``[-w_max, w_max]``; the cascade maps it to its output word, ``out_shift`` moves that to
    ``out_frac`` bits (left when negative), and the output clamps to ``[-out_max, out_max]``.
    ``direction`` is the sign of the cascade's DC gain.
    """

    cascade: Cascade
    in_frac: int
    w_max: int
    out_frac: int
    out_shift: int
    out_max: int
    direction: int
