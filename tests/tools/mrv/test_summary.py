"""The seed 003 summary's alpha tracking (``tools.mrv.summary``): alpha against the ideal
second-order model of the commands the fsw recorded (``fsw_stats.json`` ``app.command_log``),
over the GUIDE window."""

from __future__ import annotations

import numpy as np
import pytest

from fsw.apps.mrv.modes import GUIDE, INNER
from tools.mrv import summary
from tools.mrv.sim import ideal_model


def _log(t_end=6.0, period=0.05, wn=4.0):
    n = int(round(t_end / period)) + 1
    cmd = np.where(np.arange(n) * period >= 2.0, 5.0, 2.0)      # alpha_c 2 -> 5 deg at 2 s
    return {"period_s": period, "alpha_c_deg": cmd.tolist(), "wn_rad_s": [wn] * n,
            "phi_c_deg": [0.0] * n, "beta_c_deg": [0.0] * n, "dropped": 0}


def test_alpha_track_against_the_recorded_commands():
    t = np.arange(0.0, 6.0, 0.01)
    mode = np.where(t >= 1.0, GUIDE, INNER)
    log = _log()
    k = t >= 1.0
    # the vehicle follows the ideal model exactly from the GUIDE start (zeta = 1, eq 3-17)
    exact = np.full(t.size, 2.0)
    cmd = np.asarray(log["alpha_c_deg"])[(t[k] / 0.05 + 1e-9).astype(int)]
    exact[k] = ideal_model(t[k], cmd[:, None], np.full(k.sum(), 4.0), np.array([2.0]))[:, 0]
    rms, mx = summary._alpha_track(t, exact, mode, log, 1.0)
    assert rms == pytest.approx(0.0, abs=1e-4) and mx == pytest.approx(0.0, abs=1e-4)
    # a 0.2 deg lag-free bias after the step shows as 0.2 deg max, rms over the window
    biased = exact + np.where(t >= 3.0, 0.2, 0.0)
    rms, mx = summary._alpha_track(t, biased, mode, log, 1.0)
    assert mx == pytest.approx(0.2, abs=1e-4)
    assert rms == pytest.approx(0.2 * np.sqrt(np.mean(t[k] >= 3.0)), abs=1e-3)
    # no record (a fsw that did not report) or no GUIDE: no figure, not a clean zero
    assert summary._alpha_track(t, exact, mode, None, 1.0) == (None, None)
    assert summary._alpha_track(t, exact, np.full(t.size, INNER), log, 1.0) == (None, None)


def _truth(t, phi, beta, mode):
    """A truth log (the columns ``metrics`` reads) at level flight, 80 kft, 3400 psf."""
    z = np.zeros(t.size)
    return {"t_s": t, "h_ft": z + 80_000.0, "alpha_t_deg": z + 3.0, "qbar_psf": z + 3400.0,
            "phi_deg": phi, "beta_deg": beta, "alpha_deg": z + 3.0, "d_r_deg": z, "d_l_deg": z,
            "d_t_deg": z, "d_b_deg": z, "fsw_sat": z, "fsw_mode": mode}


def _model(t, k, cmd, wn):
    out = np.zeros(t.size)
    out[k] = ideal_model(t[k], cmd[k][:, None], np.full(k.sum(), wn), np.array([0.0]))[:, 0]
    return out


def test_phi_and_beta_track_against_the_recorded_commands_and_wn():
    # the fsw recorded wn = 4 rad/s (the truth qbar of 3400 psf would give 5.53 by (7-1)) and
    # commands that are not the sequence's steps (the roll to 60 deg, a sideslip of +6 deg):
    # a vehicle that follows the ideal model of what the fsw flew tracks with zero error,
    # whatever the scenario's steps and the truth qbar say (eq 3-17, zeta = 1)
    t = np.arange(0.0, 9.0, 0.01)
    n = 181                                    # 9 s of 20 Hz samples
    ts_log = np.arange(n) * 0.05
    phi_c = np.where(ts_log >= 0.5, 60.0, 0.0)
    beta_c = np.where((ts_log >= 0.5) & (ts_log < 4.5), 6.0, 0.0)
    log = {"period_s": 0.05, "alpha_c_deg": [3.0] * n, "wn_rad_s": [4.0] * n,
           "phi_c_deg": phi_c.tolist(), "beta_c_deg": beta_c.tolist(), "dropped": 0}
    i = np.minimum((t / 0.05 + 1e-9).astype(int), n - 1)
    k = t >= 0.5 - 1e-9
    phi = _model(t, k, phi_c[i], 4.0)
    beta = _model(t, k, beta_c[i], 4.0)
    mode = np.full(t.size, GUIDE)
    stats = {"app": {"command_log": log}}
    rolls = {"manoeuvre.kind": 1, "manoeuvre.t0_s": 0.5, "manoeuvre.dt_s": 4.0, "run.duration_s": 9.0}
    m = summary.metrics(_truth(t, phi, np.zeros(t.size), mode), rolls, stats)
    assert m["phi_track_max_deg"] == pytest.approx(0.0, abs=1e-3)
    slips = {**rolls, "manoeuvre.kind": 2}
    m = summary.metrics(_truth(t, np.zeros(t.size), beta, mode), slips, stats)
    assert m["beta_track_rms_deg"] == pytest.approx(0.0, abs=1e-3)
    assert m["beta_steps"][0]["t90_model_s"] == pytest.approx(summary.T90_MODEL / 4.0, abs=1e-3)
    # a 0.5 deg offset of phi after 2 s is 0.5 deg of tracking error
    m = summary.metrics(_truth(t, phi + np.where(t >= 2.0, 0.5, 0.0), np.zeros(t.size), mode), rolls, stats)
    assert m["phi_track_max_deg"] == pytest.approx(0.5, abs=1e-3)
    # the slow roll: phi_c wraps at 180 deg, tracked from the GUIDE start, unwrapped
    ramp = np.minimum(ts_log * 60.0, 360.0)
    wrapped = (ramp + 180.0) % 360.0 - 180.0
    slow = {**log, "phi_c_deg": wrapped.tolist()}
    roll = _model(t, t >= 0.0, ramp[i], 4.0)
    phi_meas = (roll + 180.0) % 360.0 - 180.0
    m = summary.metrics(_truth(t, phi_meas, np.zeros(t.size), mode),
                        {"manoeuvre.kind": 4, "run.duration_s": 9.0}, {"app": {"command_log": slow}})
    assert m["phi_track_max_deg"] == pytest.approx(0.0, abs=1e-3)
    # no record: no figure
    m = summary.metrics(_truth(t, phi, np.zeros(t.size), mode), rolls, {"app": {}})
    assert m["phi_track_max_deg"] is None


