"""Castor reentry q'(t), V(t) of plant_sim.rv_roll.entry_trajectory against seed 000 (Figures 3-4).

Bars for the document points were set after measuring (values in the module docstring of
plant_sim.rv_roll.entry_trajectory): a point-mass, constant-beta body cannot reproduce a 6-DOF run
of a trimmed vehicle, so each bar sits a little above the measured residual and says what
it protects: the calibration (peak), the time base (peak time) and the shape of the rise.
"""

import dataclasses
import math
import random

import numpy as np
import pytest
from scipy.integrate import quad

from plant_sim.atmosphere import density_slug_ft3
from plant_sim.rv_roll.entry_trajectory import (
    DOC_POINTS,
    DOC_Q_PEAK_PSF,
    DOC_T_PEAK_S,
    EARTH_RADIUS_FT,
    ENTRY_ALTITUDE_FT,
    ENTRY_GAMMA_DEG,
    ENTRY_SPEED_FPS,
    G0_FPS2,
    TABLE_DT_S,
    TICK_DT_S,
    ConstantProfile,
    EntryProfile,
    allen_eggers_q_peak_psf,
    ballistic_profile,
    calibrated_beta_lb_ft2,
    constant_profile,
    default_profile,
    document_residuals,
    dynamic_pressure_psf,
    gaussian_fit_profile,
    peak_align_shift_s,
    q_integral,
)

DOC_INTEGRAL_PSF_S = 76.5e3 * 6.0 * math.sqrt(math.pi)  # eqs 21-22: 8.14e5 lb s/ft^2


@pytest.fixture(scope="module")
def profile() -> EntryProfile:
    return default_profile()


# --- calibration and the document's points ---------------------------------------------


def test_peak_is_calibrated_to_the_document(profile):
    assert profile.q_psf_peak == pytest.approx(DOC_Q_PEAK_PSF, rel=1e-6)
    # The raw table maximum (no parabolic refinement) is within 1e-5 too.
    assert float(profile.q_psf.max()) == pytest.approx(DOC_Q_PEAK_PSF, rel=1e-5)


def test_calibrated_beta(profile):
    # 1260.4 lb/ft^2, not the brief's "near 745" (which drops the 1/2 of rho V^2 / 2).
    assert profile.beta_lb_ft2 == calibrated_beta_lb_ft2()
    assert profile.beta_lb_ft2 == pytest.approx(1260.4, abs=0.5)


def test_beta_745_does_not_reach_the_document_peak():
    assert ballistic_profile(745.0).q_psf_peak < 0.6 * DOC_Q_PEAK_PSF


def test_peak_time_near_the_document(profile):
    # Measured 31.77 s, 1.23 s before 33 s; the document admits a 1.0 s time-base error in
    # its analog q' generator. Bar 1.5 s.
    assert abs(profile.t_peak_s - DOC_T_PEAK_S) < 1.5


# label -> bar on |relative residual|; measured +5.1 %, +30.9 %, +34.8 %, -8.0 %.
RESIDUAL_BARS = {
    "Example 1": 0.10,
    "Example 2": 0.35,
    "eq 20 second point": 0.40,
    "peak (eq 20)": 0.10,
}


@pytest.mark.parametrize("label", list(RESIDUAL_BARS))
def test_document_point_residuals(profile, label):
    res = {r.label: r for r in document_residuals().points}[label]
    assert abs(res.rel_error) < RESIDUAL_BARS[label]


def test_residuals_are_computed_from_the_profile(profile):
    res = document_residuals(profile)
    assert [r.label for r in res.points] == [d.label for d in DOC_POINTS]
    for r, d in zip(res.points, DOC_POINTS):
        assert r.t_s == d.t_s and r.q_doc_psf == d.q_psf
        assert r.q_model_psf == profile.at_time(d.t_s)[0]
        assert r.rel_error == pytest.approx(r.q_model_psf / d.q_psf - 1.0, rel=1e-12)
    assert res.peak_t_error_s == pytest.approx(profile.t_peak_s - DOC_T_PEAK_S)
    assert abs(res.peak_q_rel_error) < 1e-6


