"""Review of issue 12 (b): a stale INS in the middle of a manoeuvre.

The README: a late or silent INS sample is stale "(INS: slow loop held)". Held means the slow
loop's last body-rate commands stay in the fast loop's w_cmd, and the fast loop keeps flying
them with no attitude feedback: in the 90 deg roll of ``mrv_roll90`` (p_c 185 deg/s at 0.7 s),
0.6 s of silence of ``INS_ATT`` (the DCM row: phi cannot be computed) from 0.6 s rolls the
vehicle on at 185 deg/s to phi 129.6 deg, 40 deg past the command, in GUIDE, with no mode
change and no event (the fsw's event log holds only the start's "GUIDE"). Blind, the safe
choice is to stop rotating (rates to zero, as INNER does), not to keep the last rate; and a
stale INS is an event a ground station should see, as FAILSAFE is for the IMU.

Bound: the notes' roll overshoot criterion (section 4 table, Fig 7-10 "clean": <= 3 deg);
the same roll without the fault overshoots 0.09 deg.
"""

from __future__ import annotations

import io

import numpy as np

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries


def test_a_stale_ins_in_a_roll_does_not_keep_rolling():
    sc = scenarios.load("mrv_roll90", {"run.duration_s": "3.0", "fault.sensor_frame": "INS_ATT",
                                       "fault.silence_from_s": "0.6", "fault.silence_for_s": "0.6"})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    # the fault acted and the fsw saw it: the DCM-row sample went stale (fsw_stats samples),
    # with the roll under way (phi 6 deg at 0.6 s, 90 deg commanded)
    assert run.app.stats()["samples"]["INS_ATT"]["stale_episodes"] >= 1
    t, phi = ts["t_s"], ts["phi_deg"]
    assert phi[np.argmin(np.abs(t - 0.6))] < 10.0
    assert np.max(phi) <= 90.0 + 3.0
