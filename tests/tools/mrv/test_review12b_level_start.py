"""Review of issue 12 (b): the trimmed level start of the short CI scenarios.

``mrv_roll90`` / ``mrv_sideslip`` / ``mrv_imu_loss`` start "trimmed at 80 kft, 9,000 ft/s"
(level flight, elevons at trim) in GUIDE. Nothing is commanded before the first step at
0.5 s, so alpha should hold its trim. On the code reviewed the guidance group runs at tick 0
before any INS sample is whole (h reads 0 and the fast group has not yet declared the INS and
AIR fresh), so it skips, and the recorder and the slow loop keep alpha_c = 0 deg with the
schedule floor wn = 3 rad/s for the first guidance period (50 ms): the vehicle is flown
towards alpha = 0 and alpha dips from its 1.857 deg trim to 1.693 deg at ~0.3 s (visible in
``attitude.png`` of any ``hil run mrv_roll90``: the command line starts at 0).

Bound: the guidance's own level-flight alpha_c is 1.834 deg (its first real command, 50 ms
in), 0.023 deg from the plant's trim, towards which alpha moves: measured 0.0149 deg over the
0.45 s flown here (0.0161 up to the first step at 0.5 s, README seed 003). 0.02 deg is that
with a margin of 0.005 deg (a third of it, for a changed integration or table rounding), 8x
below the dip of the fault (0.164 deg).
"""

from __future__ import annotations

import io

import numpy as np

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries


def test_trimmed_level_start_holds_alpha_before_the_first_step():
    sc = scenarios.load("mrv_roll90", {"run.duration_s": "0.45"})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    alpha = load_timeseries(io.StringIO(buf.getvalue()))["alpha_deg"]
    log = run.app.stats()["command_log"]
    # the fsw's own record: no guidance sample commands alpha 0 to a vehicle trimmed at 1.86
    assert min(log["alpha_c_deg"]) > 1.5
    assert np.max(np.abs(alpha - alpha[0])) <= 0.02
