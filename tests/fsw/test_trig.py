"""sin/cos of a BAM32 angle in Q2.30 (fsw.trig): error bound, exact symmetries, generated table."""

from __future__ import annotations

import math
from fractions import Fraction

from hypothesis import example, given, strategies as st

from fsw import trig_table
from fsw.trig import QUARTER, SIN_Q, cos_q30, sin_q30
from tests.fsw.kernel_alloc import assert_allocation_free
from tests.stepcheck import assert_step_source_is_pure
from tools.design import trig_table as generator

ONE = 1 << 30
BOUND_LSB = 317          # module docstring: h**2/8 (315.7 LSB) + table 0.5 + shift 0.5
BAM_RAD = 2 * math.pi / 2**32
angles = st.integers(0, 2**32 - 1)


def _err_lsb(bam: int) -> tuple[float, float]:
    """(sin, cos) errors against math.sin/math.cos, in LSB of Q30."""
    x = bam * BAM_RAD
    return sin_q30(bam) - ONE * math.sin(x), cos_q30(bam) - ONE * math.cos(x)


def test_bound_is_below_the_2_pow_minus_21_requirement():
    # seed 002 notes, "error <= 2**-21": 2**-21 is 512 LSB of Q30; h**2/8 with h = (pi/2)/1024
    h = (math.pi / 2) / (1 << trig_table.INDEX_BITS)
    assert h * h / 8 * ONE + 1.0 <= BOUND_LSB < 2.0**-21 / SIN_Q.lsb


@given(angles)
@example(0)
@example(1)
@example(2**32 - 1)
@example(QUARTER // 2)
def test_error_bound_over_the_whole_circle(bam):
    es, ec = _err_lsb(bam)
    assert abs(es) <= BOUND_LSB and abs(ec) <= BOUND_LSB


@given(st.integers(0, 3), st.integers(-(1 << 21), 1 << 21))
def test_error_bound_at_the_quadrant_boundaries(q, off):
    bam = (q * QUARTER + off) % 2**32
    es, ec = _err_lsb(bam)
    assert abs(es) <= BOUND_LSB and abs(ec) <= BOUND_LSB


def test_error_bound_at_every_interval_midpoint():
    # the interpolation error of each interval peaks near its midpoint: check all 4096 of the
    # circle, and that the bound is tight there (a bound much above the worst case proves little)
    step = QUARTER >> trig_table.INDEX_BITS
    worst = max(max(abs(e) for e in _err_lsb(k * step + step // 2))
                for k in range(4 << trig_table.INDEX_BITS))
    assert 310 < worst <= BOUND_LSB


@given(st.integers(0, QUARTER - 1))
def test_interpolation_rounds_to_nearest(bam):
    # against the exact (rational) linear interpolation of the same table, first quadrant:
    # one rounding, so within 1/2 LSB (a truncating shift would miss this by up to 1 LSB)
    w_bits = 30 - trig_table.INDEX_BITS
    i, f = bam >> w_bits, bam & ((1 << w_bits) - 1)
    t = trig_table.SIN_Q30
    exact = t[i] + (t[i + 1] - t[i]) * Fraction(f, 1 << w_bits)
    assert -Fraction(1, 2) <= sin_q30(bam) - exact < Fraction(1, 2)


@given(angles)
@example(QUARTER)
@example(3 * QUARTER)
def test_symmetries_are_exact(x):
    s = sin_q30(x)
    assert sin_q30(-x) == -s                       # odd (signed input, taken modulo 2**32)
    assert sin_q30((2**32 - x) % 2**32) == -s      # the same as an unsigned BAM32
    assert sin_q30(x + 2 * QUARTER) == -s          # half turn
    assert cos_q30(x) == sin_q30(x + QUARTER)      # quarter turn
    assert cos_q30(-x) == cos_q30(x)               # even
    assert sin_q30(2 * QUARTER - x) == s           # mirror about the quarter turn


def test_exact_values_at_the_axes():
    assert [sin_q30(q * QUARTER) for q in range(4)] == [0, ONE, 0, -ONE]
    assert [cos_q30(q * QUARTER) for q in range(4)] == [ONE, 0, -ONE, 0]


def test_monotonic_in_the_first_quadrant():
    t = trig_table.SIN_Q30
    n = 1 << trig_table.INDEX_BITS
    assert all(t[k] < t[k + 1] for k in range(n)) and t[n + 1] == t[n - 1]   # guard = mirror


def test_checked_in_table_is_what_the_generator_writes():
    with open(trig_table.__file__) as f:
        assert f.read() == generator.render()
    assert generator.main(["--check"]) == 0


def test_step_is_pure_and_allocation_free():
    assert_step_source_is_pure(sin_q30)
    assert_step_source_is_pure(cos_q30)
    angles = [((k * 2654435761) & 0xFFFFFFFF,) for k in range(500)]
    assert_allocation_free(sin_q30, angles)
    assert_allocation_free(cos_q30, angles)
