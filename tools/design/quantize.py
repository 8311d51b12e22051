"""Q-format choice, scaling and integer coefficient tables for a section cascade. Init time.

For each section (cascade order from :func:`tools.design.sos.pair_sections`) this derives:

* **Denominator** ``a1, a2`` in Q2.30 (``fa = 30``, a 32-bit word). When Q2.30 cannot hold the
  section's poles to ``|d wn/wn|, |d zeta/zeta| <= 1e-4`` (for real poles ``|ds/s|``, s the
  pole's s-plane image through the inverse Tustin map) the word is widened in 16-bit steps
  (Q2.46, Q2.62, ...) and a warning says so. Marginal sections use exact integers (``fa = 0``).
* **Output format** ``out_frac``: the largest exponent such that the worst-case output for an
  input within the declared range (``in_range * L1 norm`` of the impulse response from the
  cascade input, or from the marginal section's saturation level, to this section's output,
  plus the propagated rounding error) fits the 32-bit word. So no internal overflow occurs.
* **Numerator** ``b0, b1, b2`` with its own exponent ``fb``: the nearest integers, except that
  ``b1`` is chosen so that ``sum(b)`` is the nearest integer to the DC target (the design's DC
  gain times the quantized denominator's ``A(1)``): each section's DC gain is exact to 1e-7.
  ``fb`` is at least the 32-bit-mantissa exponent and grows until the zeros hold the same
  1e-4 sensitivity; ``sh = fa + out_frac + guard - in_frac - fb >= 0`` aligns ``b * u`` with
  the accumulator.
* **Error feedback** ``k1, k2`` in {0, +-1, +-2}: the integer pair among (0,0), (1,0), (2,-1),
  (-1,0), (-2,-1) giving the smallest L1 norm of the noise transfer
  ``(1 - k1 z^-1 - k2 z^-2) / A(z)`` (first order for a real pole near 1, second order for a
  pair near 1).
* **Guard bits** ``guard`` (default 32): the feedback state carries ``out_frac + guard``
  fractional bits (the double-width state of CMSIS ``biquad_cas_df1_32x64``).

The arithmetic error bound of a section against the exact reference with the same integer
coefficients is ``0.5 + 0.5 * L1(NTF) * 2**-guard`` LSB of its output (``error_bound_lsb``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from scipy import signal

from fsw.coefficients import Cascade, Section
from tools.design.sos import SectionZpk, pair_sections
from tools.design.tustin import DiscreteZpk

WORD_BITS = 32
DEN_FRAC = 30            # Q2.30
SENSITIVITY = 1e-4       # |d wn / wn|, |d zeta / zeta|, |ds/s| per pole; |dz|/|1 - z| per zero
DC_TOL = 1e-7            # per-section DC gain relative error
EF_CANDIDATES = ((0, 0), (1, 0), (2, -1), (-1, 0), (-2, -1))
MAX_IMPULSE = 4_000_000


@dataclass(frozen=True)
class SectionTable(Section):
    """A flight :class:`fsw.coefficients.Section` with what its design gives (see the module docstring)."""

    zpk: SectionZpk
    l1_ntf: float
    error_bound_lsb: float
    pole_shift: float       # worst relative pole shift (wn, zeta or s) after quantization
    zero_shift: float

    @property
    def out_bits(self) -> int:
        return self.out_max.bit_length() + 1

    @property
    def den_q(self) -> str:
        return "int" if self.marginal else f"Q2.{self.fa}"

    def b_real(self) -> tuple[Fraction, Fraction, Fraction]:
        return tuple(Fraction(x, 1 << self.fb) if self.fb >= 0 else Fraction(x << -self.fb) for x in self.b)

    def a_real(self) -> tuple[Fraction, Fraction, Fraction]:
        return (Fraction(1), Fraction(self.a[0], 1 << self.fa), Fraction(self.a[1], 1 << self.fa))

    def sos_row(self) -> list[float]:
        """The quantized section as a float scipy ``sos`` row (real units)."""
        return [float(x) for x in self.b_real()] + [float(x) for x in self.a_real()]


@dataclass(frozen=True)
class CascadeTable(Cascade):
    """A flight :class:`fsw.coefficients.Cascade` of :class:`SectionTable`, plus its design and warnings."""

    design: DiscreteZpk
    warnings: tuple[str, ...]

    def sos(self) -> np.ndarray:
        return np.array([s.sos_row() for s in self.sections], dtype=float)

    def dc_gain(self) -> float | None:
        """Exact DC gain of the quantized stable part (None if it has no stable section)."""
        g = Fraction(1)
        seen = False
        for s in self.sections:
            if s.marginal:
                continue
            seen = True
            g *= sum(s.b_real()) / sum(s.a_real())
        return float(g) if seen else None


# --------------------------------------------------------------------------------------------
# sensitivity of quantized roots


def s_roots(a0: Fraction, a1: Fraction, a2: Fraction, fs: float) -> list[complex]:
    """s-plane images (inverse Tustin) of the roots of ``a0 + a1 z^-1 + a2 z^-2``.

    With ``z = (1+u)/(1-u)``, ``u = sT/2``, the polynomial becomes
    ``(a0 - a1 + a2) u^2 + 2 (a0 - a2) u + (a0 + a1 + a2)`` whose coefficients are formed
    exactly (Fractions), so roots near z = 1 keep their relative precision. Roots at z = 0
    appear as u = -1 (s = -2 fs); a root at z = -1 (u = infinity) is dropped.
    """
    c2, c1, c0 = a0 - a1 + a2, 2 * (a0 - a2), a0 + a1 + a2
    if a2 == 0 and a1 == 0:
        return []
    if c2 == 0:
        return [complex(-2 * fs * float(c0 / c1))] if c1 else []
    disc = c1 * c1 - 4 * c2 * c0
    if disc >= 0:
        sq = math.sqrt(float(disc / (c2 * c2)))
        bb = float(c1 / c2)
        q = -0.5 * (bb + math.copysign(sq, bb))
        r1 = q
        r2 = float(c0 / c2) / q if q != 0 else 0.0
        us = [complex(r1), complex(r2)]
    else:
        re_ = -float(c1 / (2 * c2))
        im = math.sqrt(float(-disc / (4 * c2 * c2)))
        us = [complex(re_, im), complex(re_, -im)]
    if a2 == 0:  # first-order section: drop the origin root u = -1
        us = sorted(us, key=lambda u: abs(u + 1))[1:]
    return [2 * fs * u for u in us]


def _design_s(roots: tuple[complex, ...], fs: float) -> list[complex]:
    return [2 * fs * (r - 1) / (r + 1) for r in roots if r != 0 and r != -1]


def root_shift(design_z: tuple[complex, ...], q: tuple[Fraction, Fraction, Fraction], fs: float) -> float:
    """Worst relative shift of quantized poles: |dwn/wn|, |dzeta/zeta| for a pair, |ds/s| real."""
    ds = _design_s(design_z, fs)
    qs = s_roots(q[0], q[1], q[2], fs)
    if len(ds) != len(qs):
        return math.inf
    if not ds:
        return 0.0
    if len(ds) == 1:
        return abs(qs[0] - ds[0]) / abs(ds[0])
    if ds[0].imag != 0:  # design pair is complex: wn and zeta of the quadratic
        wn_d, wn_q = math.sqrt(abs(ds[0] * ds[1])), math.sqrt(abs(qs[0] * qs[1]))
        ze_d = -(ds[0] + ds[1]).real / (2 * wn_d)
        ze_q = -(qs[0] + qs[1]).real / (2 * wn_q)
        return max(abs(wn_q - wn_d) / wn_d, abs(ze_q - ze_d) / abs(ze_d) if ze_d else abs(ze_q))
    best = math.inf
    for pq in (qs, qs[::-1]):
        best = min(best, max(abs(pq[i] - ds[i]) / abs(ds[i]) for i in range(2)))
    return best


def zero_shift(design_z: tuple[complex, ...], b: tuple[int, int, int]) -> float:
    """Worst |dz| / |1 - z| of the quantized zeros (z-plane; a zero at z = 1 stays exact)."""
    roots = [r for r in design_z if r != 0]
    if not roots:
        return 0.0
    if b[0] == 0:
        return math.inf
    q = [complex(x) for x in np.roots([float(c) for c in b[:len(roots) + 1]])]
    best = math.inf
    for pq in (q, q[::-1]):
        err = 0.0
        for r, x in zip(roots, pq):
            d = abs(1 - r)
            err = max(err, abs(x - r) / d if d > 0 else (0.0 if x == r else math.inf))
        best = min(best, err)
    return best


# --------------------------------------------------------------------------------------------
# the cascade


def impulse_len(poles) -> int:
    """Samples until the slowest stable pole has decayed by e^-37 (1e-16), plus 64."""
    r = max([abs(p) for p in poles if abs(abs(p) - 1) > 1e-12] + [0.0])
    if r <= 0:
        return 64
    n = int(math.ceil(37.0 / -math.log(r))) + 64
    if n > MAX_IMPULSE:
        raise ValueError(f"pole radius {r} decays too slowly to scale (needs {n} samples)")
    return n


def l1_norm(sos_rows: list[list[float]], n: int) -> float:
    """Sum of |h| over ``n`` samples of the cascade's impulse response (the worst-case gain)."""
    h = np.zeros(n)
    h[0] = 1.0
    if sos_rows:
        h = signal.sosfilt(np.array(sos_rows, dtype=float), h)
    return float(np.sum(np.abs(h)))


