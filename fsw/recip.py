"""Reciprocal by normalisation, a seed table and Newton-Raphson steps: no division in step.

For the divisions the flight laws cannot precompute: 1/det of the control-effectiveness matrix
(:mod:`fsw.mat3`), 1/(qbar S L) and the other run-time reciprocals of seed 003.

``recip(d, frac_bits)`` returns ``2**frac_bits / d`` rounded to an integer: if ``d`` has
``fd`` fractional bits, the result has ``frac_bits - fd`` fractional bits (e.g. d in Q16 and
frac_bits = 46 gives 1/d in Q30). ``d`` is any Python int.

Method: ``|d|`` is normalised with ``int.bit_length()`` to a mantissa ``m`` of exactly
:data:`WORK_BITS` = 40 bits (u = m / 2**40 in [1/2, 1); a wider ``d`` is rounded to 40 bits);
a 64-entry table indexed by the 6 bits after the leading one seeds ``x0 = 2 / (u_lo + u_hi)``
(the midpoint reciprocal of the table cell, relative error <= 2**-7, made at import by integer
division); three Newton steps ``x <- x (2 - u x)`` square the relative error each time
(2**-14, 2**-28, 2**-56) down to the datapath rounding (3 units of 2**-40); the result is
``x`` shifted by ``40 + bit_length - frac_bits`` with rounding to nearest.

Return convention and bound: the result is saturated to +-:data:`RECIP_MAX` = 2**31 - 1 (a
signed 32-bit word); ``d == 0`` returns ``+RECIP_MAX``. So ``abs(r) == RECIP_MAX`` signals
"saturated or division by zero"; the caller counts it. The sign is exact:
``recip(-d, f) == -recip(d, f)``. Whenever ``|2**f / d| <= RECIP_MAX + 1/2``,
**|recip(d, f) - 2**f / d| <= 0.51 LSB** (0.5 from the final rounding, at most
2**31 * 2**-38.4 = 0.0087 from the mantissa); proved against ``Fraction`` in
``tests/fsw/test_recip.py``.

Scaling and overflow: the mantissa is 40 bits, the Newton iterate ``x`` in (2**40, 2**41]
(Q40, 1/u in (1, 2]); the products ``m * x`` and ``x * (2**41 - e)`` are below 2**82 (a C port
needs a 128-bit product, or 31-bit mantissas with 64-bit products at 2**-29 relative). The
final store saturates at +-RECIP_MAX.
"""

from __future__ import annotations

WORK_BITS = 40                 #: bits of the normalised mantissa and of the Newton iterate
SEED_BITS = 6                  #: the seed table has 2**SEED_BITS entries
RECIP_MAX = (1 << 31) - 1      #: saturated result (and the result for d == 0)
ERROR_BOUND_LSB = 0.51         #: |recip - 2**f/d| when not saturated (module docstring)

_P = WORK_BITS
_HALF_P = 1 << (_P - 1)
_TWO_P = 2 << _P
_TOP = 1 << _P
_SEED_SHIFT = _P - 1 - SEED_BITS
_SEED_BASE = 1 << SEED_BITS
#: x0 for u in [(64 + j)/128, (65 + j)/128): 2 / (u_lo + u_hi) = 256 / (129 + 2 j), Q40
_SEED = tuple(((256 << _P) + (129 + 2 * j) // 2) // (129 + 2 * j) for j in range(_SEED_BASE))


def recip(d: int, frac_bits: int) -> int:
    """``2**frac_bits / d`` rounded (<= 0.51 LSB), saturated to +-RECIP_MAX; ``d == 0`` -> +RECIP_MAX."""
    if d == 0:
        return RECIP_MAX
    a = -d if d < 0 else d
    n = a.bit_length()
    if n > _P:
        m = (a + (1 << (n - _P - 1))) >> (n - _P)
        if m == _TOP:                       # rounded up to the next power of two
            m = _HALF_P
            n += 1
    else:
        m = a << (_P - n)
    x = _SEED[(m >> _SEED_SHIFT) - _SEED_BASE]
    x = (x * (_TWO_P - ((m * x + _HALF_P) >> _P)) + _HALF_P) >> _P
    x = (x * (_TWO_P - ((m * x + _HALF_P) >> _P)) + _HALF_P) >> _P
    x = (x * (_TWO_P - ((m * x + _HALF_P) >> _P)) + _HALF_P) >> _P
    s = _P + n - frac_bits                  # 1/|d| = x * 2**-(P + n)
    if s <= _P - 31:                        # 2**f/|d| > 2**(P - s) >= 2**31: saturated
        r = RECIP_MAX
    else:
        r = (x + (1 << (s - 1))) >> s
        if r > RECIP_MAX:
            r = RECIP_MAX
    if d < 0:
        return -r
    return r
