"""Uniform-breakpoint table lookup (fsw.lookup) against scipy's RegularGridInterpolator and
numpy.interp on the same integer tables."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from scipy.interpolate import RegularGridInterpolator

from fsw.fixedpoint import QFormat
from fsw.lookup import Axis, Bilinear, Linear1D, PeriodicAxis
from tests.fsw.kernel_alloc import assert_allocation_free
from tests.stepcheck import assert_step_source_is_pure

BOUND_LSB = 0.5          # module docstring: exact weights, one rounding
TOL = 1e-6               # the float oracle's own error on 32-bit values (~2**31 * 1e-16)
WORD = QFormat(32, 20)
vals = st.integers(WORD.min_int, WORD.max_int)


def _ref_axis(ax) -> np.ndarray:
    """Breakpoint positions relative to the origin (a periodic axis gets its closing node 2**32)."""
    n = ax.n + 1 if isinstance(ax, PeriodicAxis) else ax.n
    return np.arange(n, dtype=float) * 2.0**ax.shift


def _rel(ax, v: int) -> float:
    """The oracle's coordinate: offset from the origin, clamped or wrapped."""
    if isinstance(ax, PeriodicAxis):
        return float((v - ax.origin) % 2**32)
    return float(min(max(v - ax.origin, 0), (ax.n - 1) << ax.shift))


def _rgi(table, ax, ay) -> RegularGridInterpolator:
    grid = np.array(table, dtype=float).reshape(ax.n, ay.n)
    if isinstance(ay, PeriodicAxis):
        grid = np.hstack([grid, grid[:, :1]])
    return RegularGridInterpolator((_ref_axis(ax), _ref_axis(ay)), grid, method="linear")


@st.composite
def clamped_2d(draw):
    nx, ny = draw(st.integers(2, 9)), draw(st.integers(2, 9))
    ax = Axis(draw(st.integers(-(1 << 40), 1 << 40)), draw(st.integers(0, 26)), nx)
    ay = Axis(draw(st.integers(-(1 << 40), 1 << 40)), draw(st.integers(0, 26)), ny)
    table = draw(st.lists(vals, min_size=nx * ny, max_size=nx * ny))
    pts = draw(st.lists(st.tuples(st.integers(-(1 << 42), 1 << 42), st.integers(-(1 << 42), 1 << 42)),
                        min_size=1, max_size=20))
    return table, ax, ay, pts


@given(clamped_2d())
def test_bilinear_bound_against_scipy(case):
    table, ax, ay, pts = case
    lut, ref = Bilinear(table, ax, ay, WORD), _rgi(table, ax, ay)
    for x, y in pts:
        # points both inside the grid (offset from a breakpoint) and anywhere (clamped)
        inside = (ax.origin + x % ((ax.n - 1) << ax.shift or 1), ay.origin + y % ((ay.n - 1) << ay.shift or 1))
        for px, py in ((x, y), inside):
            want = ref([[_rel(ax, px), _rel(ay, py)]])[0]
            assert abs(lut.step(px, py) - want) <= BOUND_LSB + TOL


@settings(suppress_health_check=[HealthCheck.large_base_example])  # a whole 17 x 64 table per example
@given(st.lists(vals, min_size=17 * 64, max_size=17 * 64), st.lists(
    st.tuples(st.integers(-(1 << 26), 300 << 24), st.integers(0, 2**32 - 1)), min_size=1, max_size=30))
def test_bilinear_on_the_seed_003_grid(table, pts):
    # 003 design notes, table grid [C]: aT 0..22.5 deg in 1.40625 deg = 2**24 BAM32 steps
    # (17 rows), phia periodic in 5.625 deg = 2**26 steps (64 columns)
    ax, ay = Axis(0, 24, 17), PeriodicAxis(0, 26)
    assert ay.n == 64 and (ax.n - 1) << ax.shift == round(22.5 / 360 * 2**32)
    lut, ref = Bilinear(table, ax, ay, WORD), _rgi(table, ax, ay)
    for x, y in pts:
        assert abs(lut.step(x, y) - ref([[_rel(ax, x), _rel(ay, y)]])[0]) <= BOUND_LSB + TOL