def test_peak_aligned_shift(profile):
    shift = peak_align_shift_s()
    shifted = ballistic_profile(time_shift_s=shift)
    assert shifted.t_peak_s == pytest.approx(DOC_T_PEAK_S, abs=1e-9)
    assert document_residuals(shifted).peak_t_error_s == pytest.approx(0.0, abs=1e-9)
    # Same physics on a moved clock.
    for t in (5.0, 20.0, 31.0, 40.0):
        assert shifted.at_time(t + shift) == pytest.approx(profile.at_time(t), rel=1e-12)
    # Before the vehicle reaches 300 kft on the shifted clock, the entry values are held.
    assert shifted.at_tick(0) == (profile.q_psf[0], profile.V_fps[0])
    assert shifted.t_ground_s == pytest.approx(profile.t_ground_s + shift)


def test_allen_eggers_cross_check(profile):
    # Local density scale height at the peak's altitude (isothermal stratosphere, ~20.9 kft).
    i = int(np.argmax(profile.q_psf))
    h = float(profile.h_ft[i])
    scale_height_ft = 1_000.0 / math.log(density_slug_ft3(h - 500.0) / density_slug_ft3(h + 500.0))
    q_ae = allen_eggers_q_peak_psf(
        profile.beta_lb_ft2, ENTRY_SPEED_FPS, math.radians(ENTRY_GAMMA_DEG), scale_height_ft
    )
    # Measured -3.6 % (Allen-Eggers neglects gravity and assumes one scale height); bar 5 %.
    assert q_ae / profile.q_psf_peak - 1.0 == pytest.approx(0.0, abs=0.05)
    # Allen-Eggers also says the speed at peak q' is V_E / sqrt(e).
    assert float(profile.V_fps[i]) == pytest.approx(ENTRY_SPEED_FPS / math.sqrt(math.e), rel=0.03)


# --- the integral of q' (eqs 18-23) -----------------------------------------------------


def test_gaussian_fit_integral_matches_eq_22():
    g = gaussian_fit_profile()
    assert q_integral(g, 0.0, g.duration_s) == pytest.approx(DOC_INTEGRAL_PSF_S, rel=5e-3)
    assert DOC_INTEGRAL_PSF_S == pytest.approx(8.14e5, rel=1e-3)


def test_gaussian_fit_values():
    g = gaussian_fit_profile()
    assert g.at_time(DOC_T_PEAK_S)[0] == pytest.approx(DOC_Q_PEAK_PSF, rel=1e-12)
    assert g.at_time(26.0)[0] == pytest.approx(19.56e3, rel=5e-3)  # the point eq 20 was fitted to
    assert g.at_time(20.0)[0] == pytest.approx(0.70e3, rel=0.01)  # far below Example 1's 2.65e3
    assert g.at_time(20.0)[1] == default_profile().at_time(20.0)[1]  # V from the ballistic run


def test_ballistic_integral_against_gaussian(profile):
    # 8.97e5 lb s/ft^2 from 300 kft to the ground, 10 % above the Gaussian over the same window.
    ball = q_integral(profile, 0.0, profile.duration_s)
    gauss = q_integral(gaussian_fit_profile(), 0.0, profile.duration_s)
    assert ball == pytest.approx(8.97e5, rel=5e-3)
    assert 1.05 < ball / gauss < 1.15


def test_q_integral_is_exact_for_the_tabulated_profile(profile):
    # Trapezoid over the knots == the integral of the piecewise-linear lookup, also over a
    # window whose ends fall between samples.
    # Reference: adaptive quadrature told where every knot is (exact on each linear piece).
    t0, t1 = 21.234, 37.891
    knots = profile.t_s[(profile.t_s > t0) & (profile.t_s < t1)]
    exact, _ = quad(lambda t: profile.at_time(t)[0], t0, t1, points=knots, limit=len(knots) + 50)
    assert q_integral(profile, t0, t1) == pytest.approx(exact, rel=1e-10)
    # On a knot-aligned window it is numpy's trapezoid over the stored samples.
    i, j = 500, 4000
    direct = float(np.trapezoid(profile.q_psf[i : j + 1], profile.t_s[i : j + 1]))
    window = q_integral(profile, float(profile.t_s[i]), float(profile.t_s[j]))
    assert window == pytest.approx(direct, rel=1e-10)


