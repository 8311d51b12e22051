"""Review of issue 12 (b): ``entry.gamma_deg`` on a level-start scenario.

The issue lists ``entry.h_ft``, ``entry.v_fps``, ``entry.gamma_deg`` as plant ``--set`` keys,
and the standards ask for a one-line error for bad input. With ``entry.level = 1`` (the short
CI scenarios ``mrv_roll90`` / ``mrv_sideslip`` / ``mrv_imu_loss``) the plant trims level flight
at ``entry.h_ft`` / ``entry.v_fps`` and drops ``entry.gamma_deg`` without a word
(``plant_sim.mrv.io.MrvIO``: ``level_flight_state`` takes h and V only):
``hil run mrv_roll90 --set entry.gamma_deg=-5`` flies gamma 0 and reports a clean run.
A setting the user gave is either honoured or refused (``UsageError`` before the run,
``hil run`` exit 2), never ignored.
"""

from __future__ import annotations

import io

import pytest

from tools import scenario as scenarios
from tools.errors import UsageError
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries


def test_flight_path_angle_on_a_level_start_is_honoured_or_refused():
    try:
        sc = scenarios.load("mrv_roll90", {"entry.gamma_deg": "-5", "run.duration_s": "0.05"})
        run = InProcessRun(sc, io.StringIO())
    except (UsageError, ValueError):
        return                                   # refused with a message: acceptable
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    gamma = load_timeseries(io.StringIO(buf.getvalue()))["gamma_deg"]
    # honoured: the run starts on the -5 deg flight path it was given (on the code
    # reviewed: 0.000, the level trim)
    assert gamma[0] == pytest.approx(-5.0, abs=0.01)
