"""The heading loop of three axes at once, and the low-mu loss of directional control it caused.

Sections 3.2-3.4 design each heading controller alone, as the model inversion
``C_i = G_des / G_i`` with ``G_des = 3.6 (s + 2.5) / s^2`` (wn 3 rad/s, zeta 0.6): each axis'
loop crosses at 4.1 rad/s. Chapter 5 flies the three together: summed, the loop is ``3 G_des``
and crosses at 10.3 rad/s, far above the 3 rad/s beyond which section 4.2 finds the actuators'
rate limits saturating (Figures 4.18-4.19, the sawtooth of the steering at 13 deg/s). The flight
law now gives each active axis the share 1/n of the heading error
(``fsw.apps.rollout.heading.SHARE_Q16``), so the summed loop is ``G_des`` again.

The flights: rows of ``campaigns/rollout_dispersions.toml`` (its earlier revision, before the
brake and tyre parameters were dispersed: the row ids below are those of the committed 1000-run
report of that revision) that lost directional control with the summed loop. 78be6ab0e745a52d
(mu 0.625, 54.0 m/s, 0.87 deg at touchdown, no gust to speak of): 9.32 m of nose-wheel excursion
and a 29.6 deg heading swing before, a three-axis saturated oscillation at 0.65 Hz from the
touchdown transition on (steering at its 13 deg/s sawtooth, rudder +-25 deg, differential
torque 0 <-> 3800 N m), growing into the swing; the same row with its settings rounded to 2
decimals stayed inside (1.33 m) but carried the same oscillation for 10 s: the oscillation was
near neutral, so a hair decided. b1190ac825b7b3db (mu 0.603, 52.5 m/s, -2.34 deg) swung to 12.3 m.
With the share: 1.22 m and 2.58 deg; 3.58 m and 3.15 deg (a drift of a 2.3 deg touchdown at low
friction, outside the corridor, no swing: ``tools/rollout/crab_limit.py`` puts the physics limit
of 3 deg at 2.91 m on the chapter-5 runway).
"""

from __future__ import annotations

import concurrent.futures
import math

import numpy as np
import pytest

from fsw.apps.rollout.heading import SHARE_BITS, SHARE_Q16
from tests.fsw.apps.rollout.test_laws import T, _loop_zoh
from tests.tools.rollout.flights import fly
from tools.rollout.summary import DESIRED_M

#: the rows' settings exactly as the campaign drew them (a 2-decimal rounding changes the outcome)
ROW_78BE = {"gust.t0_s": 3.23384703221, "gust.ude_mps": -0.0742729528283, "runway.mu_dry": 0.624803144474,
            "vehicle.psi0_deg": 0.872157975247, "vehicle.v0_mps": 54.0475617151, "vehicle.y0_m": -0.0344933523359}
ROW_B119 = {"gust.t0_s": 6.02400539693, "gust.ude_mps": 5.96754242558, "runway.mu_dry": 0.602678581405,
            "vehicle.psi0_deg": -2.33681309112, "vehicle.v0_mps": 52.5088981333, "vehicle.y0_m": 0.630197090501}


def _crossings(share: float):
    """(crossover rad/s, phase margin deg) of the summed three-axis loop on the printed plants."""
    freq = np.logspace(-0.3, 1.6, 6000)
    z = np.exp(1j * freq * T)
    h = share * sum(_loop_zoh(axis, 200.0)(z) for axis in ("steering", "brake", "rudder"))
    i = np.where(np.diff(np.sign(np.abs(h) - 1)))[0][-1]
    return freq[i], 180.0 + math.degrees(np.angle(h[i]))


def test_summed_loop_with_the_share_is_the_designed_loop():
    # with each axis on 1/3 of the error the three axes cross where one alone does (4.1 rad/s,
    # tests/fsw/apps/rollout/test_laws.py) with at least chapter 3's 45 deg; without the share
    # they cross at 10.3 rad/s, beyond section 4.2's 3 rad/s rate-saturation bound
    wc, pm = _crossings(SHARE_Q16[3] / (1 << SHARE_BITS))
    assert 3.5 < wc < 4.6 and pm > 45.0
    wc1, _ = _crossings(1.0)
    assert wc1 > 3 * 3.0
    # two axes left after a failure, one alone: the same G_des
    assert SHARE_Q16[2] * 2 == SHARE_Q16[1] == 1 << SHARE_BITS
    assert abs(SHARE_Q16[3] * 3 - (1 << SHARE_BITS)) <= 2


@pytest.fixture(scope="module")
def rows():
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        a, b = pool.map(_fly, (ROW_78BE, ROW_B119))
    return a, b


def _fly(row):
    return fly("rollout_normal", **row)


def test_low_mu_row_stays_in_the_corridor_without_a_swing(rows):
    # before the share: 9.32 m, heading swing to 29.6 deg (the campaign's report); now 1.22 m
    s = rows[0]
    assert s["max_nose_wheel_deviation_m"] < DESIRED_M
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    # the heading is aimed past the centre line by at most the track demand's 1 deg plus the
    # loops' overshoot: no swing
    assert abs(s["max_heading_deg"]) < ROW_78BE["vehicle.psi0_deg"] + 2.5


def test_low_mu_drift_row_keeps_its_heading(rows):
    # before: 12.25 m of nose-wheel excursion; now a drift of 3.58 m with the heading within
    # 1 deg of the touchdown heading, no lock (outside the corridor: the row's physics, README)
    s = rows[1]
    assert s["max_nose_wheel_deviation_m"] < 4.5
    assert abs(s["max_heading_deg"]) < abs(ROW_B119["vehicle.psi0_deg"]) + 1.5
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
