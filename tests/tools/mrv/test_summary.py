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
