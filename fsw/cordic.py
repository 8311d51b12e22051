"""Vectoring CORDIC: the angle (BAM32) and the length of an integer vector, integers only.

For the angles the seed 003 flight code takes from vectors (alpha = atan2(w, u),
beta = atan2(v, u), phi = atan2(c32, c33), the aero roll phia = atan2(v, w) and the total angle
of attack with the speed from (u, |(v, w)|)): :func:`atan2_bam` and :class:`Vectoring`.

Inputs: any Python ints ``y``, ``x`` in one common unit (any scale: only their ratio matters
for the angle). Output angle: BAM32 (:data:`fsw.trig.BAM32_Q`), **unsigned**, in [0, 2**32)
(2**32 = one turn; atan2 in (-pi, 0) comes out in (2**31, 2**32)). ``atan2_bam(0, 0) == 0``
by definition.
Magnitude (:attr:`Vectoring.mag`): ``sqrt(x**2 + y**2)`` in the unit of the inputs, rounded.

Method: exact folds first (negate into the right half plane, rotate by +-90 deg into
|angle| <= 45 deg), then the vector is pre-scaled by a shift so that ``max(|x|, |y|)`` has
exactly :data:`NORM_BITS` bits (left shifts are exact; right shifts, for inputs wider than
that, round), so a vector of 3 counts and one of 2**200 counts reach the same accuracy. Then
:data:`ITERATIONS` micro-rotations by atan(2**-i), i = 0..31, each a pair of rounding shifts
and adds; the angle accumulates in BAM32 with :data:`ANGLE_GUARD_BITS` extra fractional bits
and is rounded once at the end. The loop stops early when ``y`` reaches exactly 0 (axes and
diagonals come out exact). The CORDIC gain of the iterations actually run is removed from the
magnitude by a precomputed Q62 constant (:data:`INV_GAIN_BITS`), without division.

Error bound against ``math.atan2`` (in BAM32 counts, 1 count = 1.46e-9 rad): residual after
32 iterations <= atan(2**-31) = 0.3183 count, final rounding 0.5, angle-table rounding
32 * 2**-17 = 0.0003, datapath rounding (<= 0.71 count of 2**-43 of the vector per step,
counted twice: on the angle and on the convergence) 0.0036: **|error| <= 0.823 count**, for every
nonzero input. Magnitude: **|error| <= 0.5 + 2**-36 * hypot** in the input unit (the datapath
adds at most 37 units of 2**-43 relative; the gain constant 2**-62).
Both proved in ``tests/fsw/test_cordic.py``.

Scaling and overflow: after the pre-scale the components are below 2**44 and grow by at most
the CORDIC gain 1.647 times sqrt(2), so x and y stay below 2**46; the angle accumulator
(BAM32 * 2**16) stays within +-2**48; a C port holds every word in int64 (the gain product
``x * INV_GAIN`` needs 46 + 62 bits: 128-bit, or a 30-bit gain constant at 2**-30 relative).
Nothing saturates: the angle wraps modulo 2**32 by definition of a binary angle.
"""

from __future__ import annotations

import math

from fsw.trig import BAM32_Q

NORM_BITS = 44            #: pre-scaled max(|x|, |y|) has exactly this many bits
ITERATIONS = 32           #: micro-rotations, i = 0 .. ITERATIONS - 1
ANGLE_GUARD_BITS = 16     #: extra fractional bits of the BAM32 angle accumulator
INV_GAIN_BITS = 62        #: 1/gain constants are Q62
ERROR_BOUND_COUNTS = 0.823    #: |atan2_bam - atan2| in BAM32 counts (module docstring)

_HALF_TURN = 1 << 31
_QUARTER = 1 << 30
_MASK32 = BAM32_Q.max_int
_G = ANGLE_GUARD_BITS
_GH = 1 << (_G - 1)
#: per iteration: (shift i, rounding half 2**(i-1) or 0, atan(2**-i) in BAM32 * 2**16)
_STEPS = tuple((i, (1 << i) >> 1, round(math.atan(2.0**-i) * 2**(32 + _G) / (2 * math.pi)))
               for i in range(ITERATIONS))
#: 1/gain after k iterations, Q62, k = 0 .. ITERATIONS (the loop may stop early), exact to
#: 1 LSB: gain**2 = prod (4**i + 1) / 4**i is rational, so 1/gain = isqrt(4**sum(i) / prod)
_INV_GAIN = tuple(math.isqrt((4**sum(range(k)) << (2 * INV_GAIN_BITS))
                             // math.prod(4**i + 1 for i in range(k))) for k in range(ITERATIONS + 1))


class Vectoring:
    """``step(y, x)`` returns atan2(y, x) as BAM32 and writes the length into :attr:`mag`."""

    __slots__ = ("mag",)

    def __init__(self) -> None:
        self.mag = 0

    def step(self, y: int, x: int) -> int:
        if x == 0 and y == 0:
            self.mag = 0
            return 0
        z = 0
        if x < 0:                                # half turn: exact
            x = -x
            y = -y
            z = _HALF_TURN
        if y > x:                                # quarter turns: exact
            t = y
            y = -x
            x = t
            z += _QUARTER
        elif -y > x:
            t = -y
            y = x
            x = t
            z -= _QUARTER
        sh = NORM_BITS - x.bit_length()          # x >= |y| > 0 now
        if sh >= 0:
            x <<= sh
            y <<= sh
        else:
            h = 1 << (-sh - 1)
            x = (x + h) >> -sh
            y = (y + h) >> -sh
        z <<= _G
        done = ITERATIONS
        for i, h, a in _STEPS:
            if y > 0:
                t = x + ((y + h) >> i)
                y -= (x + h) >> i
                x = t
                z += a
            elif y < 0:
                t = x - ((y + h) >> i)
                y += (x + h) >> i
                x = t
                z -= a
            else:
                done = i
                break
        s = INV_GAIN_BITS + sh
        if s > 0:
            self.mag = (x * _INV_GAIN[done] + (1 << (s - 1))) >> s
        else:
            self.mag = (x * _INV_GAIN[done]) << -s
        return ((z + _GH) >> _G) & _MASK32


_SHARED = Vectoring()


def atan2_bam(y: int, x: int) -> int:
    """atan2(y, x) as an unsigned BAM32 angle (|error| <= 0.823 count); (0, 0) gives 0."""
    return _SHARED.step(y, x)
