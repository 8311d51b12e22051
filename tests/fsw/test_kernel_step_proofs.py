"""The shared kernels and filters under the runtime tracer and the objects count of
tests/stepcheck.py: every step follows its helpers (recip under the matrix inverse, the
CORDIC table walk, the lookup axes) and builds nothing, reads no float, on inputs that reach
its saturations and refusals. (Their older AST and net-growth proofs are in their own test
modules.)"""

from __future__ import annotations

import random

import pytest

from fsw.apps.rollout import coefficients as C
from fsw import cordic
from fsw.cordic import Vectoring, atan2_bam
from fsw.filters import Integrator, RateLimiter, Saturation, SosCascade
from fsw.integral_cascade import IntegralCascade
from fsw.lookup import Axis, Bilinear, Linear1D, PeriodicAxis
from fsw.mat3 import Inverse3
from fsw.recip import recip
from fsw.trig import cos_q30, sin_q30
from tests.stepcheck import assert_no_new_objects, assert_traced_pure

rng = random.Random(9)
WIDE = [(rng.randint(-(1 << 26), 1 << 26),) for _ in range(300)]
ANGLES = [(rng.randint(0, (1 << 32) - 1),) for _ in range(300)]
PAIRS = [(rng.randint(-(1 << 40), 1 << 40), rng.randint(-(1 << 40), 1 << 40)) for _ in range(298)] + [(0, 0), (0, 5)]


def _q30(v: float) -> int:
    return round(v * (1 << 30))


class Lazy:
    """Calls made on demand: ``lazy[a:b]`` runs ``make(range(a, b))``."""

    def __init__(self, make) -> None:
        self.make = make

    def __getitem__(self, s: slice):
        return self.make(range(s.start or 0, s.stop))


def kernels():
    """(name, step, calls, state roots) for every kernel; the inputs reach the limits."""
    integ = Integrator(2.0, 1e-3, -1 << 20, 1 << 20)
    rl = RateLimiter(1000.0, 1e-3, -1 << 20, 1 << 20)
    sat = Saturation(-100, 100)
    cascade = SosCascade(C.STEER_MODEL)            # H_steer, Tustin at 1 kHz (generated table)
    ic = IntegralCascade(C.PRESSURE)
    v = Vectoring()
    lut1 = Linear1D([rng.randint(-2**31, 2**31) for _ in range(12)], Axis(-1000, 10, 12))
    lut2 = Bilinear([rng.randint(-2**31, 2**31) for _ in range(17 * 64)], Axis(0, 24, 17), PeriodicAxis(0, 26))
    m = Inverse3(entry_max=1.25, cond_max=100)
    mats = [[_q30(float(i % 4 == 0) + rng.uniform(-0.2, 0.2)) for i in range(9)] for _ in range(40)]
    mats.append([0] * 9)                                   # a refusal

    def loaded(ks):
        """Calls of ``m.invert()``, each after loading the next matrix (outside the check)."""
        for k in ks:
            m.a[:] = mats[k % len(mats)]
            yield ()
    out = [("Integrator", integ.step, [(x * 64, k % 7 == 0) for k, (x,) in enumerate(WIDE)], [integ]),
           ("RateLimiter", rl.step, WIDE, [rl]),
           ("Saturation", sat.step, [(x >> 18,) for (x,) in WIDE], [sat]),
           ("IntegralCascade", ic.step, [(x >> 10, k % 5 == 0) for k, (x,) in enumerate(WIDE)], [ic]),
           ("Vectoring", v.step, PAIRS, [v]),
           ("atan2_bam", atan2_bam, PAIRS, [cordic._SHARED]),
           ("sin_q30", sin_q30, ANGLES, []),
           ("cos_q30", cos_q30, ANGLES, []),
           ("recip", recip, [(d or 1, 40) for d in (x for (x,) in WIDE)], []),
           ("Linear1D", lut1.step, [(x >> 14,) for (x,) in WIDE], [lut1]),
           ("Bilinear", lut2.step, [(x, x * 977) for (x,) in WIDE], [lut2]),
           ("Inverse3", m.invert, Lazy(loaded), [m]),
           ("SosCascade", cascade.step, [(x >> 12,) for (x,) in WIDE], [cascade])]
    return out


@pytest.mark.parametrize("name,step,calls,roots", kernels(), ids=lambda x: x if isinstance(x, str) else "")
def test_kernel_is_integer_only_and_leaves_nothing(name, step, calls, roots):
    assert_traced_pure(step, calls[:60])
    assert_no_new_objects(step, calls[60:160], roots, warmup=calls[:60])
