"""Review of issue 12 (b): elevon saturation when the plant's servo limit is not 20 deg.

The issue's plant has "four elevon actuators ... +-20 deg / 200 deg/s with position and rate
limits" and ``--set actuator.limit_deg`` as a key; the summary's ``elevon_sat_fraction`` /
``elevon_sat_longest_s`` stand for the notes' "short saturations only, <= 1 % of the time,
longest <= 0.3 s". An elevon that sits at its position limit is saturated, whoever counts it.
On the code reviewed the figure counts only the fsw's SAT flag, raised at the fsw's own
CTRL_LIM (20 deg, ``control.elevon_limit_deg``); the plant's ``actuator.limit_deg`` never
reaches the fsw (the spin app gives its fin limit to both sides, ``PLANT_KEYS``). So
``hil run mrv_roll90 --set actuator.limit_deg=5`` prints "elevons max 5.00 deg, saturated
0.00 %" with the servos pinned at 5 deg for 0.8 % of the run (longest 0.08 s).

In process (``tools.inprocess``), 1.5 s of ``mrv_roll90`` (the 90 deg roll starts at 0.5 s
and takes ~6.5 deg of elevon at 80 kft: README seed 003 table, elevons max 7.9 deg), with the
servos limited to 3 deg.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.mrv.summary import metrics
from tools.summary import load_timeseries

LIMIT_DEG = 3.0
WIRE_LSB_DEG = math.degrees(2.0**-16)   #: ELEVON_A/B deflection LSB (interfaces/can/mrv.dbc)


def test_elevons_at_the_plant_limit_count_as_saturated():
    sc = scenarios.load("mrv_roll90", {"actuator.limit_deg": str(LIMIT_DEG), "run.duration_s": "1.5"})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    s = metrics(ts, sc.all_settings(), {"app": run.app.stats()})
    elev = np.column_stack([ts[c] for c in ("d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg")])
    # the truth log's 10 ms samples with some servo at its position limit (plant_sim.mrv.
    # actuators clips the deflection to exactly the limit)
    # (with CTRL_LIM given the plant's limit, the fsw clips the commands at it and the servos
    # stop there within one ELEVON_A/B wire LSB, 2^-16 rad: 2.99964 deg for 3 deg)
    pinned = float(np.mean((np.abs(elev) >= LIMIT_DEG - WIRE_LSB_DEG).any(axis=1)))
    assert s["elevon_max_abs_deg"] == pytest.approx(LIMIT_DEG, abs=WIRE_LSB_DEG)
    assert pinned > 0.02                 # the check below is not vacuous: pinned in the roll
    # every pinned sample is a saturated one (the fsw may count more: a command beyond the
    # limit before the servo gets there); on the code reviewed: 0.0
    assert s["elevon_sat_fraction"] >= pinned - 1e-9
