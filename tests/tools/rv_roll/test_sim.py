"""The in-process closed loop of seed 000 (tools/roll_sim.py) and its measuring helpers."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from fsw.apps.rv_roll.switching import RollSwitchingConfig, RollSwitchingLaw
from plant_sim.rv_roll.model import RvRollParams, RvRollPlant
from tools.rv_roll import analysis as ra
from tools.rv_roll import sim as rs

PRM = RvRollParams(y0_ft=0.005, alpha_t_rad=-math.radians(1.0), p0_rad_s=20.0, tau_s=0.0,
                   pitch_coupling=0.0)


def test_loop_is_measure_law_step_in_the_bench_order():
    # the bench: RATE_SENSOR from measure() at tick k, law on that word, step(u_k, q_k, V_k)
    run = rs.run_closed_loop(PRM, RollSwitchingConfig(), 800, q_psf=60e3)
    plant, law = RvRollPlant(PRM, 1e-3), RollSwitchingLaw(RollSwitchingConfig())
    for k in range(800):
        assert plant.p == run.p[k]
        u = law.step(plant.measure())
        assert u == run.u_cmd[k]
        plant.step(u, 60e3, 20e3)
    assert plant.p == run.p_end and plant.impulse == run.impulse_end
    assert run.q_integral == pytest.approx(60e3 * 0.8)


def test_cycle_helpers_on_the_ideal_loop():
    # tau = 0, coupling 0: eqs 27-28 to within a tick and an LSB (the property tests derive
    # the exact bounds); duty cycle A / L_u to 0.1 %
    run = rs.run_closed_loop(PRM, RollSwitchingConfig(), 3000, q_psf=60e3)
    a = ra.aero_roll_torque(ra.normal_force_slope(1.433, 0.852, 60e3), 0.005, math.radians(1))
    on, off = rs.on_off_times(run)
    assert len(on) >= 4 and run.on_command == -1 and run.aero_sign == 1
    assert off == pytest.approx(ra.time_off_hysteresis(0.225, 20, 25, a), abs=3e-3)
    assert on == pytest.approx(ra.time_on_hysteresis(0.225, 20, 25, 10.0, a), abs=3e-3)
    assert rs.duty_cycle(run) == pytest.approx(a / 10.0, rel=1e-3)
    assert rs.switch_levels(run) == (25.0, 20.0)
    assert np.all(rs.overshoots(run) < 0.05) and np.all(rs.undershoots(run) < 0.05)
    assert rs.wrong_way_firings(run) == 0


def test_wrong_way_firings_counted_at_onsets():
    run = rs.run_closed_loop(PRM, RollSwitchingConfig(dead_ticks=40), 1, q_psf=60e3)
    fake = replace(run, u_cmd=np.array([0, 1, 1, 0, -1, 0, 1, 0]))
    assert fake.aero_sign == 1 and rs.wrong_way_firings(fake) == 2


def test_lag_rise_is_the_integral_of_eq39():
    l0, a, tau, ix = 10.0, 6.39, 0.05, 0.225
    ts = tau * math.log(l0 / (l0 - a))
    num = quad(lambda t: a - l0 * (1 - math.exp(-t / tau)), 0, ts)[0] / ix
    assert rs.lag_rise(l0, a, tau, ix) == pytest.approx(num, rel=1e-9)
    assert rs.lag_rise(5.0, a, tau, ix) == math.inf and rs.lag_rise(l0, a, 0.0, ix) == 0.0


def test_lockin_bounds_blow_up_at_the_roll_resonances():
    prm = replace(PRM, pitch_coupling=1.0)
    w = rs.coning_rate(prm, 60e3)
    assert w == pytest.approx(math.sqrt(0.1347 * 0.852 * 4.58 * 60e3 / 3.61))   # eq 10
    assert 0 < rs.lockin_ripple_bound(prm, 60e3, 8, 30) < 1.0
    assert rs.lockin_ripple_bound(prm, 60e3, 0.4 * w, 0.6 * w) == math.inf     # p = psi'/2
    assert rs.lockin_torque_bound(prm, 60e3, 1.1 * w) == math.inf              # p = psi'
    assert rs.lockin_ripple_bound(replace(prm, pitch_coupling=0.0), 60e3, 8, 30) == 0.0


def test_bad_arguments():
    with pytest.raises(ValueError, match="q_psf or profile"):
        rs.run_closed_loop(PRM, RollSwitchingConfig(), 10)
    with pytest.raises(ValueError, match="LSB"):
        rs.run_closed_loop(replace(PRM, sensor_lsb_rad_s=0.01), RollSwitchingConfig(), 10,
                           q_psf=1e3)


@pytest.mark.parametrize("tau, valve_dead", [(0.0, 0), (0.02, 7)])
def test_lockin_momentum_is_p_less_the_uncoupled_plant(tau, valve_dead):
    # the uncoupled plant driven by the same commands integrates the same thrust and aero
    # terms, so p - p_uncoupled is exactly the lock-in part (1e-9 rad/s: float rounding over
    # 3000 RK4 steps); with coupling 0 it vanishes
    prm = replace(PRM, pitch_coupling=1.0, tau_s=tau, thruster_dead_ticks=valve_dead)
    run = rs.run_closed_loop(prm, RollSwitchingConfig(dead_ticks=5), 3000, q_psf=60e3)
    shadow = RvRollPlant(replace(prm, pitch_coupling=0.0), 1e-3)
    p_free = []
    for u in run.u_cmd:
        p_free.append(shadow.p)
        shadow.step(int(u), 60e3, 20e3)
    lm = rs.lockin_momentum(run)
    assert np.max(np.abs(lm - (run.p - np.array(p_free)))) < 1e-9
    assert np.max(np.abs(lm)) > 0.05                     # the term is really there
    # and it is the integral of the logged lock-in torque over Ix (rectangle rule: 2 %)
    rect = np.concatenate(([0.0], np.cumsum(run.lockin[:-1]))) * 1e-3 / prm.Ix_slugft2
    assert np.max(np.abs(lm - rect)) < 0.02 * np.max(np.abs(lm))
    off = rs.run_closed_loop(replace(prm, pitch_coupling=0.0), RollSwitchingConfig(), 1000,
                             q_psf=60e3)
    assert np.max(np.abs(rs.lockin_momentum(off))) < 1e-9


def test_lockin_free_excursions_and_phases_match_the_raw_ones_uncoupled():
    run = rs.run_closed_loop(PRM, RollSwitchingConfig(dead_ticks=10), 3000, q_psf=60e3)
    assert rs.overshoots(run, lockin_free=True) == pytest.approx(rs.overshoots(run), abs=1e-9)
    assert rs.undershoots(run, lockin_free=True) == pytest.approx(rs.undershoots(run),
                                                                  abs=1e-9)
    on, off = rs.phase_lockin(run)
    assert len(on) >= 3 and np.max(np.abs(on)) < 1e-9 and np.max(np.abs(off)) < 1e-9
