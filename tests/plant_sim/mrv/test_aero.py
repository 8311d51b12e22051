"""Seed 003 analytic aero model: the cone closed form against two independent integrations,
the neutral point and stability of the design notes (section 2), symmetry, trim."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from plant_sim.mrv.aero import (AeroModel, cm_alpha, cone_coefficients, neutral_point_frac,
                                velocity_direction)
from plant_sim.mrv.params import GEOMETRY, pitot_cp_max
from plant_sim.mrv.trim import deflections, moments, trim

THETA_C = GEOMETRY.cone_half_angle_rad
CP_MAX = pitot_cp_max(8.0)
DEG = math.pi / 180.0


def test_pitot_cp_max_at_mach_8():
    # notes section 2: Cp_max = 1.8274 (Rayleigh pitot, M 8, gamma 1.4); limit 1.839 at M -> inf
    assert CP_MAX == pytest.approx(1.8274, abs=5e-5)
    assert pitot_cp_max(1e4) == pytest.approx(1.839, abs=5e-4)


@pytest.mark.parametrize("alpha_deg", [0.0, 2.0, 5.0, 5.5, 10.0, 17.0, 30.0])
def test_cone_closed_form_against_azimuth_quadrature(alpha_deg):
    # The surface integral reduced to one azimuth integral, done numerically (adaptive
    # quadrature of the clipped integrand, no shadow angle given): CN = Cp_max / (pi tan tc)
    # int_0^pi max(0, a + b cos phi)^2 cos phi dphi, CA = Cp_max / pi int_0^pi max(0, .)^2.
    a_t = alpha_deg * DEG
    a = math.sin(THETA_C) * math.cos(a_t)
    b = math.cos(THETA_C) * math.sin(a_t)

    def cp(phi):
        return max(0.0, a + b * math.cos(phi)) ** 2

    cn_q = CP_MAX / (math.pi * math.tan(THETA_C)) * quad(lambda f: cp(f) * math.cos(f), 0.0,
                                                          math.pi, epsabs=1e-13, limit=200)[0]
    ca_q = CP_MAX / math.pi * quad(cp, 0.0, math.pi, epsabs=1e-13, limit=200)[0]
    cn, ca = cone_coefficients(a_t, THETA_C, CP_MAX)
    assert cn == pytest.approx(cn_q, abs=1e-6)
    assert ca == pytest.approx(ca_q, abs=1e-6)


def _faceted_cone(alpha_t, n_az=1440):
    """Independent Newtonian solver: the cone as n_az flat triangles apex-base, each with its
    own normal (cross product), area and centroid, Cp = Cp_max max(0, n.V)^2 on each; returns
    (CN, CA, transverse moment about the apex / (S l)) for phi_a = 0 (flow in the x-z plane,
    body x towards the apex)."""
    length = GEOMETRY.cone_length_ft
    rb = GEOMETRY.base_radius_ft
    phi = np.linspace(0.0, 2.0 * np.pi, n_az + 1)
    # apex at the origin, x pointing aft (station), base ring at x = l
    p0 = np.zeros((n_az, 3))
    p1 = np.stack([np.full(n_az, length), rb * np.cos(phi[:-1]), rb * np.sin(phi[:-1])], 1)
    p2 = np.stack([np.full(n_az, length), rb * np.cos(phi[1:]), rb * np.sin(phi[1:])], 1)
    nvec = np.cross(p2 - p0, p1 - p0)  # outward for this ordering (checked below)
    area = 0.5 * np.linalg.norm(nvec, axis=1)
    n = nvec / (2.0 * area)[:, None]
    assert np.all(n[:, 0] < 0.0)  # outward normals face the apex side (-station)
    centroid = (p0 + p1 + p2) / 3.0
    # body moving apex-first: velocity towards -station, cross-flow along +z (alpha_t > 0)
    vel = np.array([-math.cos(alpha_t), 0.0, math.sin(alpha_t)])
    cp = CP_MAX * np.clip(n @ vel, 0.0, None) ** 2
    force = -(cp * area)[:, None] * n  # / qbar
    s_ref = math.pi * rb * rb
    total = force.sum(0) / s_ref
    moment_y = np.sum(centroid[:, 2] * force[:, 0] - centroid[:, 0] * force[:, 2]) / (s_ref * length)
    return -total[2], total[0], moment_y


@pytest.mark.parametrize("alpha_deg", [0.0, 3.0, 5.0, 8.0, 15.0, 22.5])
def test_cone_closed_form_against_faceted_newtonian_solver(alpha_deg):
    a_t = alpha_deg * DEG
    cn_f, ca_f, m_f = _faceted_cone(a_t)
    cn, ca = cone_coefficients(a_t, THETA_C, CP_MAX)
    # faceting error ~ (pi / n_az)^2 / 6 relative: 1e-6 at 1440 facets
    assert cn == pytest.approx(cn_f, abs=2e-5)
    assert ca == pytest.approx(ca_f, abs=2e-5)
    # the transverse force crosses the axis at 2/3 l / cos^2(theta_c) (Geometry): the faceted
    # moment about the apex, axial-force arms included, equals CN x that station / l
    station = GEOMETRY.cone_cp_station_ft / GEOMETRY.cone_length_ft
    assert m_f == pytest.approx(cn * station, abs=2e-5)


def test_normal_force_slope_and_control_effectiveness_at_zero_alpha():
    # notes section 2: CN_alpha(0) = 2.47 /rad; g_a diagonal at aT = 0 per rad: roll -0.0379,
    # pitch -0.0868, yaw +0.0868 (closed forms: 4/M (A/S) r/L and 4/M (A/S) 2 x_arm / L)
    model = AeroModel(0.69)
    h = 1e-6
    cn_alpha = -(model.static(h, 0.0)[2] - model.static(-h, 0.0)[2]) / (2 * h)
    # cone Cp_max cos^2(theta_c) plus four horizontal plates of 4/M A/S each
    assert cn_alpha == pytest.approx(CP_MAX * math.cos(THETA_C) ** 2 + 4 * 0.5 * 1.776 / 5.410,
                                     rel=1e-3)
    assert cn_alpha == pytest.approx(2.47, abs=0.005)
    base = moments(model, 0.0, 0.0, (0.0, 0.0, 0.0))
    g = [[(m - b) / h for m, b in zip(moments(model, 0.0, 0.0, [h * (j == k) for k in range(3)]),
                                      base)] for j in range(3)]
    assert g[0][0] == pytest.approx(-0.0379, abs=1e-4)
    assert g[1][1] == pytest.approx(-0.0868, abs=1e-4)
    assert g[2][2] == pytest.approx(0.0868, abs=1e-4)


def test_neutral_point_at_69_percent():
    # notes section 2 [N]: NP / l_v at phi_a = 0: 0.6900 (0 deg), 0.6907 (5), 0.6813 (8),
    # 0.6750 (10), 0.6697 (12), 0.6633 (15), 0.6555 (20); brief: 0.690 +- 0.0005 at zero alpha
    model = AeroModel(0.69)
    expected = {0: 0.6900, 5: 0.6907, 8: 0.6813, 10: 0.6750, 12: 0.6697, 15: 0.6633, 20: 0.6555}
    for alpha_deg, value in expected.items():
        assert neutral_point_frac(model, alpha_deg * DEG, 0.0) == pytest.approx(value, abs=5e-4)
    # it moves forward with alpha on [6, 22.5] deg for every aero roll of a quarter turn
    # (notes), except where the leeward shielding saturates (3 theta_c = 15 deg): its onset
    # slope, which had moved the NP forward, vanishes there and the NP steps back aft by
    # 9e-5 of the length at phi_a = 45 deg (14.5 -> 15 deg); allowed: 1.5e-4
    alphas = np.arange(6.0, 22.51, 0.5) * DEG
    for phi_deg in np.arange(0.0, 90.1, 11.25):
        nps = np.array([neutral_point_frac(model, a, phi_deg * DEG) for a in alphas])
        assert np.all(np.diff(nps) < 1.5e-4), phi_deg
        assert np.all(np.diff(nps)[alphas[1:] < 14.0 * DEG] < 0.0), phi_deg
        assert np.all(nps[1:] < nps[0]) and nps[-1] < nps[0] - 0.02, phi_deg


def test_stability_at_68_and_70_percent():
    # section 8: "with the 70% center of gravity the vehicle is aerodynamically unstable at all
    # angles of attack"; 68 % "significantly more stable": notes: stable to ~8 deg
    unstable, stable = AeroModel(0.70), AeroModel(0.68)
    for phi_deg in np.arange(0.0, 90.1, 11.25):
        for a_deg in np.arange(0.0, 22.51, 0.75):
            assert cm_alpha(unstable, a_deg * DEG, phi_deg * DEG) > 0.0
        for a_deg in np.arange(0.0, 7.01, 0.5):
            assert cm_alpha(stable, a_deg * DEG, phi_deg * DEG) < 0.0
    assert cm_alpha(stable, 8.0 * DEG, 0.0) < 0.0
    assert cm_alpha(stable, 12.0 * DEG, 0.0) > 0.0


def _rotate90(vec):
    """Rotation by +90 deg about x: e_y -> e_z, e_z -> -e_y."""
    x, y, z = vec
    return x, -z, y


@pytest.mark.parametrize("seed", range(5))
def test_four_fold_rotation_symmetry(seed):
    # Rolling the body by 90 deg moves right -> bottom -> left -> top -> right; a plate's
    # force does not depend on the sign of its normal, so the rotated elevon set is
    # (d_r, d_l, d_t, d_b)' = (d_t, d_b, -d_l, -d_r); forces, moments and rates rotate.
    rng = np.random.default_rng(seed)
    model = AeroModel(0.69, damping=True)
    vel = (1.0e4, *rng.uniform(-2500.0, 2500.0, 2))
    rates = tuple(rng.uniform(-2.0, 2.0, 3))
    d_r, d_l, d_t, d_b = rng.uniform(-0.3, 0.3, 4)
    c = model.coefficients(*vel, *rates, d_r, d_l, d_t, d_b)
    c_rot = model.coefficients(*_rotate90(vel), *_rotate90(rates), d_t, d_b, -d_l, -d_r)
    np.testing.assert_allclose(c_rot[:3], _rotate90(c[:3]), atol=1e-13)
    np.testing.assert_allclose(c_rot[3:], _rotate90(c[3:]), atol=1e-13)


@pytest.mark.parametrize("seed", range(5))
def test_mirror_symmetry(seed):
    # Reflection y -> -y swaps right and left; top/bottom normals (e_y) flip, so their
    # deflections change sign; rates and moments are axial vectors: (p, q, r) -> (-p, q, -r).
    rng = np.random.default_rng(100 + seed)
    model = AeroModel(0.69, damping=True)
    u, v, w = 1.0e4, *rng.uniform(-2500.0, 2500.0, 2)
    p, q, r = rng.uniform(-2.0, 2.0, 3)
    d_r, d_l, d_t, d_b = rng.uniform(-0.3, 0.3, 4)
    c = model.coefficients(u, v, w, p, q, r, d_r, d_l, d_t, d_b)
    cm = model.coefficients(u, -v, w, -p, q, -r, d_l, d_r, -d_t, -d_b)
    np.testing.assert_allclose(cm, (c[0], -c[1], c[2], -c[3], c[4], -c[5]), atol=1e-13)


def test_trim_within_15_deg_to_15_deg_alpha():
    # brief / notes section 2: trim exists with |d_i| <= 15 deg for aT <= 15 deg at 68/69/70 %;
    # worst |d_i| (notes [N]): 1.9 (68 %), 6.3 (69 %), 12.5 deg (70 %); a quarter turn of
    # aero roll covers all by the symmetry tests above
    worst_expected = {0.68: 1.9, 0.69: 6.3, 0.70: 12.5}
    for cg, expected in worst_expected.items():
        model = AeroModel(cg)
        worst = 0.0
        for a_deg in np.linspace(0.0, 15.0, 11):
            for phi_deg in np.arange(0.0, 90.1, 11.25):
                u = trim(model, a_deg * DEG, phi_deg * DEG)
                worst = max(worst, max(abs(d) for d in deflections(*u)))
        assert worst <= 15.0 * DEG
        assert worst / DEG == pytest.approx(expected, abs=0.4)


def test_trim_pitch_deflection_at_69_percent():
    # notes section 2 [N]: trim pitch deflection at 69 %: 1.0 deg at 9.8, 4.4 at 14.1,
    # 8.2 at 16.9 deg (pitch plane); a pure pitch trim needs no roll or yaw
    model = AeroModel(0.69)
    for a_deg, dy_deg in ((9.8, 1.0), (14.1, 4.4), (16.9, 8.2)):
        dx, dy, dz = trim(model, a_deg * DEG, 0.0)
        assert dy / DEG == pytest.approx(dy_deg, abs=0.1)
        assert abs(dx) < 1e-9 and abs(dz) < 1e-9
        assert max(abs(m) for m in moments(model, a_deg * DEG, 0.0, (dx, dy, dz))) < 1e-12


def test_shielding_gives_induced_roll_at_high_alpha_only():
    # section 8: "induced roll moments and roll-yaw coupling at high angles of attack"
    model = AeroModel(0.69)
    assert abs(model.static(4.0 * DEG, 22.5 * DEG)[3]) < 1e-15
    assert abs(model.static(15.0 * DEG, 22.5 * DEG)[3]) > 1e-4
    # no induced roll in the symmetry planes of the cross (0 and 45 deg)
    for phi_deg in (0.0, 45.0, 90.0):
        assert abs(model.static(15.0 * DEG, phi_deg * DEG)[3]) < 1e-15


def test_damping_coefficients_and_sign():
    # notes section 2: cone strip theory Cm_q ~ -0.19, plates ~ -0.07 (per q L / 2V)
    model = AeroModel(0.69, damping=True)
    assert model.cone_cm_q == pytest.approx(-0.19, abs=0.005)
    assert model.plate_cm_q == pytest.approx(-0.07, abs=0.005)
    speed = 1.0e4
    q = 0.1
    u, v, w = (speed * x for x in velocity_direction(0.0, 0.0))
    cm_q = model.coefficients(u, v, w, 0.0, q, 0.0, 0, 0, 0, 0)[4] / (q * 16.5 / (2 * speed))
    assert cm_q == pytest.approx(model.cone_cm_q + model.plate_cm_q, rel=1e-9)
    assert model.coefficients(u, v, w, 1.0, 0.0, 0.0, 0, 0, 0, 0)[3] < 0.0  # roll damping


def test_model_errors_scale_their_parts():
    base = AeroModel(0.69)
    a_t, phi = 12.0 * DEG, 30.0 * DEG
    d = (0.05, 0.02, -0.03, 0.04)
    c0 = base.static(a_t, phi)
    cd = base.static(a_t, phi, *d)
    for key, idx in (("scale_cn", (1, 2)), ("scale_cm", (3, 4, 5))):
        scaled = AeroModel(0.69, **{key: 1.3}).static(a_t, phi)
        for i in idx:
            assert scaled[i] == pytest.approx(1.3 * c0[i], rel=1e-12)
    ctrl = AeroModel(0.69, scale_ctrl=0.7).static(a_t, phi, *d)
    for i in range(6):
        assert ctrl[i] == pytest.approx(c0[i] + 0.7 * (cd[i] - c0[i]), abs=1e-14)
