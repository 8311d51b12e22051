"""README "The bench protocol": why 1 kHz. The document's lag tau = 0.05 s and dead times
0.02-0.03 s are 50 and 20-30 ticks; at peak q' (76.5e3 lbf/ft^2, eq 20) the coning rate of
eq 10 is 106 rad/s, so h * omega = 0.11 at h = 1 ms (halving h: test_model.py)."""

from __future__ import annotations

import pytest

from plant_sim import main as plant_main
from plant_sim.rv_roll.model import RvRollParams, RvRollPlant


def test_base_period_samples_the_lag_and_dead_times():
    h = plant_main.BASE_PERIOD_S
    assert h == 1e-3
    assert round(0.05 / h) == 50 and (round(0.02 / h), round(0.03 / h)) == (20, 30)


def test_coning_rate_at_peak_q_and_h_omega():
    # eq 10: psi' = sqrt(-CM_th S l q' / I), Table I constants in the plant's defaults
    pl = RvRollPlant(RvRollParams(), plant_main.BASE_PERIOD_S)
    pl.step(0, 76.5e3, 20e3)
    assert pl.psi_dot == pytest.approx(106, abs=0.5)  # 105.5
    assert pl.psi_dot * plant_main.BASE_PERIOD_S == pytest.approx(0.11, abs=0.005)