def test_q_integral_of_the_table_matches_the_trajectory(profile):
    # The 10 ms table against q' from the ODE's dense output: same integral to 1e-6.
    from plant_sim.rv_roll.entry_trajectory import _integrate

    sol = _integrate(profile.beta_lb_ft2)

    def q_dense(t):
        h, v, _ = sol.sol(t)
        return dynamic_pressure_psf(float(h), float(v))

    exact, _ = quad(q_dense, 0.0, profile.duration_s, limit=2000, points=[36.1, 32.07])
    assert q_integral(profile, 0.0, profile.duration_s) == pytest.approx(exact, rel=1e-6)


def test_flight_above_86km_is_irrelevant_to_the_integral(profile):
    # The atmosphere's fit above 86 km (282 kft) matters only for the first 2.1 s.
    t_86 = float(profile.t_s[profile.h_ft > 86_000.0 / 0.3048][-1])
    assert t_86 == pytest.approx(2.08, abs=0.02)
    share = q_integral(profile, 0.0, t_86) / q_integral(profile, 0.0, profile.duration_s)
    assert share < 1e-5


def test_q_integral_constant_profile():
    c = constant_profile(35e3, 20e3)
    assert q_integral(c, 2.0, 12.5) == pytest.approx(35e3 * 10.5, rel=1e-15)
    with pytest.raises(ValueError):
        q_integral(c, 3.0, 2.0)


# --- trajectory physics -----------------------------------------------------------------


def test_initial_state(profile):
    assert profile.t_s[0] == 0.0
    assert profile.h_ft[0] == ENTRY_ALTITUDE_FT
    assert profile.V_fps[0] == ENTRY_SPEED_FPS
    assert profile.gamma_rad[0] == pytest.approx(math.radians(ENTRY_GAMMA_DEG), abs=1e-15)


def test_altitude_decreases_monotonically(profile):
    assert np.all(np.diff(profile.h_ft) < 0.0)
    assert np.all(profile.gamma_rad < 0.0)


def test_time_to_ground(profile):
    # Ground at 47.41 s; the last sample is the last grid point before impact.
    assert profile.t_ground_s == pytest.approx(47.41, abs=0.01)
    assert 0.0 <= profile.t_ground_s - profile.duration_s < TABLE_DT_S
    last_h = float(profile.h_ft[-1])
    assert 0.0 <= last_h < float(profile.V_fps[-1]) * TABLE_DT_S
    assert float(profile.V_fps[-1]) == pytest.approx(2_640.0, rel=0.01)


def test_energy_without_drag():
    # beta = inf: no drag, so V^2/2 - mu/r is conserved and the speed only grows.
    p = ballistic_profile(math.inf)
    mu = G0_FPS2 * EARTH_RADIUS_FT**2
    r = EARTH_RADIUS_FT + p.h_ft
    energy = 0.5 * p.V_fps**2 - mu / r
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-9
    assert np.all(np.diff(p.V_fps) > 0.0)
    r0 = EARTH_RADIUS_FT + ENTRY_ALTITUDE_FT
    r_end = EARTH_RADIUS_FT + float(p.h_ft[-1])
    v_expected = math.sqrt(ENTRY_SPEED_FPS**2 + 2.0 * mu * (1.0 / r_end - 1.0 / r0))
    assert float(p.V_fps[-1]) == pytest.approx(v_expected, rel=1e-9)
    assert p.V_fps[-1] > ENTRY_SPEED_FPS


def test_drag_slows_the_vehicle(profile):
    i = int(np.argmax(profile.q_psf))
    assert profile.V_fps[i] < 0.7 * ENTRY_SPEED_FPS
    assert float(profile.V_fps[-1]) < float(profile.V_fps[i])


def test_q_is_consistent_with_state(profile):
    for i in (0, 1000, 3177, len(profile.t_s) - 1):
        h, v = float(profile.h_ft[i]), float(profile.V_fps[i])
        assert profile.q_psf[i] == pytest.approx(0.5 * density_slug_ft3(h) * v * v, rel=1e-12)


# --- lookup -------------------------------------------------------------------------------


