"""Seed 000 figures of merit (``tools.rv_roll.summary``) and the scenario criteria built on them.

Runs go through the bench's own in-process loop (``tools.inprocess``: the same app, plant and
codecs as a lockstep run, bit-exact with it) and the summary reads the truth log the bench
writes; the criteria are checked with the bench's own ``check_criteria``.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.rv_roll import analysis as ra
from tools.rv_roll import sim as rs
from tools.rv_roll.summary import metrics
from tools.summary import check_criteria, load_timeseries

IX, RM = 0.225, 0.5  # Table I roll inertia (slug ft^2), nozzle arm (ft)


def fly(name: str, sets: dict | None = None) -> tuple[dict, dict]:
    """(truth log, settings) of scenario ``name`` flown in process."""
    sc = scenarios.load(name, sets)
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    return load_timeseries(buf), sc.all_settings()


@pytest.fixture(scope="module")
def const_q():
    # the analysis scenario: constant q' = 60e3 lb/ft^2, y0 = 0.005 ft, alpha_t = -1 deg
    # (spin-up), 2 rm F0 = 10 lb ft, tau = 0.05 s, analog band 8/13/20/25, p0 = 18.8
    return fly("rv_roll_const_q", {"run.duration_s": "6"})


A60 = ra.aero_roll_torque(ra.normal_force_slope(1.433, 0.852, 60e3), 0.005, 0.01745)  # eq 12: 6.39


def test_in_band_bounds_hold_the_flight_law_and_are_tight(const_q):
    ts, settings = const_q
    m = metrics(ts, settings)
    assert m["in_band"]
    rise = rs.lag_rise(10.0, A60, 0.05, IX)                    # eq 39 integrated: 0.60 rad/s
    fall = ra.overshoot_momentum(10.0, A60, 0.05) / IX         # eq 53 (|F_c| <= F0): 0.17 rad/s
    assert rise == pytest.approx(0.60, abs=0.01) and fall == pytest.approx(0.17, abs=0.01)
    # the bounds allow at least the document's excursions past pd = 25 and pc = 20 ...
    assert m["band_high_bound_rad_s"] >= 25.0 + rise
    assert m["band_low_bound_rad_s"] <= 20.0 - fall
    # ... the run really makes them (the lag rise is there) ...
    assert m["roll_rate_max_rad_s"] > 25.0 + 0.8 * rise
    # ... and they are within 1 rad/s of what the run does (the old margin was 5 rad/s)
    assert m["band_high_bound_rad_s"] - m["roll_rate_max_rad_s"] < 1.0
    assert m["roll_rate_min_rad_s"] - m["band_low_bound_rad_s"] < 1.0


def test_in_band_rejects_what_the_old_margin_let_pass(const_q):
    # p dipping to 4 rad/s, or peaking at 29, was "in band" for an 8-25 band with the old
    # BAND_MARGIN_RAD_S = 5 ([3, 30]); the analytic bounds reject both, and 0.05 rad/s past
    # either bound
    ts, settings = const_q
    m = metrics(ts, settings)
    for k, p in ((3000, 4.0), (4000, 29.0), (4000, m["band_high_bound_rad_s"] + 0.05),
                 (3000, m["band_low_bound_rad_s"] - 0.05)):
        bad = dict(ts)
        bad["p_rad_s"] = ts["p_rad_s"].copy()
        bad["p_rad_s"][k] = p
        assert metrics(bad, settings)["in_band"] is False, p


def test_control_weaker_than_aero_torque_has_no_band():
    # L_u = 2 rm F0 = 5 < A = 6.39 lb ft: lag_rise is infinite, nothing holds p (spins up)
    ts, settings = fly("rv_roll_const_q", {"thruster.F0_lbf": "5", "run.duration_s": "2"})
    m = metrics(ts, settings)
    assert m["in_band"] is False and m["band_high_bound_rad_s"] is None


UNCONTROLLED = ("rv_uncontrolled_spinup", "rv_uncontrolled_reversal", "rv_uncontrolled_lockin")


@pytest.mark.parametrize("name", UNCONTROLLED)
def test_uncontrolled_runs_follow_their_physics(name):
    # no thrust: Ix (p_end - p0) is eq 12's torque integrated plus the lock-in term. The
    # scenario's range comes from rm * eq 23 / Ix (its comment); here the same from the run's
    # own q' (the summary's eq 23 minimum), independently of the summary's momentum share
    ts, settings = fly(name)
    m = metrics(ts, settings)
    sign = np.sign(-settings["vehicle.y0_ft"] * settings["vehicle.alpha_t_rad"])
    dp_eq12 = sign * RM * m["impulse_min_lbf_s"] / IX
    dp = m["roll_rate_final_rad_s"] - settings["vehicle.p0_rad_s"]
    assert dp == pytest.approx(dp_eq12, rel=0.05)
    assert m["lockin_momentum_share"] == pytest.approx((dp - dp_eq12) / abs(dp_eq12), abs=2e-3)
    crit = check_criteria({"completed": True, **m}, scenarios.load(name).criteria)
    failed = {k: c for k, c in crit.items() if not c["ok"]}
    assert not failed
    assert len(crit) >= 5   # more than `completed` and one flag


def test_uncontrolled_criteria_fail_a_wrong_run():
    # the spin-up run with the aero torque halved (y0 halved) must fail its criteria: the
    # roll-rate range of eq 12 catches what `spun_up` alone (p > p0 + 10) would not
    ts, settings = fly("rv_uncontrolled_spinup", {"vehicle.y0_ft": "0.00104"})
    m = metrics(ts, settings)
    assert m["spun_up"]
    crit = check_criteria({"completed": True, **m}, scenarios.load("rv_uncontrolled_spinup").criteria)
    assert not crit["roll_rate_final_rad_s"]["ok"]


SATISFACTORY = ("rv_roll_fig22", "rv_roll_fig23", "rv_roll_fig25", "rv_roll_fig26")


@pytest.mark.parametrize("name", SATISFACTORY)
def test_satisfactory_figures_forbid_wrong_way_firings_and_bound_the_impulse(name):
    c = scenarios.load(name).criteria
    assert c["wrong_way_firings"] == [0, 0] and c["in_band"] is True
    lo, hi = c["impulse_ratio"]
    # README: the impulse lies within a few % of eq 23 (what the band absorbs): +-1.5 %
    assert 0.9 < lo < hi < 1.05 and hi - lo <= 0.03 + 1e-9


def test_fig27_ratio_range_is_the_measured_one():
    lo, hi = scenarios.load("rv_roll_fig27").criteria["impulse_ratio"]
    assert lo <= 15.2 <= hi and hi / lo < 1.11   # measured 15.2, +- 5 % (README)
