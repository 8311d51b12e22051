"""The heading reference's engagement transition (fsw.apps.rollout.heading_reference), integer only.

Oracles: the continuous free response of the critically damped model M(s) = wn^2 / (s + wn)^2
started at rest at d0, ``d0 (1 + wn t) e^(-wn t)`` (physics, not the recurrence under test); the
same semi-implicit Euler recurrence in float for the LSB bound; section 4.2 of the thesis for
the bound on the reference's content above 3 rad/s (at most 1 deg there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import signal

from fsw.apps.rollout.heading import PSI_FINE_LSB_RAD
from fsw.apps.rollout.heading_reference import COEF_BITS, HeadingReferenceModel

DT = 1e-3
PI_FINE = round(math.pi / PSI_FINE_LSB_RAD)


def free_response(d0_counts: int, wn: float, n: int) -> np.ndarray:
    m = HeadingReferenceModel(wn, PI_FINE, DT, -PI_FINE, PI_FINE)
    m.reset(d0_counts)
    return np.array([m.step(0) for _ in range(n)])


def test_free_response_is_the_critically_damped_decay():
    # 3 deg at wn = 2 rad/s: the integer model against d0 (1 + wn t) e^(-wn t); the Euler step's
    # error is O(wn dt) of the step (measured 0.063 % of d0), bounded at 0.3 %
    d0 = round(math.radians(3.0) / PSI_FINE_LSB_RAD)
    x = free_response(d0, 2.0, 5000)
    t = np.arange(1, 5001) * DT
    exact = d0 * (1 + 2.0 * t) * np.exp(-2.0 * t)
    assert np.max(np.abs(x - exact)) <= 3e-3 * d0
    assert np.all(np.diff(x) <= 0) and x[-1] >= 0        # critically damped: no overshoot


def test_the_rate_starts_at_zero_and_never_steps():
    # the improper controllers' derivative action must see no rate step: the first tick's move is
    # the model's acceleration wn^2 |d0| dt^2 (2 rad/s, 3 deg: 0.2 count), and the rate changes
    # by at most wn^2 |d0| dt^2 + 1 count (rounding of the output) per tick
    d0 = round(math.radians(3.0) / PSI_FINE_LSB_RAD)
    x = np.concatenate([[d0], free_response(d0, 2.0, 3000)])
    rate = np.diff(x)
    step = 4.0 * d0 * DT * DT
    assert abs(rate[0]) <= step + 1
    assert np.max(np.abs(np.diff(rate))) <= step + 2


def test_content_above_3_rad_s_is_within_section_4_2():
    # section 4.2: the heading demand must not combine more than 1 deg with frequencies above
    # 3 rad/s. The reference's change at engagement (from the measured heading back to the
    # command: -d0 plus the transition) through a 2nd-order Butterworth high-pass at 3 rad/s
    # peaks at 0.32 deg for 3 deg (a step would put all 3 deg there); asserted <= 1 deg
    d0 = round(math.radians(3.0) / PSI_FINE_LSB_RAD)
    x = free_response(d0, 2.0, 20000)
    change = np.degrees((x - d0) * PSI_FINE_LSB_RAD)
    t = np.arange(len(x)) * DT
    b, a = signal.butter(2, 3.0, "high", analog=True)
    _, hf, _ = signal.lsim((b, a), change, t)
    peak = np.max(np.abs(hf))
    assert 0.25 < peak <= 1.0


@settings(max_examples=40, deadline=None)
@given(d0=st.integers(-PI_FINE // 8, PI_FINE // 8), wn=st.floats(0.5, 10.0), r=st.integers(-20000, 20000))
def test_within_one_count_of_the_float_recurrence(d0, wn, r):
    # the same semi-implicit Euler recurrence unquantized in its state, with the integer model's
    # own coefficients: the output rounds to the count and the state carries 20 fraction bits, so
    # the two stay within 1 count (a test of the scaling and the rounding). The coefficients'
    # own quantisation is a design error, bounded below: with the exact (wn dt)^2 a 193,792-count
    # transition at wn 1 rad/s ends 1.004 counts away (hypothesis found it under 6.100's draws)
    m = HeadingReferenceModel(wn, PI_FINE, DT, -PI_FINE, PI_FINE)
    m.reset(d0)
    k1, k2 = m.k1 / 2.0 ** COEF_BITS, m.k2 / 2.0 ** COEF_BITS
    # the module docstring: relative error of k1 at most 7e-4 at 0.1 rad/s, 2e-6 at 2 rad/s (k1 ~ w^2)
    w = wn * DT
    assert abs(k1 - w * w) <= 0.5 / 2.0 ** COEF_BITS and abs(k2 - 2.0 * w) <= 0.5 / 2.0 ** COEF_BITS
    x, v = float(d0), 0.0
    for _ in range(1500):
        v += k1 * (r - x) - k2 * v
        x += v
        assert abs(m.step(r) - x) <= 1.0


def test_settles_on_the_command_to_the_count():
    # DC gain 1: from rest at 0 to a command of 1 deg (45 of the model's 1/wn), the output ends
    # within one count of it and stays
    m = HeadingReferenceModel(2.0, PI_FINE, DT, -PI_FINE, PI_FINE)
    r = round(math.radians(1.0) / PSI_FINE_LSB_RAD)
    out = [m.step(r) for _ in range(20000)]
    assert max(abs(y - r) for y in out[-5000:]) <= 1


def test_rate_and_travel_are_clamped_on_store():
    m = HeadingReferenceModel(2.0, 1000.0, DT, -5000, 5000)   # 1 count per tick at most
    for _ in range(20):
        y = m.step(100000)
    assert m.rate_limit_count > 0 and m.v <= 1 << 20
    for _ in range(20000):
        y = m.step(100000)
    assert y == 5000


@pytest.mark.parametrize("wn", [0.0, -1.0, 1000.0])
def test_bad_natural_frequency_is_refused(wn):
    with pytest.raises(ValueError):
        HeadingReferenceModel(wn, PI_FINE, DT, -PI_FINE, PI_FINE)