@given(st.integers(2, 40).flatmap(lambda n: st.tuples(st.lists(vals, min_size=n, max_size=n),
                                                      st.integers(0, 30), st.integers(-(1 << 36), 1 << 36))),
       st.lists(st.integers(-(1 << 42), 1 << 42), min_size=1, max_size=30))
def test_linear_bound_against_numpy(case, xs):
    table, shift, origin = case
    ax = Axis(origin, shift, len(table))
    lut = Linear1D(table, ax, WORD)
    for x in xs:
        want = np.interp(_rel(ax, x), _ref_axis(ax), np.array(table, dtype=float))
        assert abs(lut.step(x) - want) <= BOUND_LSB + TOL


def test_nodes_are_exact_and_edges_clamp_with_a_count():
    ax, ay = Axis(100, 4, 3), Axis(-50, 2, 4)
    table = [10 * i + j for i in range(3) for j in range(4)]
    lut = Bilinear(table, ax, ay)
    assert [lut.step(100 + 16 * i, -50 + 4 * j) for i in range(3) for j in range(4)] == table
    assert lut.clamp_count == 0
    assert lut.step(-10**9, 10**9) == table[3] and lut.clamp_count == 2       # x low, y high
    assert lut.step(10**9, -50) == table[8] and lut.clamp_count == 3          # x high only
    assert lut.step(100 + 8, -50 + 2) == round((0 + 1 + 10 + 11) / 4)         # cell centre: 5.5 -> 6


def test_periodic_axis_wraps_between_the_last_and_first_column():
    ay = PeriodicAxis(0, 30)                     # 4 columns at 0, 90, 180, 270 deg
    lut = Bilinear([0, 100, 200, 300, 1000, 1100, 1200, 1300], Axis(0, 0, 2), ay)
    assert lut.step(0, 3 << 30) == 300 and lut.step(0, (7 << 29)) == 150    # 315 deg: (300 + 0) / 2
    assert lut.step(0, -(1 << 29)) == 150 and lut.clamp_count == 0


def test_shared_axes_read_many_tables_at_one_location():
    ax, ay = Axis(0, 8, 5), PeriodicAxis(0, 28)
    rng = np.random.default_rng(1)
    tabs = [Bilinear([int(v) for v in rng.integers(-2**31, 2**31, 5 * 16)], ax, ay) for _ in range(3)]
    first = tabs[0].step(777, 123456789)
    assert [first] + [t.read() for t in tabs[1:]] == [t.step(777, 123456789) for t in tabs]


def test_init_refuses_bad_tables():
    with pytest.raises(ValueError):
        Linear1D([1, 2, 3], Axis(0, 1, 4))
    with pytest.raises(ValueError):
        Linear1D([1, 2, 1 << 40], Axis(0, 1, 3))
    with pytest.raises(ValueError):
        Linear1D([1.0, 2, 3], Axis(0, 1, 3))


def test_steps_are_pure_and_allocation_free():
    for f in (Axis.locate, PeriodicAxis.locate, Linear1D.step, Linear1D.read, Bilinear.step, Bilinear.read):
        assert_step_source_is_pure(f)
    rng = np.random.default_rng(2)
    lut2 = Bilinear([int(v) for v in rng.integers(-2**31, 2**31, 17 * 64)], Axis(0, 24, 17),
                    PeriodicAxis(0, 26))
    lut1 = Linear1D([int(v) for v in rng.integers(-2**31, 2**31, 12)], Axis(-1000, 10, 12))
    pts = [(((k * 2654435761) & 0xFFFFFFFF) >> 3) - (1 << 26) for k in range(1000)]
    assert_allocation_free(lut2.step, [(x, x * 977) for x in pts])
    assert_allocation_free(lut1.step, [(x >> 14,) for x in pts])
