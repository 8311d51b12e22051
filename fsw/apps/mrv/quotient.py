"""Quotient of two integers in a chosen output format, by the Newton reciprocal of
:mod:`fsw.recip`: no division in step. For the run-time ratios of the seed 003 laws (the
kinematics' ``x / (u^2 + w^2)``, the moment demand over ``qbar S L``, the guidance's force
coefficient over ``qbar S``).

``ratio(num, den, out_frac)`` returns ``round(num / den * 2**out_frac)`` for ints ``num``,
``den`` in one common scale (any: only their ratio matters); ``den == 0`` returns 0 (the
callers' denominators are sums of squares or floored pressures: zero only at zero speed,
where the inversion is undefined by the document's own statement, 4-37).

Method: ``den`` normalised by its bit length ``nd``; ``r = recip(den, nd + 29)`` (29-30
significant bits, |r| in (2**29, 2**30], within 0.51 of its exact value); the product
``num * r`` is shifted by ``nd + 29 - out_frac`` with rounding to nearest.

Error bound against the exact quotient: |r - 2**(nd+29)/den| <= 0.51 gives a relative error
<= 0.51 * 2**-29 = 9.5e-10, plus the final rounding: **|ratio - q| <= 0.5 + 1e-9 |q| LSB**
(``q`` the exact quotient in LSB of the output); proved against ``Fraction`` in
``tests/fsw/apps/mrv/test_quotient.py``.

Scaling and overflow: Python ints are exact; the product ``num * r`` has bit_length(num) + 30
bits (a C port: 64 x 32 -> 96-bit product). The caller saturates on store.
"""

from __future__ import annotations

from fsw.recip import recip

RECIP_BITS = 29
ERROR_REL = 1e-9   #: relative part of the bound (module docstring)


def ratio(num: int, den: int, out_frac: int) -> int:
    """``round(num / den * 2**out_frac)`` (<= 0.5 LSB + 1e-9 relative); 0 when ``den == 0``."""
    if den == 0:
        return 0
    nd = (den if den > 0 else -den).bit_length()
    r = recip(den, nd + RECIP_BITS)
    s = nd + RECIP_BITS - out_frac
    if s > 0:
        return (num * r + (1 << (s - 1))) >> s
    return (num * r) << -s
