"""Pairing of discrete zeros and poles into second-order sections. Init time only.

The cascade is ``k * prod_i B_i(z^-1) / A_i(z^-1)`` with each ``B_i``, ``A_i`` built from at
most two roots (``1 - (r1 + r2) z^-1 + r1 r2 z^-2``), so no polynomial of higher degree is
ever formed. Order and pairing follow scipy's ``zpk2sos(pairing='nearest')``: the pole
nearest the unit circle is taken first, paired with its conjugate (or with the remaining real
pole nearest the circle) and with the zeros nearest to it, and lands in the *last* section.
Marginal poles (z = 1, z = -1) are taken out first and form exact integer sections placed at
the *front* of the cascade (see :mod:`fsw.filters`), so no rounding error is ever fed into them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tools.design.tustin import MARGINAL_TOL, DiscreteZpk


@dataclass(frozen=True)
class SectionZpk:
    """One section: up to two zeros and two poles (conjugate pairs or reals), unit gain."""

    zeros: tuple[complex, ...]
    poles: tuple[complex, ...]
    marginal: bool = False

    @property
    def b(self) -> tuple[float, float, float]:
        return _poly2(self.zeros)

    @property
    def a(self) -> tuple[float, float, float]:
        return _poly2(self.poles)

    @property
    def order(self) -> int:
        """Number of non-origin poles (1 for a first-order section)."""
        return sum(1 for p in self.poles if p != 0)


def _poly2(roots: tuple[complex, ...]) -> tuple[float, float, float]:
    roots = tuple(r for r in roots if r != 0)
    if len(roots) == 0:
        return (1.0, 0.0, 0.0)
    if len(roots) == 1:
        return (1.0, -float(np.real(roots[0])), 0.0)
    r1, r2 = roots
    return (1.0, -float(np.real(r1 + r2)), float(np.real(r1 * r2)))


def _is_real(x: complex) -> bool:
    return x.imag == 0.0


def _upper(roots) -> list[complex]:
    """Reals and one member (imag > 0) of each conjugate pair, like scipy's ``_cplxreal``."""
    out = [complex(r) for r in roots if _is_real(complex(r)) or complex(r).imag > 0]
    n_pos = sum(1 for r in roots if complex(r).imag > 0)
    n_neg = sum(1 for r in roots if complex(r).imag < 0)
    if n_pos != n_neg:
        raise ValueError("complex roots must come in conjugate pairs")
    return out


def _nearest(roots: list[complex], to: complex, which: str) -> int:
    idx = [i for i, r in enumerate(roots)
           if which == "any" or (which == "real") == _is_real(r)]
    if not idx:
        idx = list(range(len(roots)))
    return min(idx, key=lambda i: abs(roots[i] - to))


def _worst(roots: list[complex]) -> int:
    return min(range(len(roots)), key=lambda i: abs(1 - abs(roots[i])))


def pair_sections(d: DiscreteZpk) -> list[SectionZpk]:
    """Sections of ``d`` in cascade order (marginal first, worst stable poles last)."""
    marg = [p for p in d.poles if abs(abs(p) - 1) < MARGINAL_TOL]
    poles = [p for p in d.poles if abs(abs(p) - 1) >= MARGINAL_TOL]
    zeros = list(d.zeros)
    front = [SectionZpk((), tuple(marg[i:i + 2]), marginal=True) for i in range(0, len(marg), 2)]
    return front + _pair_nearest(zeros, poles)


def _pair_nearest(zeros: list[complex], poles: list[complex]) -> list[SectionZpk]:
    if not zeros and not poles:
        return []
    p = poles + [0j] * max(len(zeros) - len(poles), 0)
    z = zeros + [0j] * max(len(poles) - len(zeros), 0)
    if len(p) % 2 == 1:
        p.append(0j)
        z.append(0j)
    z = _upper(z)
    p = _upper(p)
    out: list[SectionZpk] = []
    while p:
        p1 = p.pop(_worst(p))
        if _is_real(p1) and not any(_is_real(x) for x in p):
            z1 = z.pop(_nearest(z, p1, "real"))
            out.append(SectionZpk((z1,), (p1,)))
        elif (len(p) + 1 == len(z) and not _is_real(p1)
              and sum(_is_real(x) for x in p) == 1 and sum(_is_real(x) for x in z) == 1):
            z1 = z.pop(_nearest(z, p1, "complex"))
            out.append(SectionZpk((z1, z1.conjugate()), (p1, p1.conjugate())))
        else:
            if _is_real(p1):
                reals = [i for i, x in enumerate(p) if _is_real(x)]
                p2 = p.pop(min(reals, key=lambda i: abs(1 - abs(p[i]))))
            else:
                p2 = p1.conjugate()
            if z:
                z1 = z.pop(_nearest(z, p1, "any"))
                if not _is_real(z1):
                    zz = (z1, z1.conjugate())
                elif z:
                    zz = (z1, z.pop(_nearest(z, p1, "real")))
                else:
                    zz = (z1,)
            else:
                zz = ()
            out.append(SectionZpk(zz, (p1, p2)))
    if z:
        raise AssertionError("pairing left zeros over")
    out.reverse()
    return out


def sections_to_sos(sections: list[SectionZpk], k: float) -> np.ndarray:
    """scipy-style ``sos`` array (gain in the first section) of the float design."""
    sos = np.array([list(s.b) + list(s.a) for s in sections], dtype=float)
    if len(sos):
        sos[0, :3] *= k
    return sos
