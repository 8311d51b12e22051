"""The supported touchdown-heading envelope of the roll-out (issue 9, item 4), in process.

The thesis flies no touchdown heading error (chapter 5: "the other not mentioned variables are
set to zero"); its one statement about the heading demand is section 4.2's: Psi_i must not
reach amplitudes above 1 deg *combined with* frequencies above 3 rad/s, or the rate-limited
actuators saturate. We slew the heading reference at 1 deg/s from the measured heading
(``GP_PSI_SLEW``) because the model-inversion heading controllers are improper: each asks K
times the reference's rate (the rudder's -12.74 reaches its 25 deg command limit at 2 deg/s).
The lateral drift while the reference slews grows as V psi0^2 / (2 slew) plus the loop's lag,
so the desired corridor holds only for small touchdown headings.

Measured (rollout_normal, gust included, in process = two processes bit for bit): nose wheel
2.32 m at psi0 = +-1.5 deg, 3.51 / 3.60 m at -2 / +2 deg, 4.84 / 5.07 m at -2.5 / +2.5 deg,
6.31 m at -3 deg. Faster slews do not rescue -3 deg: 2 deg/s 4.80 m (rudder 23.6 of 25 deg),
3 deg/s 3.98 m with the rudder and steering saturated (25 deg, 6 deg), 5 deg/s departs (49 deg of
heading, 18 m); a 2 deg heading-demand limit changes 4.80 to 4.58 m. Supported envelope:
|psi0| <= 1.5 deg in the desired corridor, 3 deg in the adequate one.
"""

from __future__ import annotations

import concurrent.futures

import pytest

from tests.tools.rollout.flights import fly
from tools.rollout.summary import ADEQUATE_M, DESIRED_M

HEADINGS = (1.5, -1.5, -3.0)


def _fly(psi0):
    return fly("rollout_normal", **{"vehicle.psi0_deg": psi0})


@pytest.fixture(scope="module")
def runs():
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        return dict(zip(HEADINGS, pool.map(_fly, HEADINGS)))


@pytest.mark.slow
@pytest.mark.parametrize("psi0", [1.5, -1.5])
def test_touchdown_heading_within_the_envelope_keeps_the_desired_corridor(runs, psi0):
    s = runs[psi0]
    # measured 2.32 m at +-1.5 deg with the 1 deg/s reference slew; the corridor is 10 ft (3.05 m)
    assert s["max_nose_wheel_deviation_m"] < DESIRED_M
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    assert s["failures_declared"] == 0 and s["fsw_degraded_ticks"] == 0


@pytest.mark.slow
def test_three_degrees_is_outside_the_desired_envelope_but_adequate(runs):
    # the edge of the claim, stated as measured (6.31 m): if the law is improved so that 3 deg
    # holds the desired corridor, this fails and the README's envelope must be widened
    s = runs[-3.0]
    assert DESIRED_M < s["max_nose_wheel_deviation_m"] < ADEQUATE_M
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
