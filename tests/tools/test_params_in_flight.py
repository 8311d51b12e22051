"""Parameters changed in flight touch only what they change (issue 9, "Parameters changed in flight").

Each app is flown in process through its codecs (tools.inprocess, the lockstep order) and a
parameter is set mid-run through the app's parameter table, as the MAVLink parameter server does
(PARAM_SET -> ``ParamTable.set``). Checked for each kind of parameter: the mode never passes
through a safe state, latched failures and health counters are kept, the telemetry rate changes,
the changed gain or threshold acts on the flown outputs, a value set to what it already was
changes nothing (bit for bit), and design or start-up parameters are refused in flight with
their reason.
"""

from __future__ import annotations

import pytest

from tools import scenario
from tools.inprocess import InProcessRun


def _fly(name: str, overrides: dict, ticks: int, change_at: int | None = None, change: dict | None = None,
         watch=lambda app: None):
    """Fly ``ticks`` ticks; set ``change`` between ticks ``change_at - 1`` and ``change_at``.
    Returns the run and, per tick, (mode, watch(app))."""
    run = InProcessRun(scenario.load(name, overrides))
    trace = []
    for k in range(ticks):
        if k == change_at:
            for pid, value in change.items():
                assert run.app.params.set(pid, value) is None
        run.run(max_ticks=k + 1)
        trace.append((run.app.mode, watch(run.app)))
    return run, trace


# -- seed 000 -------------------------------------------------------------------------------------

RV = ("rv_roll_const_q", {"run.duration_s": "3"})


def test_rv_roll_threshold_change_keeps_mode_and_acts():
    from fsw.apps.rv_roll.app import ACTIVE
    watch = lambda app: (app.p_raw, app.u)  # noqa: E731
    base, t0 = _fly(*RV, ticks=2500, watch=watch)
    run, t1 = _fly(*RV, ticks=2500, change_at=1000, change={"CTRL_PD": 27.0}, watch=watch)
    app = run.app
    # before the change both runs are the same tick for tick
    assert t0[:1000] == t1[:1000]
    # the mode never left ACTIVE (the rebuild used to drop it to FAILSAFE for a tick)
    assert all(mode == ACTIVE for mode, _ in t1[500:])
    assert app.mode_changes == base.app.mode_changes
    assert not any("FAILSAFE" in text for _, text in app.events)
    assert app.rate_in.stale_ticks == base.app.rate_in.stale_ticks
    # the law flies the new threshold: pd = 27 rad/s is 3456 LSB of 1/128 rad/s; the CW pair now
    # comes on (u: 0 -> -1) where the measured rate first reaches 27 rad/s, not 25
    assert app.law.pd == 27 * 128

    def on_levels(trace):
        return [p for (_, (_, u0)), (_, (p, u1)) in zip(trace, trace[1:]) if u0 == 0 and u1 == -1]
    assert on_levels(t0[1000:]) and all(25 * 128 <= p < 25 * 128 + 64 for p in on_levels(t0[1000:]))
    assert on_levels(t1[1000:]) and all(27 * 128 <= p < 27 * 128 + 64 for p in on_levels(t1[1000:]))


def test_rv_roll_same_value_changes_nothing():
    watch = lambda app: (app.p_raw, app.u, app.law.state)  # noqa: E731
    _, t0 = _fly(*RV, ticks=1500, watch=watch)
    _, t1 = _fly(*RV, ticks=1500, change_at=700, change={"CTRL_PD": 25.0, "CTRL_TSD": 0.0}, watch=watch)
    assert t0 == t1


def test_rv_roll_telemetry_rate_changes():
    run, _ = _fly(*RV, ticks=2000, change_at=1000, change={"TLM_HZ": 100})
    tlm = next(g for g in run.app.executive.groups if g.name == "telemetry")
    # 50 Hz for the first second (ticks 0, 20, ..., 980: 50 runs), 100 Hz after (1000, ..., 1990: 100)
    assert tlm.divisor == 10
    assert tlm.runs == 50 + 100


def test_rv_roll_deadline_change_keeps_counters():
    run, trace = _fly(*RV, ticks=1500, change_at=800, change={"HLTH_RATE_TMO": 0.02})
    assert run.app.rate_in.deadline_ticks == 20
    assert run.app.rate_in.corrupt_frames == 0 and run.app.mode_changes == 1  # INIT -> ACTIVE once


# -- seed 001 -------------------------------------------------------------------------------------

STEER_FAIL = ("rollout_no_steering", {"run.duration_s": "7"})


