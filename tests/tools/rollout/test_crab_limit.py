"""The physics limit of a touchdown heading error (tools/rollout/crab_limit.py), in the plant alone.

Numbers from physics, not from the fsw: the desired corridor is MIL-HDBK-1797's 10 ft (3.05 m,
``tools.rollout.summary.DESIRED_M``); a touchdown heading psi0 with the velocity along it (the
plant's ``vehicle.psi0_deg``) drifts at V sin psi0 (2.62 m/s at 3 deg and 50 m/s) while the main
wheels spin up. Each flight here is one member of the full-authority family (truth state, the
plant's actuator travels), 4 s of plant, about 2 s of CPU.
"""

from __future__ import annotations

import math

import pytest

from tools.rollout.crab_limit import KY, Touchdown, bang_bang, fly_feedback, main
from tools.rollout.summary import DESIRED_M

#: the best member of the search at 3 deg (python -m tools.rollout.crab_limit --psi0 3)
BEST = dict(psi_max_deg=8.0, kv=0.1, ky=KY, kp=1.5, kd=0.6)


@pytest.fixture(scope="module")
def three_deg():
    return fly_feedback(Touchdown(psi0_deg=3.0), **BEST)


def test_a_control_exists_that_holds_three_degrees_from_the_centre_line(three_deg):
    # constructive: this member keeps the nose wheel inside 3.05 m from a 3 deg track error at
    # y0 = 0 (measured 2.91 m at 1.64 s), so the corridor is not closed by physics there; the
    # fsw's laws fly 4.46 m (tests/tools/rollout/test_touchdown_heading.py). Its price is the
    # heading: aimed past the centre line to about 11.6 deg, far beyond section 4.2's 1 deg
    # bound on the heading demand (what the document's heading loops are designed for).
    peak, t_peak, psi_peak = three_deg
    assert peak < DESIRED_M
    assert 1.2 < t_peak < 2.2            # the first peak, while the main wheels spin up (~1.4 s)
    assert psi_peak > 3.0 * 3.0          # over 9 deg of heading to get there


def test_an_outward_offset_adds_to_the_excursion_one_for_one(three_deg):
    # the runway is uniform (dry, mu 0.8) and the dynamics do not depend on y: the same control
    # from y0 = +1 m (outward, the side psi0 drifts to) flies the same path 1 m further out,
    # 3.91 m, outside the corridor; the search's best at y0 = +1 m is that same 3.913 m
    peak1, _, _ = fly_feedback(Touchdown(psi0_deg=3.0, y0_m=1.0), **BEST)
    assert peak1 - three_deg[0] == pytest.approx(1.0, abs=0.01)
    assert peak1 > DESIRED_M + 0.8


def test_a_true_crab_does_not_drift():
    # heading 3 deg off a track along the runway (--crab): no lateral velocity to stop; the nose
    # wheel starts 4.19 sin 3 deg = 0.22 m off (Table 1.1 b_N) and that is the peak
    peak, t_peak, _ = fly_feedback(Touchdown(psi0_deg=3.0, crab=True), **BEST)
    assert peak == pytest.approx(4.19 * math.sin(math.radians(3.0)), abs=0.05)


def test_bad_input_is_one_line_and_exit_2(capsys):
    assert main(["--psi0", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "psi0" in err


def test_two_degrees_from_one_metre_outward_is_holdable_by_physics():
    # the search's best at 2 deg from the centre line is 1.66 m (psi_max 10 deg, kv 0.1, kp 1.5,
    # kd 0.6); from 1 m outward that control keeps 2.66 m < 3.05: the seed 001 envelope's
    # 2 deg x +-1 m corners are not closed by physics (the laws fly them outside; README seed 001)
    peak, _, _ = fly_feedback(Touchdown(psi0_deg=2.0, y0_m=1.0), psi_max_deg=10.0, kv=0.1, ky=KY, kp=1.5, kd=0.6)
    assert peak < DESIRED_M


def test_the_open_loop_bang_bang_family_does_worse(three_deg):
    # steering and rudder at the plant's travels toward the centre line to 0.5 s, back to 1.4 s
    # (the best of the two-switch grid tried, 3.70 m): without feedback on the drift the
    # switching cannot meet both the drift and the heading, 0.8 m above the feedback member
    assert bang_bang(Touchdown(psi0_deg=3.0), 0.5, 1.4) > three_deg[0] + 0.5
