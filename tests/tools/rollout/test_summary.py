"""The roll-out figures of merit (``tools.rollout.summary``) and the scenario criteria built on them.

Synthetic truth logs with one thing wrong each: the summary must see it. And the scenario files
must ask for what the README claims of every chapter-5 case (desired corridor, no lock by either
count, CG excursion, heading and stop distance in ranges).
"""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim.rollout import io as rollout_io
from tools import scenario as scenarios
from tools.rollout.summary import DESIRED_M, LOCK_SLIP, STEER_FAILED_EVENT, metrics

DT = 1e-3
BRAKE_ON_S = 2.0  # chapter 5


def _log(n: int = 8000, **cols) -> dict[str, np.ndarray]:
    """A roll-out truth log of ``n`` ticks: 50 -> 10 m/s along the centre line, both main
    wheels rolling at slip 0.08, every fsw axis active; ``cols`` replaces columns."""
    t = np.arange(n) * DT
    ts = {c: np.zeros(n) for c in rollout_io.COLUMNS}
    ts.update(t_s=t, v_mps=np.linspace(50.0, 10.0, n), x_m=np.cumsum(np.linspace(50.0, 10.0, n)) * DT,
              slip_left=np.full(n, 0.08), slip_right=np.full(n, 0.08), fsw_axes=np.full(n, 7.0),
              fsw_mode=np.ones(n))
    ts.update(cols)
    return ts


SETTINGS = {"control.brake_on_s": BRAKE_ON_S, "run.v_stop_mps": 1.0}


def test_a_wheel_that_never_spins_up_is_a_lock():
    # the left wheel slides (slip 1) the whole run: from brake-on the brakes hold a wheel that
    # does not turn. Before the window opened per wheel at brake-on it opened only once BOTH
    # wheels had spun up, so this run reported 0 lock events and max_slip_ratio None.
    ts = _log()
    ts["slip_left"] = np.ones(len(ts["t_s"]))
    m = metrics(ts, SETTINGS)
    assert m["wheel_lock_events"] == 1
    assert m["max_slip_ratio"] == 1.0


def test_lock_window_opens_at_brake_on_not_before():
    # slip 1 before brake-on (the touchdown spin-up) is not the antiskid's; one lock episode of
    # the right wheel after it is, and so is a second one
    ts = _log()
    t = ts["t_s"]
    ts["slip_left"] = np.where(t < BRAKE_ON_S - 0.1, 1.0, 0.08)
    ts["slip_right"] = np.where(((t > 3.0) & (t < 3.2)) | ((t > 5.0) & (t < 5.1)), LOCK_SLIP + 0.01, 0.08)
    m = metrics(ts, SETTINGS)
    assert m["wheel_lock_events"] == 2
    assert m["max_slip_ratio"] == pytest.approx(LOCK_SLIP + 0.01)
    ts["slip_right"] = np.full(len(t), 0.08)
    assert metrics(ts, SETTINGS)["wheel_lock_events"] == 0
    assert metrics(ts, SETTINGS)["max_slip_ratio"] == pytest.approx(0.08)


def test_plant_lock_count_reaches_the_summary():
    ts = _log(plant_wheel_locks=np.concatenate([np.zeros(4000), np.ones(4000)]))
    assert metrics(ts, SETTINGS)["plant_wheel_lock_events"] == 1


def _stats(events, failed):
    return {"app": {"events": [{"tick": k, "text": s} for k, s in events],
                    "axes": {"steering": {"enabled": True, "failed": failed, "active": not failed}}}}


def test_steering_failure_is_the_monitor_event_not_any_axis_drop():
    # INS lost at 5 s: every axis drops out of STEER_CMD. That is an axis drop (what
    # steer_axis_lost_at_s sees) but no steering failure: the criterion of rollout_no_steering
    # must not be met by it.
    ts = _log()
    ins_lost = (ts["t_s"] >= 5.0) & (ts["t_s"] < 5.5)
    ts["fsw_axes"] = np.where(ins_lost, 0.0, 7.0)
    ins = _stats([(0, "ACTIVE: all inputs and axes"), (5000, "DEGRADED: INS lost: ...")], False)
    m = metrics(ts, SETTINGS, ins)
    assert m["steer_axis_lost_at_s"] == pytest.approx(5.0)
    assert m["steer_failure_detected_at_s"] is None
    # the monitor's event, latched to the end: its tick is the detection time
    failed = _stats([(0, "ACTIVE"), (3869, STEER_FAILED_EVENT + ": measured angle ..."),
                     (3869, "DEGRADED: steering failed")], True)
    assert metrics(ts, SETTINGS, failed)["steer_failure_detected_at_s"] == pytest.approx(3.869)
    # an event whose latch was later cleared (the parameter-change bug) does not count
    cleared = _stats([(0, "ACTIVE"), (3869, STEER_FAILED_EVENT)], False)
    assert metrics(ts, SETTINGS, cleared)["steer_failure_detected_at_s"] is None
    assert metrics(ts, SETTINGS)["steer_failure_detected_at_s"] is None  # no stats given


def test_corridor_flags():
    ts = _log(nose_y_m=np.full(8000, DESIRED_M + 0.01))
    m = metrics(ts, SETTINGS)
    assert not m["within_desired"] and m["within_adequate"]


#: the README's seed 001 table (rollout_robust has its own test: tests/tools/rollout/test_robust.py)
ROLLOUT = [n for n in scenarios.available() if scenarios.load(n).app == "rollout" and n != "rollout_robust"]


@pytest.mark.parametrize("name", ROLLOUT)
def test_every_rollout_scenario_asks_for_what_the_readme_claims(name):
    # README, seed 001 table: every case "pass (desired)", wheel locks 0 / 0 (summary / plant);
    # the issue: CG excursion, heading and stop distance checked in ranges
    c = scenarios.load(name).criteria
    assert c["within_desired"] is True and c["stopped"] is True
    assert c["wheel_lock_events"] == [0, 0] and c["plant_wheel_lock_events"] == [0, 0]
    for key in ("max_cg_deviation_m", "final_heading_deg", "stop_distance_m"):
        lo, hi = c[key]
        assert lo < hi, key
    assert c["max_cg_deviation_m"][1] < DESIRED_M  # a CG range that means something
    lo, hi = c["stop_distance_m"]
    assert hi / lo < 1.11  # +- 5 %


def test_steering_failure_window_is_tight():
    c = scenarios.load("rollout_no_steering").criteria
    lo, hi = c["steer_failure_detected_at_s"]
    assert hi - lo <= 0.2 + 1e-9 and lo > 1.0 + 0.3  # fails at 1 s, 0.3 s persistence


def test_a_stop_logged_as_exactly_the_stop_speed_is_a_stop():
    # found by the dispersion campaign (run 469a8f76f5e07816 of campaigns/rollout_dispersions.toml):
    # the plant ended the run below 1 m/s, its last row's speed (a true 0.999996 or so) printed
    # with 5 decimals as 1.00000, and the summary said "not stopped". A speed logged 1.00001 is
    # above the stop speed whatever the rounding: not a stop.
    n = 8000
    v = np.linspace(50.0, 1.0, n)
    m = metrics(_log(n, v_mps=v), SETTINGS)
    assert m["stopped"] and m["stop_time_s"] == pytest.approx((n - 1) * DT)
    assert not metrics(_log(n, v_mps=np.linspace(50.0, 1.00001, n)), SETTINGS)["stopped"]
