"""The 1 kHz heading signals from the 100 Hz INS and guidance (fsw.apps.rollout.heading_estimate)."""

from __future__ import annotations

import math

from hypothesis import given, strategies as st

from fsw.apps.rollout.heading import HEADING_LSB_RAD, PSI_FINE_BITS, PSI_FINE_LSB_RAD
from fsw.apps.rollout.heading_estimate import GAIN_SHIFT, CommandLag, CommandRamp, HeadingEstimator
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

DT = 1e-3


def _ins(psi_rad: float, r_rad_s: float) -> tuple[int, int]:
    """The INS_NAV counts for a heading and yaw rate (1e-4 rad, 1e-4 rad/s, rounded)."""
    return round(psi_rad / HEADING_LSB_RAD), round(r_rad_s / 1e-4)


@given(st.floats(-0.05, 0.05), st.floats(-0.02, 0.02))
def test_tracks_a_constant_rate_turn_between_samples(psi0, r):
    # psi(t) = psi0 + r t, INS every 10 ticks: after the start-up (8 samples of the 1/8
    # correction), the 1 kHz estimate stays within 1 INS count (1e-4 rad: the INS rounding of
    # the heading, plus the rate's rounding times 10 ms) of the true heading at EVERY tick,
    # where the held INS value lags by up to r * 10 ms.
    est = HeadingEstimator(DT)
    worst = 0.0
    for k in range(600):
        t = k * DT
        fresh = k % 10 == 0
        psi_c, r_c = _ins(psi0 + r * t, r)
        out = est.step(psi_c, r_c, 1 if fresh else 0)
        if k >= 300:
            worst = max(worst, abs(out * PSI_FINE_LSB_RAD - (psi0 + r * t)))
    assert worst <= 1.0 * HEADING_LSB_RAD


def test_no_staircase():
    # a 0.01 rad/s turn: the held INS heading steps 1 count every 10 ms; the estimate moves
    # by a fine count fraction each tick (no step larger than a quarter of an INS count)
    est = HeadingEstimator(DT)
    prev = None
    biggest = 0
    for k in range(1000):
        psi_c, r_c = _ins(0.01 * k * DT, 0.01)
        out = est.step(psi_c, r_c, 1 if k % 10 == 0 else 0)
        if prev is not None and k > 200:
            biggest = max(biggest, abs(out - prev))
        prev = out
    assert biggest <= (1 << PSI_FINE_BITS) // 4


def test_rate_bias_leaves_the_stated_error():
    # the docstring's steady error: 2**GAIN_SHIFT * b * 10 ms for a rate bias b
    est = HeadingEstimator(DT)
    b = 0.002  # rad/s, 20 counts
    for k in range(3000):
        est.step(0, round(b / 1e-4), 1 if k % 10 == 0 else 0)
    expected = (1 << GAIN_SHIFT) * b * 10 * DT
    err = est.psi_fine * PSI_FINE_LSB_RAD
    assert math.isclose(err, expected, rel_tol=0.15)


def test_reset_restarts_from_the_next_fix():
    est = HeadingEstimator(DT)
    est.step(500, 0, 1)
    est.reset()
    assert est.step(123, 0, 0) == 0
    assert est.step(-77, 0, 1) == -77 << PSI_FINE_BITS


def test_command_ramp_lands_exactly_in_n_ticks():
    ramp = CommandRamp(10)
    ramp.command(37 << PSI_FINE_BITS)
    values = [ramp.step() for _ in range(12)]
    assert values[9] == values[10] == values[11] == 37 << PSI_FINE_BITS
    steps = [b - a for a, b in zip([0] + values[:9], values[:10])]
    # equal steps; the last absorbs the slope's rounding, under n/2 + 1 fine counts (here
    # 949 against 947: 2 of 256 fine counts per INS count)
    assert max(steps) - min(steps) <= 10 // 2 + 1
    ramp.command(-5)
    assert ramp.step() < 37 << PSI_FINE_BITS


def test_steps_are_pure_and_allocation_free():
    est, ramp = HeadingEstimator(DT), CommandRamp(10)
    for f in (HeadingEstimator.step, CommandRamp.step, CommandRamp.command):
        assert_step_source_is_pure(f)
    box = [0]

    def tick():
        k = box[0]
        box[0] = k + 1
        if k % 10 == 0:
            ramp.command((k % 200 - 100) << PSI_FINE_BITS)
        est.step(k % 300, 40, 1 if k % 10 == 0 else 0)
        ramp.step()

    assert_no_allocation(tick, n=10_000)


def test_command_lag_is_a_first_order_lag():
    # step of 10000 counts: after tau (50 ticks) 1 - 1/e of it (within the per-tick rounding
    # of k: 1 count of 65536), settles exactly; tau = 0 passes through
    lag = CommandLag(0.05, DT)
    out = [lag.step(10000) for _ in range(600)]
    assert abs(out[49] - 10000 * (1 - math.exp(-1))) < 15
    assert out[-1] == 10000
    assert CommandLag(0.0, DT).step(1234) == 1234
    assert_step_source_is_pure(CommandLag.step)
    assert_no_allocation(lambda: lag.step(-321), n=10_000)
