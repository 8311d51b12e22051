"""Plant physics of seed 000: roll (eq 6), thrusters (eq 35), coning rate (eq 10), sensor.

Units: ft, lbf, slug, s, rad (the document's).
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, strategies as st

from plant_sim.rv_roll.model import RvRollParams, RvRollPlant

DT = 1e-3
S, IX, I_PITCH, L, CN, CM = 0.852, 0.225, 3.61, 4.58, 1.433, -0.1347


def plant(dt=DT, **kw) -> RvRollPlant:
    return RvRollPlant(RvRollParams(**kw), dt)


@given(q=st.floats(1e3, 1.2e5), y0=st.floats(1e-4, 0.05), alpha=st.floats(-0.1, -1e-3),
       n=st.integers(1, 500))
def test_aero_roll_acceleration_eq6(q, y0, alpha, n):
    # eq 6 with L_u = 0 (F0 = 0) and no pitch coupling: Ix p' = -N_th y0 alpha_t = N_th y0 |alpha_t|,
    # constant at constant q', so RK4 integrates it exactly: p = p0 + p' t (to float rounding)
    pl = plant(y0_ft=y0, alpha_t_rad=alpha, F0_lbf=0.0, pitch_coupling=0.0, p0_rad_s=18.8)
    for _ in range(n):
        pl.step(0, q, 20e3)
    p_dot = CN * S * q * y0 * abs(alpha) / IX
    assert pl.p == pytest.approx(18.8 + p_dot * n * DT, rel=1e-10, abs=1e-9)
    assert pl.aero_roll_torque(q) == pytest.approx(CN * S * q * y0 * abs(alpha), rel=1e-12)


def test_thruster_lag_time_constant_eq35():
    # tau f' + f = F0 u: the step response reaches F0 (1 - 1/e) at t = tau; 1 % is far above
    # RK4's error at h = tau/50 (~1e-9 relative) and well below any modelling change of tau
    pl = plant(F0_lbf=10.0, tau_s=0.05)
    for _ in range(50):
        pl.step(1, 60e3, 20e3)
    assert pl.f == pytest.approx(10.0 * (1 - math.exp(-1)), rel=0.01)
    # and decays the same way when switched off
    for _ in range(50):
        pl.step(0, 60e3, 20e3)
    f1 = 10.0 * (1 - math.exp(-1))
    assert pl.f == pytest.approx(f1 * math.exp(-1), rel=0.01)


def test_thruster_lag_negative_command():
    pl = plant(F0_lbf=100.0, tau_s=0.05)
    for _ in range(500):
        pl.step(-1, 60e3, 20e3)
    assert pl.f == pytest.approx(-100.0 * (1 - math.exp(-10)), rel=1e-3)


def test_tau_zero_follows_command_instantly():
    pl = plant(F0_lbf=10.0, tau_s=0.0)
    for u in (1, 1, 0, -1, -1, 0):
        pl.step(u, 60e3, 20e3)
        assert pl.f == 10.0 * u


@pytest.mark.parametrize("n", [1, 100, 1000])
def test_impulse_constant_on_is_2_F0_t(n):
    # impulse = integral of 2 |f| (both nozzles of the firing pair, eq 14): with tau = 0 and u
    # held on, exactly 2 F0 t (float rounding only)
    pl = plant(F0_lbf=10.0, tau_s=0.0)
    for _ in range(n):
        pl.step(-1, 60e3, 20e3)
    assert pl.impulse == pytest.approx(2 * 10.0 * n * DT, rel=1e-12)


def test_impulse_with_lag_matches_analytic():
    # with lag: integral of 2 F0 (1 - exp(-t/tau)) over [0, T]
    tau, F0, T = 0.05, 10.0, 0.3
    pl = plant(F0_lbf=F0, tau_s=tau)
    for _ in range(round(T / DT)):
        pl.step(1, 60e3, 20e3)
    exact = 2 * F0 * (T - tau * (1 - math.exp(-T / tau)))
    assert pl.impulse == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize("n", [1, 2, 5, 30])
def test_thruster_dead_time_delays_u_by_n_ticks(n):
    pl = plant(F0_lbf=10.0, tau_s=0.0, thruster_dead_ticks=n)
    cmds = [0, 1, 1, 0, -1, 0, 0, 1] + [0] * (n + 2)
    applied = []
    for u in cmds:
        pl.step(u, 60e3, 20e3)
        applied.append(pl.u_applied)
    assert applied == [0] * n + cmds[:-n]


def test_coning_rate_eq10_example1():
    # psi' = sqrt(-M_th / I) = sqrt(-CM_th S l q' / I); seeds README: 19.6 rad/s at q' = 2.65e3
    # (Example 1's cross-check of CM_th = -0.1347); 1 % covers the printed 3 significant digits
    pl = plant()
    pl.step(0, 2.65e3, 20e3)
    assert pl.psi_dot == pytest.approx(19.6, rel=0.01)
    assert pl.psi_dot == pytest.approx(math.sqrt(-CM * S * L * 2.65e3 / I_PITCH), rel=1e-12)


def test_integration_step_halving():
    # justification of h = 1 ms (module docstring): 10 s at peak q' = 76.5e3 (coning 105 rad/s,
    # h*omega = 0.11) with pitch coupling on, uncontrolled; RK4's error scales with h^4, so the
    # 1 ms vs 0.5 ms difference is the 1 ms run's error to within 7 %. Tolerances: p within
    # 1e-4 rad/s (1/80 of the 1/128 rad/s sensor LSB) and theta within 2e-5 rad (0.1 % of the
    # ~0.014 rad coning amplitude); measured 2.4e-5 rad/s and 3.9e-6 rad.
    prm = dict(y0_ft=0.002, alpha_t_rad=-0.0087, F0_lbf=0.0, theta0_rad=0.01)
    out = []
    for dt in (1e-3, 5e-4):
        pl = plant(dt=dt, **prm)
        for _ in range(round(10.0 / dt)):
            pl.step(0, 76.5e3, 20e3)
        out.append(pl)
    a, b = out
    assert abs(a.p - b.p) < 1e-4
    assert abs(a.theta - b.theta) < 2e-5
    assert abs(a.Phi - b.Phi) < 1e-3  # 10 s of roll angle: ~555 rad, agreed to 1 mrad
    assert abs(a.p - 18.8) > 1.0  # the run really moved (aero torque spun the vehicle)


# -- sensor -----------------------------------------------------------------------------------

@given(p=st.floats(-255.0, 255.0))
def test_sensor_quantized_to_1_128(p):
    pl = plant()
    pl.p = p
    raw = pl.measure()
    assert abs(raw / 128 - p) <= 1 / 256 + 1e-12  # round to nearest LSB of 1/128 rad/s
    assert raw == math.floor(p * 128 + 0.5)


@pytest.mark.parametrize("p,raw", [(1000.0, 32767), (256.0, 32767), (-1000.0, -32768), (-256.0, -32768),
                                   (255.9921875, 32767), (0.0, 0), (1.234, 158)])
def test_sensor_saturates(p, raw):
    pl = plant()
    pl.p = p
    assert pl.measure() == raw


def test_sensor_delay_ticks():
    pl = plant(sensor_delay_ticks=3, p0_rad_s=1.0)
    seq = []
    for k in range(8):
        pl.p = 10.0 + k
        seq.append(pl.measure())
    assert seq == [128, 128, 128] + [round((10 + k) * 128) for k in range(5)]


def test_seeded_noise_is_reproducible():
    def run(seed):
        pl = plant(sensor_noise_rad_s=0.5, sensor_seed=seed)
        return [pl.measure() for _ in range(200)]

    a, b, c = run(7), run(7), run(8)
    assert a == b
    assert a != c
    # noise of 0.5 rad/s sigma around 18.8: spread of the samples near sigma
    vals = [x / 128 for x in a]
    mean = sum(vals) / len(vals)
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
    assert 0.35 < sd < 0.65 and abs(mean - 18.8) < 0.15
