"""README "Seed 000 on the bench": "rv_uncontrolled_lockin comes within 12 % of the coning
rate (p/psi' = 1.12 at 22.8 s); it does not lock in". No thrust (F0 = 0), so the plant alone is
the whole run: it is stepped here as the bench steps it (plant_sim.rv_roll.io), q'(t) of the
ballistic entry, and p / psi' read as the truth log records them (state at t_k).
"""

from __future__ import annotations

import pytest

from plant_sim import main as plant_main
from plant_sim.rv_roll.io import make_profile, plant_params
from plant_sim.rv_roll.model import RvRollPlant
from tools import scenario


def test_lockin_run_comes_within_12_percent_of_the_coning_rate_and_is_not_captured():
    sc = scenario.load("rv_uncontrolled_lockin")
    assert sc.plant["thruster.F0_lbf"] == 0.0
    dt = plant_main.BASE_PERIOD_S
    profile = make_profile(sc.plant, dt)
    pl = RvRollPlant(plant_params(sc.plant, dt), dt)
    ratio = []
    for k in range(30_000):
        ratio.append(pl.p / pl.psi_dot if pl.psi_dot > 0 else float("inf"))
        q, v = profile.at_tick(k)
        pl.step(0, q, v)
    closest = min(ratio)
    k_min = ratio.index(closest)
    # eq 10's coning rate psi' against p: closest approach 1.12 at 22.8 s ...
    assert closest == pytest.approx(1.12, abs=0.005)
    assert k_min * dt == pytest.approx(22.8, abs=0.05)
    # ... and p is not held at psi' (no capture): it moves away, 5 s later p > 1.5 psi'
    assert all(r > 1.0 for r in ratio) and ratio[k_min + 5000] > 1.5
