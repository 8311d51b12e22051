"""Review of issue 12 (b): the step figures of the full entry's programme (manoeuvre kind 3,
rolls then sideslips). The last roll step (back to 0 deg) is a step of its own, 15 s long in
``mrv_nominal``; its window must end where the sideslips begin, or the sideslip commands are
read as roll-to-sideslip coupling and the wn of the whole rest of the flight enters its model
rise time."""

from __future__ import annotations

import numpy as np
import pytest

from fsw.apps.mrv.modes import GUIDE
from tests.tools.mrv.test_summary import _model, _truth
from tools.mrv import summary


def test_last_roll_step_ends_where_the_sideslips_begin():
    # kind 3 (both), t0 0.5 s, dt 4 s: rolls 90 / -45 / 0 deg at 0.5, 4.5, 8.5 s, sideslips
    # +10 / -15 deg at 12.5, 16.5 s, released at 20.5 s (fsw.apps.mrv.sequence). The fsw
    # recorded wn = 6 rad/s through the rolls and 3 rad/s from 12.5 s (qbar falling). The
    # vehicle follows the ideal critically damped model of each command exactly and without
    # any coupling (eq 3-17, zeta = 1): phi stays 0 in the sideslips, beta 0 in the rolls.
    t = np.arange(0.0, 24.0, 0.01)
    n = int(round(24.0 / 0.05)) + 1
    ts_log = np.arange(n) * 0.05
    phi_c = np.select([ts_log < 0.5, ts_log < 4.5, ts_log < 8.5], [0.0, 90.0, -45.0], 0.0)
    beta_c = np.select([(ts_log >= 12.5) & (ts_log < 16.5), (ts_log >= 16.5) & (ts_log < 20.5)],
                       [10.0, -15.0], 0.0)
    wn_log = np.where(ts_log < 12.5, 6.0, 3.0)
    log = {"period_s": 0.05, "alpha_c_deg": [3.0] * n, "wn_rad_s": wn_log.tolist(),
           "phi_c_deg": phi_c.tolist(), "beta_c_deg": beta_c.tolist(), "dropped": 0}
    i = np.minimum((t / 0.05 + 1e-9).astype(int), n - 1)
    roll = t < 12.5
    phi = _model(t, roll, phi_c[i], 6.0)
    beta = _model(t, ~roll, beta_c[i], 3.0)
    settings = {"manoeuvre.kind": 3, "manoeuvre.t0_s": 0.5, "manoeuvre.dt_s": 4.0,
                "run.duration_s": 24.0}
    m = summary.metrics(_truth(t, phi, beta, np.full(t.size, GUIDE)), settings,
                        {"app": {"command_log": log}})
    last = m["roll_steps"][2]
    assert last["to_deg"] == 0.0
    # no coupling was flown: the beta excursion within any roll step is zero (on the code
    # reviewed it is the +10 / -15 deg sideslip commands themselves: 15 deg; mrv_nominal's
    # summary reads roll_cross_max_deg 13.76 deg for the same reason)
    assert last["cross_excursion_deg"] == pytest.approx(0.0, abs=0.01)
    assert m["roll_cross_max_deg"] == pytest.approx(0.0, abs=0.01)
    # the step's model rise time takes the wn recorded during the step (3.8897 / 6 s), and
    # the vehicle that follows the model has t90 / model 1 within the 10 ms sample (here
    # 0.63: the mean wn of 8.5-24 s, 3.77 rad/s)
    assert last["t90_model_s"] == pytest.approx(summary.T90_MODEL / 6.0, abs=1e-3)
    assert m["roll_t90_ratio_min"] == pytest.approx(1.0, abs=0.02)
