"""The supported touchdown-heading envelope of the roll-out (issue 9, item 4; issue 11), in process.

The thesis flies no touchdown heading error (chapter 5: "the other not mentioned variables are
set to zero"); its one statement about the heading demand is section 4.2's: Psi_i must not
reach amplitudes above 1 deg *combined with* frequencies above 3 rad/s, or the rate-limited
actuators saturate. The model-inversion heading controllers are improper: each asks K times the
reference's rate (the rudder's -12.74 reaches its 25 deg command limit at 2 deg/s), so the
reference cannot step from the measured heading to the command. The difference decays through a
critically damped second-order model at 2 rad/s (``GP_PSI_WN``,
``fsw.apps.rollout.heading_reference``; it used to be slewed at 1 deg/s, which drifted by
V psi0^2 / (2 slew) plus the loop's lag).

Measured (rollout_normal, gust included, in process = two processes bit for bit; before, with
the 1 deg/s slew, in brackets): nose wheel 2.04 m at +-1.5 deg (2.32), 2.48 m at +-1.75 deg (2.90),
3.00 / 3.07 m at -2 / +2 deg (3.51 / 3.60), 4.46 / 4.67 m at -3 / +3 deg (6.31 at -3). From 1.75
deg on the rudder and the steering reach their limits (25 deg, the 6 deg travel): what is left is
the airframe's, not the reference's. The track lags the heading (the ground path's 0.68 rad/s
pole: 1.5 s) and with the chapter-5 touchdown (main wheels not turning) the sliding main tyres
carry no side force for 1.4 s: at -3 deg the vehicle is 2.45 m off at 1 s with the heading
already back at +0.3 deg, its track still at -2.7 deg. Supported envelope: |psi0| <= 1.75 deg in
the desired corridor, 3 deg in the adequate one.
"""

from __future__ import annotations

import concurrent.futures

import pytest

from tests.tools.rollout.flights import fly
from tools.rollout.summary import ADEQUATE_M, DESIRED_M

HEADINGS = (1.75, -2.0, 2.0, -3.0)


def _fly(psi0):
    return fly("rollout_normal", **{"vehicle.psi0_deg": psi0})


@pytest.fixture(scope="module")
def runs():
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        return dict(zip(HEADINGS, pool.map(_fly, HEADINGS)))


def _clean(s):
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    assert s["failures_declared"] == 0 and s["fsw_degraded_ticks"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("psi0", [1.75, 2.0, -2.0])
def test_touchdown_heading_within_the_envelope_keeps_the_desired_corridor(runs, psi0):
    # the corridor is 10 ft (3.05 m). Measured with the spin-up track demand and the steering
    # limit at its travel: 2.43 m at +2 deg; the law before flew 3.07 m at +2 deg and 3.00 m at
    # -2 (so the +2 deg case fails on it), 2.48 m at +-1.75
    s = runs[psi0]
    assert s["max_nose_wheel_deviation_m"] < DESIRED_M
    _clean(s)
    # the heading is aimed past the centre line by at most the demand's 1 deg plus the loops'
    # overshoot, not swung (a step of the reference swung it to 28 deg, a prefilter inside the
    # ground-path loop to 10-20 deg, a 6 deg track demand to 38 deg)
    assert abs(s["max_heading_deg"]) <= abs(psi0) + 1.5


@pytest.mark.slow
def test_three_degrees_is_outside_the_desired_envelope_but_adequate(runs):
    # measured 3.60 m at +3 deg (the law before: 4.46 m at -3 deg, 4.67 at +3, which this bound
    # fails; the 1 deg/s slew before that 6.31 m). The physics limit from the centre line is
    # 2.91 m with ~11 deg of heading (tests/tools/rollout/test_crab_limit.py); the laws buy their
    # 1 m above it with a heading swing past the centre line of up to 7.6 deg
    # With the axis share (fsw.apps.rollout.heading: the three axes sum to the designed loop, not
    # three times it) 4.02 m at +-3 deg, 2.43 m at +-2, 2.05 m at 1.75, 1.68 m at 1.5: the softer
    # loop costs 0.4 m at 3 deg and gains 0.3-0.4 m below 2 deg (tests/tools/rollout/test_axis_share.py)
    s = runs[-3.0]
    assert DESIRED_M < s["max_nose_wheel_deviation_m"] < 4.3
    assert abs(s["max_heading_deg"]) < 8.0
    _clean(s)
