"""Hydraulic brake of seed 001 (eqs 2.1-2.7, sec 2.3.1, Table 4.3): parameters, static maps,
equilibrium, flow law, integration (step halving, split runs, boundedness), heat and fade.

SI units: Pa, m, N, N m, s, deg C.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings, strategies as st

from scipy.integrate import quad

from plant_sim.rollout.brake import BrakeParams, HydraulicBrake

P = BrakeParams()
AP = math.pi * 0.01 ** 2
NPAP = 4 * AP


def brake(**kw) -> HydraulicBrake:
    return HydraulicBrake(dataclasses.replace(P, **kw) if kw else P)


def at_eq(torque_nm: float, **kw) -> tuple[HydraulicBrake, object]:
    b = brake(**kw)
    e = b.equilibrium(torque_nm)
    b.set_state(e.xv_m, e.pa_pa, e.xa_m)
    return b, e


def test_table_4_3_values():
    # Table 4.3 as printed (Cp and Ps reinterpreted, see BrakeParams), exact
    assert (P.cd, P.xv_max_m, P.t_lim_c, P.t_amb_c, P.rho_steel_kg_m3) == (0.6, 0.5e-3, 800, 30, 7800)
    assert (P.friction, P.bd_max_m, P.r_ext_m, P.r_int_m, P.n_braking_wheels) == (0.35, 8e-3, 0.15, 0.08, 2)
    assert (P.e_disk_pa, P.n_pistons, P.r_piston_m, P.m_piston_kg, P.xa_max_m) == (2e8, 4, 0.01, 1.0, 6e-3)
    assert (P.p_ztp_pa, P.torque_max_nm, P.p_return_pa, P.p_supply_printed_pa) == (15e5, 4000, 5e5, 21e5)
    # sec 2.3.3: 12-bit transducer resolution (Ps - Pr)/2^12 = 0.05 bar -> Ps = 210 bar (2.4 % slack:
    # the printed resolution is rounded to one digit)
    assert (P.p_supply_pa - P.p_return_pa) / 2 ** 12 == pytest.approx(0.05e5, rel=0.025)
    # Cp printed 0.13 "J/(kg K)", read as kcal/(kg K): steel is 460-550 J/(kg K)
    assert 460 <= P.cp_j_kg_k <= 550


def test_derived_geometry_sec_2_3_1():
    # L_dT = (4/3)(Rext^3 - Rint^3)/(Rext^2 - Rint^2) Nd f (sec 2.3.1), Nd = 2: the friction
    # torque of a uniformly pressed annulus per unit axial force, two faces per disk. Oracle:
    # the torque integral itself by quadrature (int f r p dA / int p dA over 0.08-0.15 m,
    # Table 4.3), times 2 faces and Nd disks
    r_eff = quad(lambda r: r * r, 0.08, 0.15)[0] / quad(lambda r: r, 0.08, 0.15)[0]
    assert P.ldt_m == pytest.approx(2 * 2 * 0.35 * r_eff, rel=1e-9)
    # K_d = E A_disk / (Nd Bd): K_d / Np fills the printed numerator k/mp = 1.582e8 with Ksa
    k = (P.k_spring_n_m + P.kd_n_m / P.n_pistons) / P.m_piston_kg
    assert k == pytest.approx(1.582e8, abs=0.0005e8)      # printed 4 digits
    assert P.c_damp_n_s_m / P.m_piston_kg == 5000.0       # printed numerator s^1 term
    # zero-torque position: Ksa x_ztp = P_ztp A_p, inside the 6 mm travel
    assert P.k_spring_n_m * P.x_ztp_m == pytest.approx(15e5 * AP, rel=1e-12)
    assert 0 < P.x_ztp_m < P.xa_max_m


def test_supply_pressure_gives_the_maximum_torque():
    # Table 4.3 max torque 4000 N m ~ torque at the 210 bar supply (4067 N m, 2 %); the printed 21 bar
    # supply could hold only (21 - 15) bar * Np Ap L_dT = 125 N m, far from the 1871 N m of sec 2.3.1
    b = brake()
    t_at_ps = (P.p_supply_pa - b.zero_torque_pressure_pa) / b.pressure_per_torque_pa_per_nm
    assert t_at_ps == pytest.approx(4000, rel=0.02)
    assert (21e5 - 15e5) / b.pressure_per_torque_pa_per_nm < 200


@given(t=st.floats(0.0, 4000.0))
def test_static_maps_are_inverse(t):
    b = brake()
    assert b.pressure_to_torque(b.torque_to_pressure(t)) == pytest.approx(t, abs=1e-6)


def test_static_map_constants_and_limits():
    b = brake()
    # slope: dP/dT = (1 + Ksa Np / K_d) / (L_dT Np A_p); intercept P_ztp
    assert b.pressure_per_torque_pa_per_nm == pytest.approx(
        (1 + P.k_spring_n_m * 4 / P.kd_n_m) / (P.ldt_m * NPAP), rel=1e-12)
    assert b.zero_torque_pressure_pa == pytest.approx(15e5, rel=1e-12)
    assert b.pressure_to_torque(10e5) == 0.0              # below P_ztp: no torque
    assert b.pressure_to_torque(300e5) == 4000.0          # capped at Table 4.3's maximum
    # Figure 2.13: a 21 bar step is ~440 N m (2200 -> 2650 on its axis); 5 % for reading the plot
    assert 21e5 / b.pressure_per_torque_pa_per_nm == pytest.approx(440, rel=0.05)


@given(t=st.floats(50.0, 3900.0))
@settings(max_examples=25, deadline=None)
def test_equilibrium_is_held(t):
    # sec 2.3.1: at (x_v,eq, P_a,eq, x_a,eq) the chamber flow is zero and the pistons balance, so
    # the model must stay put (drift below 1e-6 relative over 50 ms: float rounding only)
    b, e = at_eq(t)
    assert e.pa_pa == pytest.approx(b.torque_to_pressure(t), rel=1e-9)
    qs, qr = b.flows(e.xv_m, e.pa_pa)
    assert qs == pytest.approx(qr, rel=1e-9)
    for _ in range(50):
        b.step(1e-3, e.xv_m)
    assert b.pressure_pa == pytest.approx(e.pa_pa, rel=1e-6)
    assert b.torque_capacity_nm == pytest.approx(t, rel=1e-5)


def test_equilibrium_spool_formula_sec_2_3_1():
    # x_v,eq = r (lambda - 1)/(lambda + 1), lambda = sqrt((P_a - P_r)/(P_s - P_a)) (sqrt law; the model's
    # laminar region of 0.1 bar changes it by < 1e-6 relative at 100 bar)
    b = brake()
    e = b.equilibrium(1871.1)
    lam = math.sqrt((e.pa_pa - P.p_return_pa) / (P.p_supply_pa - e.pa_pa))
    assert e.xv_m == pytest.approx(P.r_cover_m * (lam - 1) / (lam + 1), rel=1e-6)


def test_flow_law_sign_and_reverse_flow():
    b = brake()
    qs, qr = b.flows(0.1e-3, 100e5)
    # eq 2.2 with the square-root law: Cd w (x_v + r) sqrt(2/rho) sqrt(Ps - Pa) (0.1 bar laminar
    # region: 1e-8 relative at 110 bar)
    ref = P.cd * P.w_m * (0.1e-3 + P.r_cover_m) * math.sqrt(2 / P.rho_oil_kg_m3 * (P.p_supply_pa - 100e5))
    assert qs == pytest.approx(ref, rel=1e-6)
    assert qr == 0.0                                      # return orifice closed past the cover
    qs2, _ = b.flows(0.1e-3, P.p_supply_pa + 5e5)         # chamber above supply: reverse flow
    assert qs2 < 0
    qs0, _ = b.flows(0.1e-3, P.p_supply_pa)
    assert qs0 == 0.0                                     # smooth through zero


@given(xv=st.floats(-0.4e-3, 0.4e-3), pa=st.floats(10e5, 200e5))
@settings(max_examples=40, deadline=None)
def test_flow_gains_are_the_partial_derivatives_sec_2_3_2(xv, pa):
    # K_v = dq_a/dx_v, K_c = -dq_a/dP_a (sec 2.3.2: the printed K_c has sqrt(Pr - Paeq), a typo; the
    # derivative gives sqrt(Pa - Pr) and K_c >= 0). Central differences, 1e-5 relative.
    b = brake()
    kv, kc = b.flow_gains(xv, pa)

    def qa(x, p):
        s, r = b.flows(x, p)
        return s - r

    dx, dp = 1e-9, 10.0
    if abs(abs(xv) - P.r_cover_m) > 1e-8:                # not on an orifice edge (kink)
        assert kv == pytest.approx((qa(xv + dx, pa) - qa(xv - dx, pa)) / (2 * dx), rel=1e-5)
    assert kc == pytest.approx(-(qa(xv, pa + dp) - qa(xv, pa - dp)) / (2 * dp), rel=1e-5, abs=1e-20)
    assert kc >= 0.0


def _step_trace(h_max: float, n: int = 100) -> list[float]:
    b, e = at_eq(1871.1, h_max_s=h_max)
    out = []
    for _ in range(n):
        b.step(1e-3, e.xv_m + 2e-6)
        out.append(b.pressure_pa)
    return out


def test_step_halving():
    # open-loop spool step of 2 um about the equilibrium: ~16 bar rise. Linearly implicit Euler is
    # first order; the slow pole (138 rad/s) has lambda h / 2 = 0.7 % error at h = 1e-4 s, so halving h
    # must move the trace by less than 0.3 % of the rise (measured: 0.03 %)
    a = _step_trace(1e-4)
    b = _step_trace(5e-5)
    rise = a[-1] - 104.8e5
    assert rise > 10e5
    assert max(abs(x - y) for x, y in zip(a, b)) < 0.003 * rise


def test_split_run_equals_one_run():
    # state carries across calls: one 2 ms step (20 sub-steps) = two 1 ms steps (10 each)
    b1, e = at_eq(1500.0)
    b2, _ = at_eq(1500.0)
    b1.step(2e-3, e.xv_m + 5e-6, 100.0)
    b2.step(1e-3, e.xv_m + 5e-6, 100.0)
    b2.step(1e-3, e.xv_m + 5e-6, 100.0)
    assert b1.pressure_pa == pytest.approx(b2.pressure_pa, rel=1e-9)
    assert b1.xa == pytest.approx(b2.xa, rel=1e-9)


@given(cmds=st.lists(st.floats(-1e-3, 1e-3), min_size=1, max_size=40),
       hold=st.integers(1, 30))
@settings(max_examples=30, deadline=None)
def test_any_command_sequence_stays_bounded(cmds, hold):
    # the implicit sub-steps are stable for any command: state finite and inside its physical range
    # (pressure between 0 and the supply plus the laminar overshoot, travel stops, spool stops)
    b = brake()
    for c in cmds:
        for _ in range(hold):
            b.step(1e-3, c, 150.0)
            assert 0.0 <= b.pressure_pa <= P.p_supply_pa * 1.001
            assert 0.0 <= b.xa <= P.xa_max_m
            assert abs(b.xv) <= P.xv_max_m
            assert 0.0 <= b.torque_capacity_nm <= 4000.0


def test_released_and_full_commands():
    b = brake()
    assert b.pressure_pa == P.p_return_pa and b.torque_capacity_nm == 0.0   # starts released
    for _ in range(50):
        b.step(1e-3, 1.0)                                  # saturated at +xv_max
    assert b.xv == pytest.approx(P.xv_max_m)
    assert b.pressure_pa == pytest.approx(P.p_supply_pa, rel=1e-3)
    assert b.torque_capacity_nm == 4000.0
    for _ in range(300):
        b.step(1e-3, -1.0)
    assert b.pressure_pa < 8e5 and b.torque_capacity_nm == 0.0   # back below P_ztp


def test_nan_command_holds_spool():
    b, e = at_eq(1000.0)
    b.step(1e-3, float("nan"))
    assert math.isfinite(b.pressure_pa)
    assert b.xv == pytest.approx(e.xv_m, abs=1e-9)


def test_heating_energy_balance():
    # heat = |T w| dt into the Nd steel disks: dT = T w t / (rho A Bd Nd cp)
    b, e = at_eq(2000.0)
    w, n = 100.0, 1000
    for _ in range(n):
        b.step(1e-3, e.xv_m, w)
    m_cp = 7800 * math.pi * (0.15 ** 2 - 0.08 ** 2) * 8e-3 * 2 * P.cp_j_kg_k
    assert b.temperature_c - 30.0 == pytest.approx(2000.0 * w * n * 1e-3 / m_cp, rel=1e-4)


def test_fade_above_t_lim():
    b, _ = at_eq(2000.0)
    b.temp_c = 800.0
    assert b.torque_capacity_nm == pytest.approx(2000.0, rel=1e-6)
    b.temp_c = 900.0                                       # halfway through the 200 C fade span
    assert b.torque_capacity_nm == pytest.approx(2000.0 * 0.75, rel=1e-6)
    b.temp_c = 2000.0
    assert b.torque_capacity_nm == pytest.approx(2000.0 * P.fade_min, rel=1e-6)


def test_bad_dt_refused():
    with pytest.raises(ValueError):
        brake().step(0.0, 0.0)
