"""Seed 003 plant: 6-DOF integration order, a ballistic entry against an independent
point-mass integration and energy balance, elevon servos (Table 7-1), sensors, settings."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from plant_sim.atmosphere import density_slug_ft3
from plant_sim.mrv.actuators import ElevonServos
from plant_sim.mrv.aero import cone_coefficients
from plant_sim.mrv.model import MrvPlant, dcm_to_quat, quat_to_dcm
from plant_sim.mrv.params import (EARTH_RADIUS_FT, GEOMETRY, MASS, MU_EARTH_FT3_S2,
                                  SENSOR_SCALES, pitot_cp_max)
from plant_sim.mrv.sensors import SIGNALS, Sensors
from plant_sim.mrv.settings import MrvSettings
from plant_sim.settings import SettingError


def test_initial_state_is_the_document_entry():
    # section 7: 300,000 ft, 12,500 ft/s, flight path -15 deg, roll = alpha = beta = 0
    t = MrvPlant().truth()
    assert t.h_ft == pytest.approx(300_000.0, abs=1e-6)
    assert t.speed_fps == pytest.approx(12_500.0, rel=1e-12)
    assert math.degrees(t.gamma_rad) == pytest.approx(-15.0, abs=1e-9)
    assert math.degrees(t.theta_rad) == pytest.approx(-15.0, abs=1e-9)
    for angle in (t.phi_rad, t.alpha_rad, t.beta_rad, t.p_rad_s, t.q_rad_s, t.r_rad_s):
        assert abs(angle) < 1e-12
    # the DCM is orthonormal and its third row is the down direction in body axes
    c = np.array(t.c_bn)
    np.testing.assert_allclose(c @ c.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(c[2], [math.sin(math.radians(15.0)), 0.0,
                                      math.cos(math.radians(15.0))], atol=1e-14)


def test_quaternion_dcm_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q = q if q[0] >= 0 else -q
        np.testing.assert_allclose(dcm_to_quat(quat_to_dcm(*q)), q, atol=1e-14)


def _manoeuvring_state():
    # 100 kft, 10 kft/s, aT = 2 deg at phia = 30 deg, rates (0.3, 0.03, -0.02) rad/s: over
    # the 0.5 s run aT stays below theta_c = 5 deg, where the model is smooth (the cone's
    # shadow boundary and the leeward shielding, only C1, would cap the order)
    y = MrvPlant.initial_state(100_000.0, 10_000.0, math.radians(-5.0))
    c = quat_to_dcm(*y[6:10])
    a_t, phi_a = math.radians(2.0), math.radians(30.0)
    vb = 10_000.0 * np.array([math.cos(a_t), math.sin(a_t) * math.sin(phi_a),
                              math.sin(a_t) * math.cos(phi_a)])
    y[3:6] = list(np.array(c) @ vb)
    y[10:13] = [0.3, 0.03, -0.02]
    return y


def test_rk4_fourth_order_on_step_halving():
    # Halving the step divides the RK4 global error by 2^4 = 16 (fixed elevons, 0.5 s of a
    # manoeuvring vehicle): successive differences of the end state at 10 ... 1.25 ms shrink
    # by ~16.
    plant = MrvPlant()
    elevons = (0.05, -0.02, 0.03, 0.01)

    def end_state(dt):
        y = _manoeuvring_state()
        for _ in range(round(0.5 / dt)):
            y = plant.rk4(y, elevons, dt)
        return np.array(y)

    ys = [end_state(dt) for dt in (0.01, 0.005, 0.0025, 0.00125)]
    for group in (slice(3, 6), slice(6, 10), slice(10, 13)):  # velocity, quaternion, rates
        d1 = np.linalg.norm(ys[0][group] - ys[1][group])
        d2 = np.linalg.norm(ys[1][group] - ys[2][group])
        d3 = np.linalg.norm(ys[2][group] - ys[3][group])
        assert 12.0 < d1 / d2 < 20.0
        assert 12.0 < d2 / d3 < 20.0
    # at ~1 ms the rate error is far below any sensor LSB (2^-12 rad/s)
    assert np.linalg.norm(ys[2][10:13] - ys[3][10:13]) * 16 / 15 < 1e-6


def _point_mass(h_end_ft):
    """Independent oracle: point mass (no lift) over the same spherical Earth, drag
    qbar S (CA0 + cone CA at zero alpha), DOP853 to the altitude ``h_end_ft``."""
    ca = cone_coefficients(0.0, GEOMETRY.cone_half_angle_rad, pitot_cp_max(8.0))[1] + GEOMETRY.ca0
    drag_per_q = ca * GEOMETRY.s_ref_ft2 / MASS.mass_slug

    def rhs(t, y):
        h, v, g = y
        r = EARTH_RADIUS_FT + h
        grav = MU_EARTH_FT3_S2 / r**2
        q = 0.5 * density_slug_ft3(max(h, 0.0)) * v * v  # the solver may step past the ground
        return [v * math.sin(g), -q * drag_per_q - grav * math.sin(g),
                (v / r - grav / v) * math.cos(g)]

    def event(t, y):
        return y[0] - h_end_ft

    event.terminal = True
    sol = solve_ivp(rhs, (0.0, 500.0), [300_000.0, 12_500.0, math.radians(-15.0)],
                    method="DOP853", rtol=1e-10, atol=1e-8, events=event)
    t_end = sol.t_events[0][0]
    h, v, g = sol.y_events[0][0]
    q = 0.5 * np.array([density_slug_ft3(max(x, 0.0)) for x in sol.y[0]]) * sol.y[1] ** 2
    return t_end, v, 0.5 * density_slug_ft3(h) * v * v, float(np.max(q)), sol


def test_ballistic_entry_is_physical():
    # Uncontrolled entry (elevons at zero) from the section 7 start with the CG at 68 % (the
    # stable case: at 69 % the vehicle is neutral at zero alpha and diverges beyond 5 deg, as
    # the document says) to the ground: energy balance, small alpha, and the point-mass
    # oracle's speed, time and dynamic pressure at 40 kft and at the peak. With
    # W / (CD S) = 7,100 psf the peak is at impact (Allen-Eggers' peak density
    # beta sin|gamma| / (g H) exceeds sea level).
    plant = MrvPlant(MrvSettings.from_overrides({"vehicle.cg_frac": 0.68}), dt_s=0.004)
    zero = (0.0, 0.0, 0.0, 0.0)
    e0 = plant.truth().energy_ft2_s2
    work = 0.0
    power_prev = 0.0
    q_peak = 0.0
    alpha_max = 0.0
    at_40 = None
    while True:
        t = plant.truth()
        (fx, fy, fz), _, _, _ = plant.loads(plant.state, zero)
        power = (fx * t.u_fps + fy * t.v_fps + fz * t.w_fps) / MASS.mass_slug
        if t.t_s > 0.0:
            work += 0.5 * (power + power_prev) * plant.dt_s
        power_prev = power
        # energy changes only by the aerodynamic work (trapezoid of F.V / m)
        assert t.energy_ft2_s2 - e0 == pytest.approx(work, abs=1.0)
        q_peak = max(q_peak, t.qbar_psf)
        alpha_max = max(alpha_max, t.alpha_t_rad)
        if at_40 is None and t.h_ft < 40_000.0:
            at_40 = t
        if t.h_ft < 0.0:
            break
        plant.step(zero)
    t_ref, v_ref, q_ref, _, _ = _point_mass(at_40.h_ft)
    assert e0 - t.energy_ft2_s2 > 1e7  # the check above is not vacuous: 12e6 ft^2/s^2 lost
    assert math.degrees(alpha_max) < 2.0
    assert at_40.t_s == pytest.approx(t_ref, abs=0.05)
    assert at_40.speed_fps == pytest.approx(v_ref, rel=2e-3)
    assert at_40.qbar_psf == pytest.approx(q_ref, rel=5e-3)
    _, _, _, q_peak_ref, _ = _point_mass(0.0)
    assert q_peak == pytest.approx(q_peak_ref, rel=1e-2)
    assert q_peak == pytest.approx(t.qbar_psf, rel=2e-3)  # at impact: 95,000 psf


def _second_order_step(t, wn, zeta):
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    return 1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def test_servo_small_signal_is_the_table_7_1_second_order():
    # Table 7-1: 20 Hz, zeta 0.707; a 0.5 deg step stays below the 200 deg/s slew limit
    dt = 0.001
    servos = ElevonServos(20.0, 0.707, 20.0, 200.0, dt)
    step = math.radians(0.5)
    out = [servos.step((step, -step, 0.0, 2 * step))[:] for _ in range(200)]
    t = dt * np.arange(1, 201)
    expected = step * _second_order_step(t, 2 * math.pi * 20.0, 0.707)
    np.testing.assert_allclose([o[0] for o in out], expected, atol=1e-12)
    np.testing.assert_allclose([o[1] for o in out], -expected, atol=1e-12)
    np.testing.assert_allclose([o[3] for o in out], 2 * expected, atol=1e-12)


def test_servo_rate_and_position_limits():
    dt = 0.001
    servos = ElevonServos(20.0, 0.707, 20.0, 200.0, dt)
    angles = [servos.step((math.radians(15.0), math.radians(40.0), 0.0, 0.0))[:]
              for _ in range(300)]
    right = np.degrees([a[0] for a in angles])
    left = np.degrees([a[1] for a in angles])
    # slew at exactly 200 deg/s (0.2 deg per ms) while rate limited, never faster
    assert np.max(np.abs(np.diff(right))) == pytest.approx(0.2, rel=1e-9)
    assert np.sum(np.isclose(np.diff(right), 0.2)) > 40
    # the 40 deg command is clipped at the 20 deg stop; no overshoot beyond it
    assert np.max(left) == pytest.approx(20.0, abs=1e-12)
    assert right[-1] == pytest.approx(15.0, abs=1e-3)
    assert servos.saturated[1] and not servos.saturated[0]


def test_sensors_quantise_to_their_lsb_and_noise_is_seeded():
    plant = MrvPlant()
    plant.state[10:13] = [0.1234567, -0.02, 0.3]
    truth = plant.truth()
    exact = Sensors(noise=False)
    raw = exact.measure(truth)
    assert set(raw) == {s[0] for s in SIGNALS}
    assert all(isinstance(v, int) for v in raw.values())
    phys = exact.decode(raw)
    assert abs(phys["p_rad_s"] - 0.1234567) <= SENSOR_SCALES.rate_rad_s / 2
    assert abs(phys["c31"] - truth.c_bn[2][0]) <= SENSOR_SCALES.dcm / 2
    assert abs(phys["h_ft"] - truth.h_ft) <= SENSOR_SCALES.h_ft / 2
    assert abs(phys["qbar_psf"] - truth.qbar_psf) <= SENSOR_SCALES.qbar_psf / 2
    noisy_a = [Sensors(noise=True, seed=7).measure(truth) for _ in range(2)]
    assert noisy_a[0] == noisy_a[1]
    assert Sensors(noise=True, seed=8).measure(truth) != noisy_a[0]
    assert noisy_a[0] != raw


def test_settings_keys_and_refusals():
    s = MrvSettings.from_overrides({"vehicle.cg_frac": 0.70, "actuator.wn_hz": 10})
    assert s.vehicle_cg_frac == 0.70 and s.actuator_wn_hz == 10.0
    assert s.entry_v_fps == 12_500.0 and s.actuator_rate_deg_s == 200.0
    for key in ("vehicle.cg_frac", "aero.scale_cn", "aero.scale_cm", "aero.scale_ctrl",
                "actuator.wn_hz", "actuator.zeta", "actuator.limit_deg", "actuator.rate_deg_s",
                "entry.h_ft", "entry.v_fps", "entry.gamma_deg", "run.duration_s"):
        assert key in s.as_dict()
    with pytest.raises(SettingError):
        MrvSettings.from_overrides({"vehicle.cg_frac": 0.9})
    with pytest.raises(SettingError):
        MrvSettings.from_overrides({"vehicle.mass": 1.0})


@pytest.mark.parametrize("heading_deg", [90.0, 250.0, 359.999])
def test_heading_output_is_a_wrapped_bam16(heading_deg):
    # INS_C33.PSI: the heading psi = atan2(c21, c11) of C_b^n as a 16-bit angle in [0, 2 pi),
    # 2^-16 turn per count; the entry flies east (90 deg: 16384 counts); 250 deg (truth psi
    # -110 deg) is 45,511 counts; 359.999 deg rounds to 65536 and wraps to 0
    plant = MrvPlant()
    plant.state = MrvPlant.initial_state(300_000.0, 12_500.0, math.radians(-15.0), math.radians(heading_deg))
    truth = plant.truth()
    raw = Sensors(noise=False).measure(truth)["psi"]
    assert raw == round(heading_deg / 360.0 * 65536) % 65536
    assert 0 <= raw < 65536
    assert math.degrees(truth.psi_rad) % 360.0 == pytest.approx(heading_deg, abs=1e-9)
