"""3x3 matrix inverse in fixed point, by cofactors and a Newton reciprocal of the determinant.

For the seed 003 fast loop, which applies the inverse of the control-effectiveness matrix
(``N = g_a diag(g_a)^-1``, interpolated from tables every tick) to the moment demand:
:class:`Inverse3`, with a preallocated input :attr:`~Inverse3.a` and output
:attr:`~Inverse3.inv` (9 ints each, row-major), and ``invert()`` returning a status code.

Method: the nine cofactors and the determinant are computed exactly in integers (Python ints:
no rounding, no overflow); the reciprocal of the determinant comes from
:func:`fsw.recip.recip` with 29-30 significant bits; each adjugate entry times it is rounded
once into the output format. No division.

Guard (when the matrix is refused): the caller declares ``entry_max`` = M, a bound of
``|a_ij|`` in real units, and ``cond_max`` = kappa_max. For any 3x3 matrix with entries
bounded by M, each cofactor is a 2x2 determinant, so ``|C_ij| <= 2 M**2``, hence
``|inv_ij| <= 2 M**2 / |det|`` and ``||A^-1||_inf <= 6 M**2 / |det|``; with ``||A||_inf <= 3 M``
the condition number obeys ``kappa_inf(A) <= 18 M**3 / |det|``. So ``invert()`` refuses
(status :data:`SINGULAR`) when ``|det| < det_min`` with::

    det_min = max(18 M**3 / kappa_max,          # then kappa_inf(A) <= kappa_max
                  2 M**2 / out_q.max_value)     # then every |inv_ij| fits the output word

computed at init (:attr:`Inverse3.det_min_real`). An output entry that still does not fit
(inputs beyond the declared M) is refused too (status :data:`SATURATED`). A refused
inversion leaves :attr:`inv` as it was (the last good inverse; all zeros, i.e. no control,
before the first good one) and is counted in :attr:`refusals`.

Error bound against the exact inverse (``numpy.linalg.inv`` in the tests): with the
reciprocal ``r`` of the determinant within 0.51 LSB of a 2**29..2**30 word, each entry is
within **0.5 + 0.51 * 2**-29 * |inv_ij| LSB** of ``out_q``, where ``inv_ij`` is the exact
entry in LSB of ``out_q`` (at Q29: 0.5 + 0.51 |A^-1|_ij, e.g. <= 1.27 LSB when
|A^-1|_ij <= 1.5, <= 2.54 LSB at the Q2.29 limit of 4). Proved in ``tests/fsw/test_mat3.py``.

Scaling and overflow: inputs in ``in_q`` (q fractional bits), outputs in ``out_q`` (p);
``inv_int = adj * 2**(q + p) / det``. Cofactors need 2 * 32 + 1 bits, the determinant
3 * 32 + 2, the product ``adj * r`` about 96 (a C port uses 128-bit accumulators, as for any
exact 3x3 determinant of 32-bit words). Every output store is range-checked before anything
is written (all nine fit, or none is stored).
"""

from __future__ import annotations

import math

from fsw.fixedpoint import QFormat
from fsw.recip import recip

OK = 0            #: inverse written
SINGULAR = 1      #: |det| below the guard: refused, last good inverse kept
SATURATED = 2     #: an entry would not fit out_q: refused, last good inverse kept
RECIP_BITS = 29   #: |recip(det, bit_length(|det|) + RECIP_BITS)| is in (2**29, 2**30]
_NINE = tuple(range(9))


class Inverse3:
    """``invert()`` writes the inverse of the 3x3 matrix :attr:`a` into :attr:`inv`."""

    __slots__ = ("a", "inv", "in_q", "out_q", "det_min_real", "refusals", "det",
                 "_det_min", "_qp", "_lo", "_hi", "_w")

    def __init__(self, entry_max: float, cond_max: float,
                 in_q: QFormat = QFormat(32, 30), out_q: QFormat = QFormat(32, 29)) -> None:
        if not (entry_max > 0 and cond_max >= 1):
            raise ValueError(f"need entry_max > 0 and cond_max >= 1, got {entry_max}, {cond_max}")
        if entry_max > in_q.max_value:
            raise ValueError(f"entry_max {entry_max} does not fit {in_q}")
        self.in_q, self.out_q = in_q, out_q
        self.det_min_real = max(18 * entry_max**3 / cond_max, 2 * entry_max**2 / out_q.max_value)
        self._det_min = math.ceil(self.det_min_real * 2.0 ** (3 * in_q.frac_bits))
        self._qp = in_q.frac_bits + out_q.frac_bits
        if self._det_min.bit_length() + RECIP_BITS - self._qp < 1:
            raise ValueError(f"out_q {out_q} too fine for in_q {in_q} at det_min {self.det_min_real}")
        self._lo, self._hi = out_q.min_int, out_q.max_int
        self.a = [0] * 9
        self.inv = [0] * 9
        self._w = [0] * 9
        self.refusals = 0
        self.det = 0  #: determinant of the last :meth:`invert`, scale 2**-(3 in_q.frac_bits)

    def invert(self) -> int:
        """Invert :attr:`a` into :attr:`inv`; returns OK, SINGULAR or SATURATED (see module)."""
        a = self.a
        a0 = a[0]
        a1 = a[1]
        a2 = a[2]
        a3 = a[3]
        a4 = a[4]
        a5 = a[5]
        a6 = a[6]
        a7 = a[7]
        a8 = a[8]
        w = self._w
        w[0] = a4 * a8 - a5 * a7                # adjugate = transposed cofactors
        w[3] = a5 * a6 - a3 * a8
        w[6] = a3 * a7 - a4 * a6
        det = a0 * w[0] + a1 * w[3] + a2 * w[6]
        self.det = det
        if -self._det_min < det < self._det_min:
            self.refusals += 1
            return SINGULAR
        w[1] = a2 * a7 - a1 * a8
        w[4] = a0 * a8 - a2 * a6
        w[7] = a1 * a6 - a0 * a7
        w[2] = a1 * a5 - a2 * a4
        w[5] = a2 * a3 - a0 * a5
        w[8] = a0 * a4 - a1 * a3
        nd = (det if det > 0 else -det).bit_length()
        r = recip(det, nd + RECIP_BITS)         # 2**(nd + 29) / det, |r| in (2**29, 2**30]
        sh = nd + RECIP_BITS - self._qp         # >= 1 for |det| >= det_min (checked at init)
        h = 1 << (sh - 1)
        lo = self._lo
        hi = self._hi
        for k in _NINE:
            v = (w[k] * r + h) >> sh
            if v < lo or v > hi:
                self.refusals += 1
                return SATURATED
            w[k] = v
        inv = self.inv
        for k in _NINE:                          # element copy: a slice store builds a slice
            inv[k] = w[k]
        return OK
