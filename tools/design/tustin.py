"""Tustin (bilinear) digitization in zero/pole/gain form. Init time only: floats allowed.

The continuous transfer function is given either as coefficient lists (descending powers of
``s``) or as factored text such as ``2.9238*(s+2.5)*(s^2+0.8939*s+0.7089)``. Roots are found in
the s-plane, factor by factor when the text is factored, and each root is mapped on its own::

    z = (1 + s/c) / (1 - s/c),   c = 2/T            (plain Tustin)
                                 c = w0 / tan(w0 T/2) (prewarped at w0)

A factor ``(s - a)`` becomes ``(c - a) (z - z_a) / (z + 1)``, so the discrete gain in front
of the factored form is ``k * prod(c - z_i) / prod(c - p_j)`` and the surplus ``(z + 1)``
factors give ``n - m`` zeros at ``z = -1`` (strictly proper input) or ``m - n`` poles at
``z = -1`` (improper input). Nothing is ever expanded into a polynomial in ``z``: scipy's
``bilinear`` does, and it moves the heading controllers' zero of ``(s + 2.5)`` from
0.9975031 to 0.99754.

Improper input (more zeros than poles) is either made proper by roll-off poles
``wr / (s + wr)`` (unit DC gain, ``wr = 2 pi rolloff_hz``; as many as the excess) or kept:
then the ``z = -1`` poles are reported in :attr:`DiscreteZpk.warnings` and the kernel
implements them in an exact integer section (marginally stable, see :mod:`fsw.filters`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

#: a pole closer than this to |z| = 1 is treated as marginal (exactly on the circle)
MARGINAL_TOL = 1e-12


@dataclass(frozen=True)
class ContinuousZpk:
    """``k * prod(s - zeros) / prod(s - poles)``; ``k`` is the factored-form gain."""

    zeros: tuple[complex, ...]
    poles: tuple[complex, ...]
    k: float


@dataclass(frozen=True)
class DiscreteZpk:
    """``k * prod(z - zeros) / prod(z - poles)`` at sample rate ``fs``.

    ``marginal_poles`` are the poles on the unit circle (exactly 1 or -1 here), ``warnings``
    says what a designer must know (improper input, marginal poles, pole clusters near z = 1).
    """

    zeros: tuple[complex, ...]
    poles: tuple[complex, ...]
    k: float
    fs: float
    marginal_poles: tuple[complex, ...] = ()
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def response(self, w: np.ndarray) -> np.ndarray:
        """Frequency response at ``w`` rad/s (float evaluation of the factored form)."""
        return zpk_eval(np.exp(1j * np.asarray(w, dtype=float) / self.fs), self.zeros, self.poles, self.k)

    @property
    def dc_gain(self) -> float | None:
        """H(1), or None when a pole sits at z = 1 (integrator)."""
        if any(abs(p - 1) < MARGINAL_TOL for p in self.poles):
            return None
        h = self.k
        for q in self.zeros:
            h *= 1 - q
        for p in self.poles:
            h /= 1 - p
        return float(np.real(h))


# --------------------------------------------------------------------------------------------
# parsing


def parse_coefficients(text: str) -> list[float]:
    """``"1, 2.5, 0"`` -> [1.0, 2.5, 0.0]; raises ValueError on malformed or non-finite input."""
    parts = [p.strip() for p in text.split(",")]
    if not parts or any(p == "" for p in parts):
        raise ValueError(f"malformed coefficient list {text!r}")
    out = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise ValueError(f"malformed coefficient {p!r} in {text!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"non-finite coefficient {p!r} in {text!r}")
        out.append(v)
    while len(out) > 1 and out[0] == 0.0:
        out.pop(0)
    return out


_NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_TERM = re.compile(rf"^({_NUM})?\*?(s(?:\^(\d+))?)?$")


def _poly_from_sum(text: str) -> list[float]:
    """``"s^2+0.8939*s+0.7089"`` -> [1, 0.8939, 0.7089] (descending powers)."""
    text = text.replace(" ", "")
    if not text:
        raise ValueError("empty polynomial")
    # split before a sign that is not the sign of an exponent (3e-15 stays whole)
    terms = [t for t in re.split(r"(?<![eE])(?=[+-])", text) if t]
    powers: dict[int, float] = {}
    for t in terms:
        sign = -1.0 if t.startswith("-") else 1.0
        body = t.lstrip("+-")
        m = _TERM.match(body)
        if not m or (m.group(1) is None and m.group(2) is None):
            raise ValueError(f"cannot read term {t!r} of {text!r}")
        coef = float(m.group(1)) if m.group(1) is not None else 1.0
        power = 0 if m.group(2) is None else int(m.group(3) or 1)
        powers[power] = powers.get(power, 0.0) + sign * coef
    deg = max(powers)
    return [powers.get(d, 0.0) for d in range(deg, -1, -1)]


def _split_top(text: str, sep: str) -> list[str]:
    out, depth, cur = [], 0, []
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise ValueError(f"unbalanced parentheses in {text!r}")
        if ch == sep and depth == 0:
            out.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    if depth:
        raise ValueError(f"unbalanced parentheses in {text!r}")
    out.append("".join(cur))
    return out


def parse_factored(text: str) -> tuple[float, list[complex]]:
    """Factored text -> (gain, roots). Roots are found factor by factor.

    Accepts ``K*(s+a)*(s^2+b*s+c)^2*s``: a product (``*``) of numbers, ``s``, ``s^n`` and
    parenthesised polynomials in ``s`` with an optional integer power. The gain returned is
    the leading-coefficient product, i.e. the ``k`` of ``k * prod(s - root)``.
    """
    text = text.replace(" ", "")
    if not text:
        raise ValueError("empty expression")
    gain = 1.0
    roots: list[complex] = []
    for f in _split_top(text, "*"):
        if f == "":
            raise ValueError(f"malformed product {text!r}")
        power = 1
        m = re.match(r"^\((.*)\)(?:\^(\d+))?$", f)
        if m:
            coeffs = _poly_from_sum(m.group(1))
            power = int(m.group(2) or 1)
        elif re.fullmatch(_NUM, f):
            gain *= float(f)
            continue
        else:
            coeffs = _poly_from_sum(f)
        if not all(math.isfinite(c) for c in coeffs) or coeffs[0] == 0.0:
            raise ValueError(f"bad factor {f!r}")
        gain *= coeffs[0] ** power
        roots.extend(list(_roots(coeffs)) * power)
    if not math.isfinite(gain):
        raise ValueError(f"non-finite gain in {text!r}")
    return gain, roots


def _roots(coeffs: list[float]) -> list[complex]:
    """Roots of one factor; quadratics by the cancellation-free formula."""
    c = [float(x) for x in coeffs]
    n_zero = 0
    while len(c) > 1 and c[-1] == 0.0:  # factors of s: roots at the origin
        c.pop()
        n_zero += 1
    out: list[complex] = [0j] * n_zero
    if len(c) == 2:
        out.append(complex(-c[1] / c[0]))
    elif len(c) == 3:
        a, b, cc = c
        disc = b * b - 4 * a * cc
        if disc >= 0:
            q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
            r1 = q / a
            r2 = cc / q if q != 0 else 0.0
            out.extend([complex(r1), complex(r2)])
        else:
            re_, im = -b / (2 * a), math.sqrt(-disc) / (2 * a)
            out.extend([complex(re_, im), complex(re_, -im)])
    elif len(c) > 3:
        out.extend(complex(r) for r in np.roots(c))
    return out


def continuous_from_text(num: str, den: str) -> ContinuousZpk:
    """Numerator and denominator as coefficient lists (``"1,2.5"``) or factored text."""
    kn, zn = _side(num)
    kd, pd = _side(den)
    if kd == 0.0:
        raise ValueError("denominator is zero")
    return ContinuousZpk(tuple(zn), tuple(pd), kn / kd)


def _side(text: str) -> tuple[float, list[complex]]:
    if "s" in text:
        return parse_factored(text)
    c = parse_coefficients(text)
    if all(x == 0.0 for x in c):
        return 0.0, []
    return c[0], _roots(c)


def continuous_from_coefficients(num: list[float], den: list[float]) -> ContinuousZpk:
    """Coefficient lists in descending powers of s."""
    num = [float(x) for x in num]
    den = [float(x) for x in den]
    if not all(math.isfinite(x) for x in num + den):
        raise ValueError("non-finite coefficient")
    while len(den) > 1 and den[0] == 0.0:
        den.pop(0)
    while len(num) > 1 and num[0] == 0.0:
        num.pop(0)
    if all(x == 0.0 for x in den):
        raise ValueError("denominator is zero")
    return ContinuousZpk(tuple(_roots(num)), tuple(_roots(den)), num[0] / den[0])


# --------------------------------------------------------------------------------------------
# the map


def with_rolloff(c: ContinuousZpk, fs: float, rolloff_hz: float | None,
                 order: int | None = None) -> ContinuousZpk:
    """``c * (wr / (s + wr))**order``, ``wr = 2 pi rolloff_hz`` (unit DC gain).

    ``order`` defaults to the excess of zeros over poles (at least one); no-op for None.
    """
    if rolloff_hz is None:
        return c
    if not (math.isfinite(rolloff_hz) and 0 < rolloff_hz < fs / 2):
        raise ValueError(f"roll-off frequency must be in (0, fs/2), got {rolloff_hz}")
    wr = 2 * math.pi * rolloff_hz
    if order is None:
        order = max(len(c.zeros) - len(c.poles), 1)
    return ContinuousZpk(c.zeros, c.poles + (complex(-wr),) * order, c.k * wr ** order)


def tustin(c: ContinuousZpk, fs: float, prewarp_hz: float | None = None,
           rolloff_hz: float | None = None, rolloff_order: int | None = None) -> DiscreteZpk:
    """Tustin of ``c`` at ``fs`` Hz, root by root (see the module docstring).

    ``rolloff_hz`` adds ``rolloff_order`` poles ``wr/(s + wr)`` (default: the excess of zeros
    over poles, at least one). Raises ValueError for ``fs <= 0``, a prewarp at or above
    Nyquist, or a continuous pole/zero at ``s = c`` (mapped to infinity).
    """
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive finite frequency, got {fs}")
    T = 1.0 / fs
    if prewarp_hz is None:
        cc = 2.0 / T
    else:
        if not (math.isfinite(prewarp_hz) and 0 < prewarp_hz < fs / 2):
            raise ValueError(f"prewarp frequency must be in (0, fs/2), got {prewarp_hz}")
        w0 = 2 * math.pi * prewarp_hz
        cc = w0 / math.tan(w0 * T / 2)
    c = with_rolloff(c, fs, rolloff_hz, rolloff_order)
    zeros = list(c.zeros)
    poles = list(c.poles)
    warnings: list[str] = []
    kd = complex(c.k)
    zd, pd = [], []
    for q in zeros:
        if abs(cc - q) < 1e-12 * cc:
            raise ValueError(f"zero at s = {q} maps to z = infinity")
        kd *= cc - q
        zd.append((cc + q) / (cc - q))
    for p in poles:
        if abs(cc - p) < 1e-12 * cc:
            raise ValueError(f"pole at s = {p} maps to z = infinity")
        kd /= cc - p
        pd.append((cc + p) / (cc - p))
    excess = len(zeros) - len(poles)
    if excess > 0:
        pd += [complex(-1.0)] * excess
        warnings.append(
            f"IMPROPER: {len(zeros)} zeros over {len(poles)} poles; Tustin puts {excess} pole(s) "
            "at z = -1 (marginally stable Nyquist mode). They are implemented in an exact "
            "integer section; add --rolloff-hz to avoid them.")
    elif excess < 0:
        zd += [complex(-1.0)] * (-excess)
    zd = [_clean(z) for z in zd]
    pd = [_clean(p) for p in pd]
    marginal = tuple(p for p in pd if abs(abs(p) - 1.0) < MARGINAL_TOL)
    for p in marginal:
        if abs(p - 1) >= MARGINAL_TOL and abs(p + 1) >= MARGINAL_TOL:
            raise ValueError(f"pole on the unit circle at {p} other than z = +-1 is not supported")
    unstable = [p for p in pd if abs(p) > 1.0 + MARGINAL_TOL]
    if unstable:
        raise ValueError(f"unstable discrete poles {unstable}")
    for p in marginal:
        warnings.append(f"MARGINAL pole at z = {p.real:+.0f}: kept exact, no rounding error "
                        "accumulates in it; its state is saturated (anti-windup)")
    near = [p for p in pd if p not in marginal and abs(1 - p) < 1e-2]
    if near:
        warnings.append(f"{len(near)} pole(s) within 1e-2 of z = 1 (closest {min(abs(1 - p) for p in near):.3g}):"
                        " double-width state needed; plain Q31 rounding would stick far from zero")
    return DiscreteZpk(tuple(zd), tuple(pd), float(np.real(kd)), float(fs), marginal, tuple(warnings))


def _clean(x: complex) -> complex:
    """Exact 1 and -1 stay exact; tiny imaginary parts of real roots are dropped."""
    x = complex(x)
    if abs(x.imag) < 1e-14 * max(1.0, abs(x)):
        x = complex(x.real, 0.0)
    if abs(x - 1) < 1e-15:
        return complex(1.0)
    if abs(x + 1) < 1e-15:
        return complex(-1.0)
    return x


def continuous_response(c: ContinuousZpk, w: np.ndarray) -> np.ndarray:
    """Frequency response of the continuous zpk at ``w`` rad/s."""
    return zpk_eval(1j * np.asarray(w, dtype=float), c.zeros, c.poles, c.k)


def zpk_eval(x: np.ndarray, zeros, poles, k: float) -> np.ndarray:
    """``k * prod(x - zeros) / prod(x - poles)`` evaluated factor by factor."""
    h = np.full(np.shape(x), k, dtype=complex)
    for q in zeros:
        h = h * (x - q)
    for p in poles:
        h = h / (x - p)
    return h
