"""Exact big-integer reference for a quantized cascade, and the back-to-back check.

Init/test time only. The reference uses the *same integer coefficients* as the kernel
(``b * 2**-fb``, ``a * 2**-fa``) but keeps every value as an exact rational
``num * 2**-exp`` (Python ints): no rounding at all, so the exponent grows by ``fa`` bits per
step. ``precision=P`` instead rounds each stored value to ``out_frac + P`` bits, for long
runs; its own error is then at most ``L1(1/A) * 2**-P`` LSB (state it where it is used).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from tools.design.quantize import CascadeTable, SectionTable, impulse_len, l1_norm
from tools.design.sos import sections_to_sos


class ExactSection:
    """Exact response of one :class:`SectionTable`; values are ``(num, exp)`` pairs."""

    __slots__ = ("t", "cap", "u1", "u2", "y1", "y2")

    def __init__(self, t: SectionTable, precision: int | None = None) -> None:
        self.t = t
        self.cap = None if precision is None else t.out_frac + precision
        self.u1 = self.u2 = self.y1 = self.y2 = (0, 0)

    def set_state(self, u1, u2, y1, y2) -> None:
        self.u1, self.u2, self.y1, self.y2 = u1, u2, y1, y2

    def step(self, u: tuple[int, int]) -> tuple[int, int]:
        t = self.t
        b0, b1, b2 = t.b
        a1, a2 = t.a
        terms = ((b0 * u[0], t.fb + u[1]), (b1 * self.u1[0], t.fb + self.u1[1]),
                 (b2 * self.u2[0], t.fb + self.u2[1]), (-a1 * self.y1[0], t.fa + self.y1[1]),
                 (-a2 * self.y2[0], t.fa + self.y2[1]))
        e = max(x[1] for x in terms)
        num = sum(n << (e - x) for n, x in terms)
        if self.cap is not None and e > self.cap:
            k = e - self.cap
            num = (num + (1 << (k - 1))) >> k
            e = self.cap
        y = (num, e)
        self.u2, self.u1 = self.u1, u
        self.y2, self.y1 = self.y1, y
        return y


def lsb_error(kernel_y: int, exact: tuple[int, int], frac: int) -> float:
    """``kernel_y * 2**-frac - exact`` in LSB of ``frac`` (float, exact until the division)."""
    num, e = exact
    k = e - frac
    if k >= 0:
        return ((kernel_y << k) - num) / (1 << k)
    return (kernel_y - (num << -k)) * 2.0 ** k  # exact value is coarser than the LSB


def exact_real(v: tuple[int, int]) -> float:
    num, e = v
    return num / (1 << e) if e >= 0 else float(num << -e)


@dataclass
class CheckReport:
    section_error_lsb: list[float]     # per section, fed the kernel's own input to it
    section_bound_lsb: list[float]
    max_error_lsb: float               # end to end, against the fully exact cascade
    end_to_end_bound_lsb: float
    snr_db: float                      # output against the exact cascade
    float_design_error_lsb: float      # against the unquantized float design (coefficients)
    zero_input_residual_lsb: float
    overflow_count: int
    n: int


def end_to_end_bound(table: CascadeTable) -> float:
    """Bound (output LSB) on the end-to-end error: each section's bound through the rest."""
    n = impulse_len(table.design.poles)
    total = 0.0
    secs = table.sections
    for i, s in enumerate(secs):
        if s.marginal:
            continue
        rest = [t.sos_row() for t in secs[i + 1:]]
        if any(t.marginal for t in secs[i + 1:]):
            return math.inf
        total += s.error_bound_lsb * l1_norm(rest, n) * 2.0 ** (secs[-1].out_frac - s.out_frac)
    return total


def run_check(table: CascadeTable, xs: list[int], precision: int | None = None,
              residual_steps: int = 0) -> CheckReport:
    """Run the kernel, the exact reference (end to end and per section) and the float design."""
    from fsw.filters import SosCascade
    k = SosCascade(table)
    secs = table.sections
    per = [ExactSection(t, precision) for t in secs]
    e2e = [ExactSection(t, precision) for t in secs]
    sec_err = [0.0] * len(secs)
    max_err = 0.0
    sig = noise = 0.0
    ys = []
    for x in xs:
        y = k.step(x)
        ys.append(y)
        u = (x, table.in_frac)
        v = (x, table.in_frac)
        for i, s in enumerate(k.sections):
            r = per[i].step(u)
            sec_err[i] = max(sec_err[i], abs(lsb_error(s.y, r, secs[i].out_frac)))
            u = (s.y, secs[i].out_frac)
            v = e2e[i].step(v)
        err = lsb_error(y, v, table.out_frac)
        max_err = max(max_err, abs(err))
        ref = exact_real(v) * 2.0 ** table.out_frac
        sig += ref * ref
        noise += err * err
    snr = math.inf if noise == 0 else 10 * math.log10(sig / noise) if sig > 0 else -math.inf
    # float design
    sos = sections_to_sos(
        [t.zpk for t in secs], table.design.k)
    yf = signal.sosfilt(sos, np.asarray(xs, dtype=float) * 2.0 ** -table.in_frac)
    fde = float(np.max(np.abs(np.asarray(ys, dtype=float) * 2.0 ** -table.out_frac - yf))) * 2.0 ** table.out_frac \
        if xs else 0.0
    resid = 0.0
    if residual_steps:
        for _ in range(residual_steps):
            k.step(0)
        tail = 0
        for _ in range(64):
            tail = max(tail, abs(k.step(0)))
        resid = float(tail)
    return CheckReport(sec_err, [t.error_bound_lsb for t in secs], max_err, end_to_end_bound(table),
                       snr, fde, resid, k.overflow_count, len(xs))
