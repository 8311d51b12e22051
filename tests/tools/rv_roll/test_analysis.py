"""Seed 000 (Sandia RV roll control) worked examples 1-9 and the analytic tools, eqs 12-61.

Tolerances: the document prints 3 significant figures, so a worked example is checked to
2 % (rel=0.02) unless stated; identities between two forms of one equation are checked to
1e-9 relative; comparisons against the closed-form simulation (exact piecewise solution,
switching refined to 1e-12 s, samples every 1 ms) to 1e-4 relative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from tools.rv_roll import phase_plane as pp
from tools.rv_roll import analysis as ra

# Examples 1-5 use CN_theta = 2.5e-2 per degree with angles in degrees (= 1.4324 /rad;
# Table I's 1.433 /rad differs by 0.04 %).
CN_DEG = {"CN_theta_per_deg": 2.5e-2}


def test_example_1_peak_torque_eq13():
    # Ex 1: q' = 2.65e3 at 20 s, y0 = 0.01 ft, (theta - alpha_t) = 5 deg -> 2.82 ft lb.
    # theta = 4 deg with alpha_t = -1 deg gives theta - alpha_t = 5 deg.
    rep = ra.analyze({"q_psf": 2.65e3, "y0_ft": 0.01, "theta_deg": 4.0, "alpha_t_deg": -1.0,
                      **CN_DEG})
    assert rep.value("L_peak_lbft") == pytest.approx(2.82, rel=0.02)
    assert rep.outputs["L_peak_lbft"].equation == "13"


def test_example_2_peak_torque_eq13():
    # Ex 2: q' = 17.0e3 at 25.5 s, same asymmetry -> 18.1 ft lb.
    rep = ra.analyze({"q_psf": 17.0e3, "y0_ft": 0.01, "theta_deg": 4.0, "alpha_t_deg": -1.0,
                      **CN_DEG})
    assert rep.value("L_peak_lbft") == pytest.approx(18.1, rel=0.02)


def test_eq13_peak_is_the_maximum_of_eq11_over_phi():
    # Eq 13 is max over phi of |-N y0 (theta sin phi + alpha_t)| (eq 11); checked for both
    # signs of alpha_t (mirror image), on a 1e5-point phi grid (error < 1e-9 relative).
    phi = np.linspace(-math.pi, math.pi, 100_001)
    n, y0, theta = 5e4, 0.01, math.radians(4)
    for alpha in (math.radians(-1), math.radians(1.5)):
        brute = np.max(np.abs(-n * y0 * (theta * np.sin(phi) + alpha)))
        assert ra.peak_roll_torque(n, y0, theta, alpha) == pytest.approx(brute, rel=1e-9)


def test_example_3_dc_torque_eq12():
    # Ex 3: q'max = 76.5e3, y0 = 0.01 ft, alpha_t = -1 deg -> L_DC = 16.3 ft lb (positive:
    # spin-up).
    rep = ra.analyze({"q_psf": 76.5e3, "y0_ft": 0.01, "alpha_t_deg": -1.0, **CN_DEG})
    assert rep.value("L_dc_lbft") == pytest.approx(16.3, rel=0.02)
    assert rep.value("aero_roll_torque_lbft") == pytest.approx(16.3, rel=0.02)


def test_eq12_sign_follows_alpha_t():
    n = ra.normal_force_slope(1.433, 0.852, 1e4)
    assert ra.dc_roll_torque(n, 0.01, -0.01) > 0 > ra.dc_roll_torque(n, 0.01, 0.01)
    assert ra.aero_roll_torque(n, 0.01, 0.01) == ra.aero_roll_torque(n, 0.01, -0.01)


def test_example_4_total_impulse_eq23_and_fuel():
    # Ex 4: CN 2.5e-2/deg, S 0.852, rm 0.5, y0 0.01, alpha_t 1 deg, integral of eq 20-22
    # -> 346 lb s, and 1.65 lbm of hydrazine at 210 s.
    rep = ra.analyze({"y0_ft": 0.01, "alpha_t_deg": 1.0, **CN_DEG})
    assert rep.value("impulse_min_lbf_s") == pytest.approx(346, rel=0.02)
    assert rep.value("fuel_min_lbm") == pytest.approx(1.65, rel=0.02)
    assert "q_psf" not in rep.missing.get("impulse_min_lbf_s", [])


def test_eq22_gaussian_integral_matches_quadrature_of_eq20():
    # Eq 21-22 replace the integral of eq 20 by 76.5e3 * 6.0 * sqrt(pi); 6.0 is the
    # document's rounding of 1/sqrt(0.0278) = 5.998, hence 0.1 % tolerance.
    val, _ = quad(lambda t: 76.5e3 * math.exp(-0.0278 * (t - 33.0) ** 2), -math.inf,
                  math.inf)
    assert ra.Q_INTEGRAL_GAUSSIAN_PSF_S == pytest.approx(val, rel=1e-3)


def test_impulse_min_library_call_scales_with_q_integral():
    # The bench passes its own q' history integral (eq 18): linear in it.
    base = ra.impulse_min(1.433, 0.852, 0.002, -0.0087, 0.5, 1.0e5)
    assert ra.impulse_min(1.433, 0.852, 0.002, -0.0087, 0.5, 2.0e5) == pytest.approx(2 * base)
    # Figure 22: 35 lb s for y0 = 0.002 ft, alpha_t = -0.0087 rad with the default integral
    assert ra.impulse_min(1.433, 0.852, 0.002, -0.0087, 0.5) == pytest.approx(35, rel=0.02)


@pytest.mark.parametrize("q, t1, t2", [(35e3, 0.151, 0.0897), (70e3, 0.0755, 0.221)])
def test_example_5_switching_times_eqs27_28(q, t1, t2):
    # Ex 5: pd 25, pc 20, L_u 20 lb ft, alpha_t -1 deg, y0 0.01 ft, CN 2.5e-2/deg.
    rep = ra.analyze({"q_psf": q, "y0_ft": 0.01, "alpha_t_deg": -1.0, "Lu_lbft": 20.0,
                      **CN_DEG})
    assert rep.value("T1_s") == pytest.approx(t1, rel=0.02)
    assert rep.value("T2_s") == pytest.approx(t2, rel=0.02)
    assert rep.outputs["T1_s"].equation == "27" and rep.outputs["T2_s"].equation == "28"


def test_example_6_dead_time_rise_eq29():
    # Ex 6: "p_Tsd = 33.1 T_sd" and 0.993 rad/s for T_sd = 0.03 s. 33.1 = A/Ix with
    # A = 7.46 lb ft, i.e. q' = 35e3 (Example 5 case 1) with Table I constants:
    # 7.46 / (1.433 * 0.852 * 0.01 * pi/180) = 35.0e3 lb/ft^2: the calculator's eq 12 there
    a = ra.aero_roll_torque(ra.normal_force_slope(1.433, 0.852, 35e3), 0.01, math.radians(-1.0))
    assert a == pytest.approx(7.46, rel=0.002)
    rep = ra.analyze({"q_psf": 35e3, "y0_ft": 0.01, "alpha_t_deg": -1.0, "Tsd_s": 0.03})
    assert rep.value("aero_roll_torque_lbft") / 0.225 == pytest.approx(33.1, rel=0.005)
    assert rep.value("dp_dead_time_rad_s") == pytest.approx(0.993, rel=0.02)


def test_example_7_dead_time_instability_eq32():
    # Ex 7 prints "(7.46 + L_u) T_sd / 0.225 >= pc - pa" and L_u >= 97.5 lb ft for
    # pc - pa = 12, T_sd = 0.03. Only the minus sign reproduces 97.5:
    # (L_u - 7.46) * 0.03 / 0.225 >= 12  ->  L_u >= 90 + 7.46 = 97.46 (the "+" gives 82.5).
    # eq 32 as coded, at Example 7's own numbers (band 12 = pc - pa with pa = 8, pc = 20):
    assert ra.dead_time_torque_limit(0.225, 8.0, 20.0, 0.03, 7.46) == pytest.approx(97.5, rel=0.001)
    # and its boundary is eq 30's drop (L_u - A) T_sd / Ix reaching pc - pa, not (L_u + A)
    assert ra.dead_time_drop(97.46, 7.46, 0.03, 0.225) == pytest.approx(12.0, rel=1e-9)
    assert ra.dead_time_unstable(97.47, 7.46, 0.03, 0.225, 8.0, 20.0)
    assert not ra.dead_time_unstable(97.45, 7.46, 0.03, 0.225, 8.0, 20.0)
    base = {"q_psf": 35e3, "y0_ft": 0.01, "alpha_t_deg": -1.0, "Tsd_s": 0.03}
    limit = ra.analyze(base).value("Lu_dead_time_limit_lbft")
    assert limit == pytest.approx(97.5, rel=0.02)
    assert ra.analyze({**base, "Lu_lbft": limit * 1.001}).value("dead_time_unstable") is True
    assert ra.analyze({**base, "Lu_lbft": limit * 0.999}).value("dead_time_unstable") is False


EX8 = {"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -0.5, "F0_lbf": 100.0}


def test_example_8_switch_time_and_thrust_eqs49_50():
    # Ex 8: tau 0.05, pd - pc 5, F0 100 (2 rm F0 = 100 lb ft): Tc ~= 0.034 s, F_c ~= -68 lb.
    # The document rounds: sqrt(0.1125/100) = 0.0335 and -100 * 0.0335/0.05 = -67.1.
    rep = ra.analyze(EX8)
    assert rep.value("Tc_s") == pytest.approx(0.034, rel=0.02)
    assert rep.value("Fc_lbf") == pytest.approx(-68, rel=0.02)
    # eq 48 check printed "11.25e-4 >> ...": 2 tau Ix (pd - pc) / (2 rm F0) = Tc^2 of eq 49
    assert ra.switch_time_large_thrust(0.225, 20.0, 25.0, 100.0, 0.05) ** 2 == pytest.approx(11.25e-4)
    # eq 47 (quadratic, keeps the tau A / l0 term) is within 6 % of eq 49 here
    assert rep.value("Tc_quadratic_s") == pytest.approx(rep.value("Tc_s"), rel=0.06)


def test_example_8_boundary_eq54_printed_and_physics():
    # Ex 8 prints "1.125 < 3.676". Derivation (A = 3.196 lb ft, eps = 11.25, sqrt 3.354):
    #  - the printed 3.676 is sqrt(eps) + A tau [ln(sqrt(eps)/(A tau)) - 1] = 3.681 (0.13 %)
    #  - eq 53 evaluated with eqs 50/52 (the fall of p past pc while the decaying thrust
    #    torque exceeds A) is sqrt(eps) - A tau [1 + ln(sqrt(eps)/(A tau))] = 2.708.
    #  - the printed LHS 1.125 = 0.225 * 5: a 5 rad/s band (pd - pc); with the analog band
    #    pc - pa = 12 it is 2.7.
    # The physics form is asserted (and proven against quadrature and the simulation in the
    # tests below); the condition holds in every combination.
    rep = ra.analyze(EX8)
    assert rep.value("eps_lbfts2") == pytest.approx(11.25)
    assert rep.value("limit_cycle_rhs_doc") == pytest.approx(3.676, rel=0.02)
    assert rep.value("limit_cycle_rhs") == pytest.approx(2.708, rel=1e-3)
    assert rep.value("limit_cycle_lhs") == pytest.approx(2.7)
    assert rep.value("undesirable_limit_cycle") is True
    band5 = ra.analyze({**EX8, "pa": 15.0, "pb": 17.0})   # pc - pa = 5
    assert band5.value("limit_cycle_lhs") == pytest.approx(1.125)
    assert band5.value("undesirable_limit_cycle") is True


def test_eq53_closed_form_equals_quadrature_of_the_printed_integral():
    # Eq 53: integral_0^T* (N alpha y0 - 2 rm F_c e^(-t/tau)) dt with alpha_t < 0, F_c < 0,
    # T* from eq 52; quad to 1e-10.
    a, tau, rm, fc = 3.196, 0.05, 0.5, -67.08
    t_star = ra.overshoot_time(rm, fc, a, tau)
    val, _ = quad(lambda t: -a - 2 * rm * fc * math.exp(-t / tau), 0.0, t_star)
    assert ra.overshoot_momentum(2 * rm * abs(fc), a, tau) == pytest.approx(val, rel=1e-9)
    eps = ra.lag_epsilon(tau, 100.0, 0.225, 20.0, 25.0)
    assert ra.limit_cycle_rhs(eps, a, tau) == pytest.approx(
        ra.overshoot_momentum(2 * rm * 100.0 * ra.switch_time_large_thrust(
            0.225, 20.0, 25.0, 100.0, tau) / tau, a, tau), rel=1e-9)


def _fall_below_pc(params: dict, f_at_pc: float) -> float:
    """Simulated Ix * (pc - min p) after switch-off at pc with thrust f_at_pc (pa and pd
    far away, so no thruster fires again)."""
    lp = pp.loop_params({**params, "pa": -100.0, "pb": -90.0, "pd": 1e3})
    tr = pp.simulate(lp, t_end=1.0, p0=lp.pc, f0=f_at_pc, dt_out=1e-4)
    assert not tr.commands
    return lp.ix * (lp.pc - tr.p.min())


def test_eq53_physics_matches_simulation_and_printed_form_does_not():
    # After switch-off at pc with thrust F_c, the simulated roll-rate fall times Ix equals
    # eq 53's closed form (1e-4: 0.1 ms sampling of a smooth minimum); the printed form of
    # eq 54 overstates it by more than 30 % for Example 8.
    rep = ra.analyze(EX8)
    fall = _fall_below_pc(EX8, rep.value("Fc_lbf"))
    assert fall == pytest.approx(rep.value("limit_cycle_rhs"), rel=1e-4)
    assert rep.value("limit_cycle_rhs_doc") > 1.3 * fall


def test_exact_boundary_uses_the_thrust_reached_at_pc():
    # Starting at pd with f = 0 (as eq 45 assumes) the simulated fall below pc equals
    # limit_cycle_rhs_exact (eqs 45, 46, 53 without Tc < tau); 1e-4 as above.
    rep = ra.analyze(EX8)
    lp = pp.loop_params({**EX8, "pa": -100.0, "pb": -90.0})
    tr = pp.simulate(lp, t_end=1.0, p0=lp.pd - 1e-9, f0=0.0, dt_out=1e-4)
    # first command is u = -1 right at pd, then 0 at pc
    assert [c[1] for c in tr.commands[:2]] == [-1, 0]
    t_off = tr.commands[1][0]
    fall = lp.ix * (lp.pc - tr.p[tr.t >= t_off].min())
    assert fall == pytest.approx(rep.value("limit_cycle_rhs_exact"), rel=1e-4)
    assert rep.value("Fc_exact_lbf") == pytest.approx(tr.f[np.searchsorted(tr.t, t_off)],
                                                      rel=1e-3)


def test_example_9_dead_time_boundary_eq61():
    # Ex 9: F0 80, tau 0.05, alpha_t 0.5 deg (spin-up sign as in Ex 8), y0 0.005, q' 60e3,
    # TD 0.02, printed "1.1 < 4 - 0.353".
    #  LHS  Ix (pc - pa) - 2 rm F0 TD = 0.225 * 12 - 80 * 0.02 = 2.7 - 1.6 = 1.1 (eq 60/61)
    #  "4"  = 2 rm F0 tau;  "0.353" = A tau [ln(2 rm F0 / A) - 1] = 0.1598 * 2.22 = 0.355
    #  physics (eq 59 with eqs 57/58): 2 rm F0 tau - A tau [ln(2 rm F0 / A) + 1] = 3.326
    # The physics form is asserted; the condition (undesirable) holds either way.
    rep = ra.analyze({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -0.5, "F0_lbf": 80.0,
                      "TD_s": 0.02})
    assert rep.value("dead_time_limit_cycle_lhs") == pytest.approx(1.1, rel=1e-9)
    a_tau = rep.value("aero_roll_torque_lbft") * 0.05
    assert 4.0 - rep.value("dead_time_limit_cycle_rhs_doc") == pytest.approx(0.353, rel=0.02)
    assert rep.value("dead_time_limit_cycle_rhs") == pytest.approx(
        4.0 - a_tau * (math.log(80.0 / rep.value("aero_roll_torque_lbft")) + 1), rel=1e-9)
    assert rep.value("dead_time_limit_cycle_rhs") == pytest.approx(3.326, rel=1e-3)
    assert rep.value("undesirable_limit_cycle_dead_time") is True


def test_example_9_simulation_shows_the_wrong_thruster_firing():
    # With TD = 0.02 s the simulated loop (pa = 8) fires u = +1: the undesirable cycle
    # eq 61 predicts.
    lp = pp.loop_params({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -0.5, "F0_lbf": 80.0,
                         "TD_s": 0.02})
    tr = pp.limit_cycle(lp)
    assert any(c[1] == +1 for c in tr.commands)


def test_phase_plane_example_on_time_eq41_fig18():
    # Figure 18 (Table I, rm 0.5, alpha_t -1 deg, y0 0.005, tau 0.05, F0 10, q' 60e3):
    # T_on = 0.31 s from eq 41.
    rep = ra.analyze({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1.0, "F0_lbf": 10.0})
    assert rep.value("T_on_s") == pytest.approx(0.31, rel=0.02)
    # eq 40 exactly is longer by about tau l0 / (l0 - A) (eq 41 drops -tau): 2 %
    a = rep.value("aero_roll_torque_lbft")
    assert rep.value("T_on_exact_s") == pytest.approx(
        rep.value("T_on_s") + 0.05 * 10.0 / (10.0 - a), rel=0.02)


def test_figure_18_19_off_times_eq44():
    # Eq 44 gives 0.254 s (q' 60e3) and 0.763 s (20e3); the printed 0.425 / 0.88 s are not
    # reproduced by eq 44 with these inputs (0.425 s would need A = 3.82 lb ft, not 6.39):
    # we assert eq 44 itself, and its exact form (eqs 42-43) within 0.5 %.
    for q, toff in ((60e3, 0.254), (20e3, 0.763)):
        rep = ra.analyze({"q_psf": q, "y0_ft": 0.005, "alpha_t_deg": -1.0, "F0_lbf": 10.0})
        assert rep.value("T_off_s") == pytest.approx(toff, rel=0.005)
        assert rep.value("T_off_exact_s") == pytest.approx(rep.value("T_off_s"), rel=0.005)


def test_figure_22_to_26_torque_requirements_eq12():
    # Figures 22-26 quote eq 12 requirements 2 rm F0 > 1.63, 8.15, 16 lb ft at q'max 76.5e3.
    for y0, alpha, need in ((0.002, -0.0087, 1.63), (0.005, 0.0174, 8.15), (0.01, -0.0174, 16)):
        rep = ra.analyze({"q_psf": 76.5e3, "y0_ft": y0, "alpha_t_rad": alpha})
        assert rep.value("aero_roll_torque_lbft") == pytest.approx(need, rel=0.02)


def test_spin_up_is_reported_not_a_number():
    # Figure 24: 2 rm F0 = 10 < 16 lb ft: T2 and T_on are unbounded, with a note.
    rep = ra.analyze({"q_psf": 76.5e3, "y0_ft": 0.01, "alpha_t_rad": -0.0174, "F0_lbf": 10.0})
    assert rep.value("T2_s") is None and rep.value("T_on_s") is None
    assert any("spins up" in n for n in rep.notes)


def test_missing_inputs_are_named():
    rep = ra.analyze({})
    assert "T1_s" not in rep.outputs
    assert rep.missing["T1_s"] == ["q_psf", "y0_ft", "alpha_t_deg"]
    assert rep.missing["T_on_s"] == ["q_psf", "y0_ft", "alpha_t_deg", "F0_lbf"]
    assert rep.value("limit_cycle_lhs") == pytest.approx(0.225 * 12)


@pytest.mark.parametrize("raw, match", [
    ({"Ix_slugft2": -0.2}, "Ix_slugft2 must be > 0"),
    ({"pd": 19.0}, "pa < pb < pc < pd"),
    ({"pb": 7.0}, "pa < pb < pc < pd"),
    ({"pc": 12.0}, "pa < pb < pc < pd"),
    ({"bogus": 1.0}, "unknown input"),
    ({"q_psf": float("nan")}, "finite"),
    ({"alpha_t_deg": 1.0, "alpha_t_rad": 0.01}, "not both"),
    ({"Lu_lbft": 20.0, "F0_lbf": 10.0}, "contradicts"),
    ({"tau_s": 0.0}, "tau_s must be > 0"),
    ({"Tsd_s": -0.01}, "Tsd_s must be >= 0"),
])
def test_bad_inputs_raise_one_line(raw, match):
    with pytest.raises(ra.RollInputError, match=match) as info:
        ra.resolve_inputs(raw)
    assert "\n" not in str(info.value)


def test_lu_from_thrust_and_arm():
    vals = ra.resolve_inputs({"F0_lbf": 10.0, "rm_ft": 0.5})
    assert vals["Lu_lbft"] == pytest.approx(10.0)
    assert ra.resolve_inputs({"Lu_lbft": 10.0, "F0_lbf": 10.0})["Lu_lbft"] == 10.0


@settings(max_examples=60, deadline=None)
@given(q=st.floats(5e3, 80e3), y0=st.floats(0.001, 0.01), alpha_deg=st.floats(0.2, 1.5),
       f0=st.floats(20.0, 200.0), tau=st.floats(0.01, 0.1))
def test_property_eq53_closed_form_equals_simulated_fall(q, y0, alpha_deg, f0, tau):
    # For any thrust at switch-off above the aerodynamic torque, the fall of p below pc
    # (simulated, exact piecewise solution) equals eq 53's closed form; 1e-3 relative
    # covers the 0.1 ms sampling of the minimum.
    params = {"q_psf": q, "y0_ft": y0, "alpha_t_deg": -alpha_deg, "F0_lbf": f0, "tau_s": tau}
    a = ra.analyze(params).value("aero_roll_torque_lbft")
    fc = -0.8 * f0
    if 2 * 0.5 * abs(fc) <= 1.5 * a:
        return
    predicted = ra.overshoot_momentum(abs(fc), a, tau)
    assert _fall_below_pc(params, fc) == pytest.approx(predicted, rel=1e-3, abs=1e-6)


@settings(max_examples=60, deadline=None)
@given(q=st.floats(5e3, 80e3), y0=st.floats(0.001, 0.01), alpha_deg=st.floats(0.2, 1.5),
       f0=st.floats(5.0, 200.0), tau=st.floats(0.01, 0.1))
def test_property_exact_on_time_brackets_eq41(q, y0, alpha_deg, f0, tau):
    # Eq 40 exact lies between eq 41 and eq 41 + tau l0 / (l0 - A): the neglected term
    # tau (1 - exp(-T/tau)) is between 0 and tau.
    rep = ra.analyze({"q_psf": q, "y0_ft": y0, "alpha_t_deg": -alpha_deg, "F0_lbf": f0,
                      "tau_s": tau})
    approx, exact = rep.value("T_on_s"), rep.value("T_on_exact_s")
    if approx is None:
        return
    a = rep.value("aero_roll_torque_lbft")
    assert approx <= exact <= approx + tau * f0 / (f0 - a) + 1e-12
