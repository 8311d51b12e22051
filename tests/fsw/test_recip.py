"""Newton-Raphson reciprocal (fsw.recip) against the exact rational 2**f / d (fractions)."""

from __future__ import annotations

import random
from fractions import Fraction

from hypothesis import example, given, strategies as st

from fsw.recip import ERROR_BOUND_LSB, RECIP_MAX, WORK_BITS, recip
from tests.fsw.kernel_alloc import assert_allocation_free
from tests.stepcheck import assert_step_source_is_pure

nonzero = st.one_of(st.integers(1, 1 << 64), st.integers(1, 1 << 400)).flatmap(
    lambda a: st.sampled_from([a, -a]))


def _check(d: int, f: int) -> None:
    exact = Fraction(1 << f, d) if f >= 0 else Fraction(1, d << -f)
    r = recip(d, f)
    if abs(exact) <= RECIP_MAX + Fraction(1, 2):
        assert abs(r - exact) <= ERROR_BOUND_LSB, (d, f, r, float(exact))
    else:
        assert r == (RECIP_MAX if d > 0 else -RECIP_MAX), (d, f, r)


@given(nonzero, st.integers(-1, 31))
@example(1, 30)
@example(3, 31)
@example((1 << WORK_BITS) - 1, 0)
@example((1 << (WORK_BITS + 1)) - 1, 70)        # mantissa rounds up to the next power of two
@example(-(1 << 200) - 1, 230)
def test_bound_where_the_result_fits(d, k):
    # f chosen so that the result is a 32-bit word of about k bits
    _check(d, abs(d).bit_length() + k - 1)


@given(nonzero, st.integers(-50, 500))
def test_bound_or_saturation_for_any_scaling(d, f):
    _check(d, f)


@given(nonzero, st.integers(0, 300))
def test_sign_is_exact(d, f):
    assert recip(-d, f) == -recip(d, f)


def test_zero_saturates_to_max():
    assert recip(0, 0) == RECIP_MAX and recip(0, 100) == RECIP_MAX


def test_powers_of_two_are_exact():
    # 2**f / 2**k = 2**(f-k) exactly: the Newton iterate converges from below onto 2 exactly
    for k in range(0, 120, 7):
        for f in (k, k + 1, k + 30):
            assert recip(1 << k, f) == 1 << (f - k)
            assert recip(-(1 << k), f) == -(1 << (f - k))


def test_bound_is_tight():
    # over many 32-bit results the worst error approaches the final rounding's 1/2 LSB
    rng = random.Random(3)
    worst = 0.0
    for _ in range(20000):
        d = rng.randint(1, 1 << 62)
        f = d.bit_length() + 30
        worst = max(worst, abs(float(recip(d, f) - Fraction(1 << f, d))))
    assert 0.499 < worst <= ERROR_BOUND_LSB


def test_step_is_pure_and_allocation_free():
    assert_step_source_is_pure(recip)
    rng = random.Random(4)
    cases = [(rng.randint(-(1 << 62), 1 << 62) >> rng.randint(0, 60), rng.randint(0, 100))
             for _ in range(990)]
    assert_allocation_free(recip, cases + [(0, 5), (1, 40)] * 5)
