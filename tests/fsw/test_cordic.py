"""Vectoring CORDIC (fsw.cordic): atan2 in BAM32 counts and the vector length, against exact
oracles (math.atan2, and the integer square root for the length)."""

from __future__ import annotations

import math

from hypothesis import example, given, strategies as st

from fsw.cordic import ERROR_BOUND_COUNTS, Vectoring, atan2_bam
from tests.fsw.kernel_alloc import assert_allocation_free
from tests.stepcheck import assert_step_source_is_pure

TURN = 1 << 32
QUARTER = 1 << 30


def _err_counts(y: int, x: int) -> float:
    """atan2_bam - atan2 in BAM32 counts, wrapped to [-2**31, 2**31)."""
    ref = math.atan2(float(y), float(x)) * TURN / (2 * math.pi)
    return (atan2_bam(y, x) - ref + TURN / 2) % TURN - TURN / 2


def _mag_err(y: int, x: int, mag: int) -> tuple[float, float]:
    """(mag - hypot, 0.5 + 2**-36 hypot) from the exact integer square root (64 extra bits)."""
    root = math.isqrt((x * x + y * y) << 128)       # floor(hypot * 2**64)
    err = ((mag << 64) - root) / 2.0**64             # within 2**-64 of mag - hypot
    return err, 0.5 + math.ldexp(root, -100) + 2.0**-60


ints = st.integers(-(1 << 40), 1 << 40)
wide = st.integers(-(1 << 900), 1 << 900)


@given(ints, ints)
@example(1, 0)
@example(0, 1)
@example(-1, 0)
@example(0, -1)
@example(1, 1)
@example(-3, -1)
def test_angle_bound_all_quadrants(y, x):
    if x or y:
        assert abs(_err_counts(y, x)) <= ERROR_BOUND_COUNTS


@given(st.integers(-2, 2), st.integers(-2, 2), st.integers(0, 880), st.integers(0, 880))
def test_angle_bound_tiny_and_huge_inputs(sy, sx, ey, ex):
    # components from 1 count up to 2**882: the pre-scale gives each the same accuracy
    y, x = sy << ey, sx << ex
    if x or y:
        assert abs(_err_counts(y, x)) <= ERROR_BOUND_COUNTS


@given(wide, wide)
def test_angle_bound_wide_random(y, x):
    if x or y:
        assert abs(_err_counts(y, x)) <= ERROR_BOUND_COUNTS


@given(st.integers(1, 1 << 600))
def test_axes_and_diagonals_are_exact(r):
    assert [atan2_bam(0, r), atan2_bam(r, 0), atan2_bam(0, -r), atan2_bam(-r, 0)] == \
        [0, QUARTER, 2 * QUARTER, 3 * QUARTER]
    assert [atan2_bam(r, r), atan2_bam(r, -r), atan2_bam(-r, -r), atan2_bam(-r, r)] == \
        [QUARTER // 2, 3 * QUARTER // 2, 5 * QUARTER // 2, 7 * QUARTER // 2]


def test_zero_vector_is_defined():
    v = Vectoring()
    v.mag = 99
    assert v.step(0, 0) == 0 and v.mag == 0 and atan2_bam(0, 0) == 0


def test_bound_is_tight():
    # over a dense fan of directions the worst error approaches the stated bound
    # (0.5 rounding + up to 0.318 residual): a bound far above the worst case would prove little
    worst = max(abs(_err_counts(round(1e9 * math.sin(t)), round(1e9 * math.cos(t))))
                for t in (k * 2 * math.pi / 20000 for k in range(20000)))
    assert 0.6 < worst <= ERROR_BOUND_COUNTS


@given(st.one_of(ints, wide, st.integers(-8, 8)), st.one_of(ints, wide, st.integers(-8, 8)))
@example(3, 4)
@example(0, 1)
@example(1, 1)
@example(0, 0)
def test_magnitude_bound(y, x):
    v = Vectoring()
    v.step(y, x)
    err, bound = _mag_err(y, x, v.mag)
    assert abs(err) <= bound


def test_pythagorean_triples_exact():
    # small integer lengths are recovered exactly (error <= 0.5 + 2**-36 hypot rounds to 0)
    v = Vectoring()
    for y, x, h in ((3, 4, 5), (-5, 12, 13), (8, -15, 17), (-7, -24, 25), (20, 21, 29), (0, -9, 9)):
        v.step(y, x)
        assert v.mag == h


def test_step_is_pure_and_allocation_free():
    assert_step_source_is_pure(Vectoring.step)
    assert_step_source_is_pure(atan2_bam)
    v = Vectoring()
    vectors = [((k * 40503) % 65536 - 30000, 12345 - (k * 7919) % 65536) for k in range(300)]
    vectors += [(y << 100, x << 100) for y, x in vectors[:100]] + [(0, 0), (0, 5), (7, 7), (-1, 0)] * 25
    assert_allocation_free(v.step, vectors)
    assert_allocation_free(atan2_bam, vectors)