def test_first_order_runs_are_judged_against_the_first_order_model():
    # review 12c: control.outer_order = 1 (mrv_first_order) flies x' = wn / (2 zeta) e
    # (fsw.apps.mrv.slow_loop, Figure 7-15 option); a vehicle that follows it exactly, phi =
    # 90 (1 - exp(-wn t / 2)) from the 90 deg step (closed form; the section 7 roll of the
    # sequence, held to the end), tracks with zero error and its t90 is
    # the first order's ln(10) 2 zeta / wn = 1.151 s at wn 4 (not the second order's 3.89 / wn
    # = 0.972 s, which made the ratio 1.18 and the tracking error 5.9 deg)
    t = np.arange(0.0, 9.0, 0.01)
    n = 181
    ts_log = np.arange(n) * 0.05
    log = {"period_s": 0.05, "alpha_c_deg": [3.0] * n, "wn_rad_s": [4.0] * n,
           "phi_c_deg": np.where(ts_log >= 0.5, 90.0, 0.0).tolist(), "beta_c_deg": [0.0] * n,
           "dropped": 0}
    phi = 90.0 * (1.0 - np.exp(-2.0 * np.maximum(t - 0.5, 0.0)))
    first = {"manoeuvre.kind": 1, "manoeuvre.t0_s": 0.5, "manoeuvre.dt_s": 9.0, "run.duration_s": 9.0,
             "control.outer_order": 1}
    m = summary.metrics(_truth(t, phi, np.zeros(t.size), np.full(t.size, GUIDE)), first,
                        {"app": {"command_log": log}})
    assert m["phi_track_max_deg"] == pytest.approx(0.0, abs=1e-3)
    step = m["roll_steps"][0]
    assert step["t90_model_s"] == pytest.approx(np.log(10.0) * 2.0 / 4.0, abs=1e-4)
    assert step["t90_s"] / step["t90_model_s"] == pytest.approx(1.0, abs=0.01)   # 10 ms sampling


def test_a_step_short_of_ninety_percent_is_late_or_unknown_by_its_window():
    # review 12c: beta stalls at 80 % of each step (a vehicle that never reaches 90 %); at wn 4
    # the model's t90 is 3.8897 / 4 = 0.972 s (zeta = 1). With 4 s steps (window 4.1 x the
    # model's t90, past the notes' 1.3) the step is late whatever its t90: the ratio is its
    # lower bound window / model, 4 / 0.972 = 4.11, and fails [0.8, 1.3]; with 1 s steps
    # (1.03 x) nothing is known: both steps left out, counted unknown, the figures None
    # (check_criteria fails a None)
    for dt, ratio, unknown in ((4.0, 4.0 / (summary.T90_MODEL / 4.0), 0), (1.0, None, 2)):
        t = np.arange(0.0, 0.5 + 3 * dt, 0.01)
        n = int(round(t[-1] / 0.05)) + 1
        ts_log = np.arange(n) * 0.05
        beta_c = np.where(ts_log < 0.5, 0.0, np.where(ts_log < 0.5 + dt, 10.0, -15.0))
        log = {"period_s": 0.05, "alpha_c_deg": [3.0] * n, "wn_rad_s": [4.0] * n,
               "phi_c_deg": [0.0] * n, "beta_c_deg": beta_c.tolist(), "dropped": 0}
        second = 8.0 - 0.8 * 23.0 * (1.0 - np.exp(-(t - 0.5 - dt)))    # to 80 % of -15 - 8
        beta = np.where(t < 0.5, 0.0, np.where(t < 0.5 + dt, 8.0, second))
        slips = {"manoeuvre.kind": 2, "manoeuvre.t0_s": 0.5, "manoeuvre.dt_s": dt,
                 "run.duration_s": float(t[-1])}
        m = summary.metrics(_truth(t, np.zeros(t.size), beta, np.full(t.size, GUIDE)), slips,
                            {"app": {"command_log": log}})
        assert [st["t90_s"] for st in m["beta_steps"]] == [None, None]
        assert m["beta_t90_unknown_count"] == unknown
        if ratio is None:
            assert m["beta_t90_ratio_max"] is None and m["beta_t90_ratio_min"] is None
        else:
            assert m["beta_t90_ratio_max"] == pytest.approx(ratio, abs=1e-3)