def test_rollout_change_keeps_latched_steering_failure_and_mode():
    from fsw.apps.rollout.app import SAFE
    watch = lambda app: (app.steer_mon.failed, app.chain.xv_left, app.chain.t_left)  # noqa: E731
    base, t0 = _fly(*STEER_FAIL, ticks=6000, watch=watch)
    assert t0[5000][1][0] == 1            # the castoring failure at 1 s is latched by 5 s (4.55 s)
    run, t1 = _fly(*STEER_FAIL, ticks=6000, change_at=5000,
                   change={"AS_KP": 120.0, "HLTH_FAST_TMO": 0.004, "STR_FAIL_TOL": 0.02}, watch=watch)
    app = run.app
    assert t0[:5000] == t1[:5000]
    assert all(failed == 1 for _, (failed, _, _) in t1[5000:])     # latch kept (used to clear)
    assert [m for m, _ in t1[5000:]] == [m for m, _ in t0[5000:]]   # same modes: no SAFE pulse
    assert SAFE not in [m for m, _ in t1[4900:]]
    assert app.mode_changes == base.app.mode_changes
    assert app.touchdown.tick_td == base.app.touchdown.tick_td >= 0
    for name, mon in app.monitors.items():  # health counters kept, not zeroed
        assert mon.stale_ticks == base.app.monitors[name].stale_ticks, name
    # the doubled proportional gain acts on the brake torque demands
    assert app.chain.antiskid.kp == 2 * base.app.chain.antiskid.kp
    assert [t for _, (_, _, t) in t1[5000:]] != [t for _, (_, _, t) in t0[5000:]]
    assert app.mon_wheels.deadline_ticks == 4


def test_rollout_same_value_changes_nothing():
    watch = lambda app: (app.chain.xv_left, app.chain.xv_right, app.chain.delta_s, app.chain.delta_r)  # noqa: E731
    sc = ("rollout_normal", {"run.duration_s": "3"})
    _, t0 = _fly(*sc, ticks=2600, watch=watch)
    _, t1 = _fly(*sc, ticks=2600, change_at=2100, change={"AS_KI": 1500.0, "GP_CMD_TAU": 0.05}, watch=watch)
    assert t0 == t1


def test_rollout_telemetry_rate_changes():
    run, _ = _fly("rollout_normal", {"run.duration_s": "2"}, ticks=2000, change_at=1000, change={"TLM_HZ": 50})
    tlm = next(g for g in run.app.executive.groups if g.name == "telemetry")
    assert tlm.divisor == 20 and tlm.runs == 20 + 50   # 20 Hz for 1 s, then 50 Hz


@pytest.mark.parametrize("pid, value", [("HDG_ROLLOFF", 20.0), ("STR_LIM", 0.1), ("DIFF_LIM", 3000.0)])
def test_rollout_design_parameters_are_refused_in_flight(pid, value):
    run = InProcessRun(scenario.load("rollout_normal", {"run.duration_s": "1"}))
    run.run(max_ticks=10)
    before = run.app.params.get(pid)
    reason = run.app.params.set(pid, value)
    assert reason and "cannot change in flight" in reason and "coefficient tables" in reason
    assert run.app.params.get(pid) == before and not run.app.params.pending


def test_design_parameter_before_the_run_gets_its_own_tables():
    """Set before the run (hil run --set), a design parameter flies tables designed for it."""
    run = InProcessRun(scenario.load("rollout_normal", {"run.duration_s": "1",
                                                        "control.heading_rolloff_hz": "20"}))
    assert run.app.tables.DESIGN["HDG_ROLLOFF"] == 20.0
    from fsw.main import load_coefficients
    assert run.app.tables.HEADING_RUDDER != load_coefficients("rollout").HEADING_RUDDER


def test_rollout_nose_tolerance_change_keeps_the_learned_rolling_radius():
    """The speed reference's conversion learned before brake-on survives a change of the
    nose-wheel tolerance (review finding: it was reset to nominal and never relearned)."""
    sc = ("rollout_normal", {"run.duration_s": "4", "plant.wheel_radius_scale": "0.95"})
    run, _ = _fly(*sc, ticks=3000, change_at=2500, change={"AS_NOSE_TOL": 0.11})
    ref = run.app.speed_ref
    assert ref.learn_ticks > 0 and ref.k_vx != ref.k_vx_nom      # learned, and kept
    assert run.app.params.get("AS_NOSE_TOL") == 0.11