def _q(x: float, frac: int) -> int:
    return int(round(math.ldexp(x, frac)))


def _section_real(s: SectionZpk, gain: float) -> tuple[list[float], float]:
    """Float numerator (with gain) and the exact-from-roots DC sum of the numerator."""
    b = [gain * x for x in s.b]
    dc = gain
    for r in s.zeros:
        dc *= (1 - r)
    return b, float(np.real(dc))


def _den_dc(s: SectionZpk) -> float:
    d = 1.0 + 0j
    for r in s.poles:
        d *= (1 - r)
    return float(np.real(d))


def quantize_cascade(design: DiscreteZpk, in_frac: int = 31, in_range: float = 1.0,
                     guard: int = 32, error_feedback: bool = True, marginal_headroom_bits: int = 16,
                     den_frac: int = DEN_FRAC) -> CascadeTable:
    """Integer tables for ``design`` driven by inputs ``|x| <= in_range`` at ``in_frac`` bits.

    ``guard=0, error_feedback=False`` gives the plain-rounding direct form I (state at the
    output precision), kept for comparison. ``marginal_headroom_bits``: the exact marginal
    section saturates at ``in_range * 2**marginal_headroom_bits`` (anti-windup level).
    """
    if not (math.isfinite(in_range) and in_range > 0):
        raise ValueError(f"input range must be positive, got {in_range}")
    if design.k == 0 or not math.isfinite(design.k):
        raise ValueError(f"discrete gain must be finite and non-zero, got {design.k}")
    fs = design.fs
    secs = pair_sections(design)
    in_max = min(math.floor(in_range * 2.0 ** in_frac), (1 << (WORD_BITS - 1)) - 1)
    warnings = list(design.warnings)
    n_imp = impulse_len(design.poles)
    word_max = (1 << (WORD_BITS - 1)) - 1
    out: list[SectionTable] = []
    gain_left = design.k
    fu = in_frac
    src_max = in_max * 2.0 ** -in_frac  # real amplitude bound at the current source
    chain: list[list[float]] = []       # quantized float rows from the current source
    err_real = 0.0                      # propagated rounding error bound (real units)
    for idx, s in enumerate(secs):
        if s.marginal:
            a = s.a
            ai = (int(round(a[1])), int(round(a[2])))
            prev_max = out[-1].out_max if out else in_max
            omax = prev_max << marginal_headroom_bits
            out.append(SectionTable((1, 0, 0), 0, 0, ai, 0, (0, 0), 0, fu, fu, omax, True, s,
                                    0.0, 0.0, 0.0, 0.0))
            src_max = omax * 2.0 ** -fu
            chain = []
            err_real = 0.0
            continue
        gain, gain_left = gain_left, 1.0
        bf, dc_num = _section_real(s, gain)
        af = list(s.a)
        # denominator: Q2.30, widened until the poles hold
        fa = den_frac
        while True:
            aq = (_q(af[1], fa), _q(af[2], fa))
            ps = root_shift(s.poles, (Fraction(1), Fraction(aq[0], 1 << fa), Fraction(aq[1], 1 << fa)), fs)
            if ps <= SENSITIVITY or fa >= den_frac + 96:
                break
            fa += 16
        if ps > SENSITIVITY:
            raise ValueError(f"section {idx}: poles cannot be held to {SENSITIVITY} (shift {ps:.3g})")
        if fa != den_frac:
            warnings.append(f"section {idx}: coefficient sensitivity: Q2.{den_frac} would move the poles "
                            f"by more than {SENSITIVITY:g}; denominator widened to Q2.{fa} ({fa + 2}-bit word)")
        a_sum_q = 1.0 + math.ldexp(aq[0], -fa) + math.ldexp(aq[1], -fa)
        a_sum_d = _den_dc(s)
        ratio = a_sum_q / a_sum_d if a_sum_d != 0 else 1.0
        bf = [x * ratio for x in bf]
        dc_target = dc_num * ratio
        a_rows = [1.0, math.ldexp(aq[0], -fa), math.ldexp(aq[1], -fa)]
        # output format from the worst-case gain
        chain_i = chain + [bf + a_rows]
        l1_cum = l1_norm(chain_i, n_imp)
        l1_alone = l1_norm([bf + a_rows], n_imp)
        peak = src_max * l1_cum * (1 + 1e-6) + err_real * l1_alone
        fy = math.floor(math.log2((word_max - 2) / peak))
        while peak * 2.0 ** fy + 1.0 > word_max - 1:
            fy -= 1
        # error feedback and its noise gain
        if error_feedback:
            cands = EF_CANDIDATES
        else:
            cands = ((0, 0),)
        l1s = [(l1_norm([[1.0, -k1, -k2] + a_rows], n_imp), (k1, k2)) for (k1, k2) in cands]
        l1_ntf, kk = min(l1s)
        g = guard
        # numerator exponent
        bmax = max(abs(x) for x in bf)
        fb = (WORD_BITS - 1) - math.ceil(math.log2(bmax)) - 1
        if dc_target != 0:
            fb = max(fb, math.ceil(math.log2(0.5 / (DC_TOL * abs(dc_target)))))
        while True:
            bq = _quantize_num(bf, dc_target, fb, len([r for r in s.zeros if r != 0]))
            zs = zero_shift(s.zeros, bq)
            if zs <= SENSITIVITY or fb > 200:
                break
            fb += 8
        sh = fa + fy + g - fu - fb
        if sh < 0:
            if error_feedback or guard:
                g -= sh  # more guard bits rather than rounding the numerator
                sh = 0
            else:  # plain form: the numerator simply gets the alignment's exponent
                fb += sh
                sh = 0
                bq = _quantize_num(bf, dc_target, fb, len([r for r in s.zeros if r != 0]))
                zs = zero_shift(s.zeros, bq)
        bound = 0.5 + 0.5 * l1_ntf * 2.0 ** -g
        out.append(SectionTable(bq, fb, sh, aq, fa, kk, g, fu, fy, word_max, False, s,
                                l1_ntf, bound, ps, zs))
        chain = chain_i
        err_real = err_real * l1_alone + bound * 2.0 ** -fy
        fu = fy
    return CascadeTable(tuple(out), in_frac, in_max, design, tuple(warnings))


def _quantize_num(bf: list[float], dc_target: float, fb: int, n_zeros: int) -> tuple[int, int, int]:
    """Round b0 and b2, then pick b1 so that sum(b) is the nearest integer to the DC target."""
    b0 = _q(bf[0], fb)
    b2 = _q(bf[2], fb)
    if n_zeros == 0:
        return (b0, 0, 0)
    b1 = _q(dc_target, fb) - b0 - b2
    return (b0, b1, b2)