def test_at_tick_equals_direct_interpolation(profile):
    rng = random.Random(20240611)
    ks = [rng.randrange(0, int(profile.duration_s / TICK_DT_S)) for _ in range(500)]
    ks += [0, 1, 9, 10, 11, 31_775, int(profile.duration_s / TICK_DT_S)]
    for k in ks:
        t = k * TICK_DT_S
        q, v = profile.at_tick(k)
        assert type(q) is float and type(v) is float
        assert q == pytest.approx(float(np.interp(t, profile.t_s, profile.q_psf)), rel=1e-10)
        assert v == pytest.approx(float(np.interp(t, profile.t_s, profile.V_fps)), rel=1e-10)


def test_at_tick_on_samples_returns_the_samples(profile):
    for j in (0, 7, 3177, 4000):
        q, v = profile.at_tick(10 * j)
        assert q == pytest.approx(float(profile.q_psf[j]), rel=1e-12)
        assert v == pytest.approx(float(profile.V_fps[j]), rel=1e-12)


def test_at_tick_past_the_end_holds_ground_values(profile):
    k_end = int(profile.duration_s / TICK_DT_S) + 5_000
    assert profile.at_tick(k_end) == (profile.q_psf[-1], profile.V_fps[-1])


def test_other_tick_rate():
    p2 = ballistic_profile(tick_dt_s=0.002)
    base = default_profile()
    for k in (0, 3, 12_345, 15_887):
        assert p2.at_tick(k) == pytest.approx(base.at_time(0.002 * k), rel=1e-12)


def test_interpolation_error_against_the_trajectory(profile):
    # Midpoints of the 10 ms grid against the ODE: measured max 6.4 lb/ft^2 at the
    # tropopause kink (32.07 s), 0.06 lb/ft^2 where q' is smooth. Bar 10 lb/ft^2 (1.3e-4 of peak).
    from plant_sim.rv_roll.entry_trajectory import _integrate

    sol = _integrate(profile.beta_lb_ft2)
    tm = profile.t_s[:-1] + 0.5 * TABLE_DT_S
    y = sol.sol(tm)
    q_true = np.array([dynamic_pressure_psf(h, v) for h, v in zip(y[0], y[1])])
    q_tab = np.array([profile.at_time(float(t))[0] for t in tm])
    err = np.abs(q_tab - q_true)
    assert err.max() < 10.0
    away_from_layers = (tm > 33.0) & (tm < 40.0)
    assert err[away_from_layers].max() < 0.5


# --- data objects --------------------------------------------------------------------------


def test_entry_profile_is_frozen(profile):
    with pytest.raises(dataclasses.FrozenInstanceError):
        profile.beta_lb_ft2 = 1.0
    with pytest.raises(ValueError):
        profile.q_psf[0] = 0.0


def test_default_profile_is_cached():
    assert default_profile() is default_profile()


def test_entry_profile_validates_grid():
    t = np.array([0.0, 0.01, 0.03])
    ones = np.ones(3)
    with pytest.raises(ValueError):
        EntryProfile("bad", 1.0, 0.03, TABLE_DT_S, TICK_DT_S, t, ones, ones, ones, ones)


def test_constant_profile_any_duration():
    c = constant_profile(60e3, 18e3, duration_s=1e6)
    assert isinstance(c, ConstantProfile)
    assert c.duration_s == 1e6 and c.q_psf_peak == 60e3
    assert c.at_tick(0) == (60e3, 18e3)
    assert c.at_tick(10**9) == (60e3, 18e3)
    assert c.at_time(123.4) == (60e3, 18e3)
    assert constant_profile(1.0, 2.0).duration_s == math.inf
    with pytest.raises(ValueError):
        constant_profile(1.0, 2.0, duration_s=0.0)


def test_profiles_share_the_interface(profile):
    for p in (profile, gaussian_fit_profile(), constant_profile(1e4, 2e4, 10.0)):
        q, v = p.at_tick(100)
        assert isinstance(q, float) and isinstance(v, float)
        assert p.tick_dt_s == TICK_DT_S
        assert p.duration_s > 0.0 and p.q_psf_peak > 0.0
        knots = p.knot_times_s(1.0, 2.0)
        assert knots[0] == 1.0 and knots[-1] == 2.0
