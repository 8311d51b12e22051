"""Seed 003 float reference controller: table lookup, the exact kinematics (4-33..4-37) against
the 6-DOF plant, and the fast-loop inversion against the plant's angular acceleration."""

import math

import numpy as np
import pytest

import fsw.apps.mrv.coefficients as coeffs
from plant_sim.mrv.aero import AeroModel
from plant_sim.mrv.model import MrvPlant, dcm_to_quat, quat_to_dcm
from plant_sim.mrv.params import MASS, MU_EARTH_FT3_S2
from plant_sim.mrv.sensors import Sensors
from tools.mrv import tables as T
from tools.mrv.reference import (DIReference, Measurement, TableLookup, euler_alpha_beta,
                                 kinematics)

DEG = math.pi / 180.0


def _plant_at(alpha_t, phi_a, rates, h_ft=80_000.0, v_fps=9_000.0, roll_deg=20.0, cg=0.69,
              damping=True):
    """A plant in a given flow state: body velocity at (alpha_t, phi_a), banked roll_deg."""
    plant = MrvPlant()
    plant.aero = AeroModel(cg, damping=damping)
    y = MrvPlant.initial_state(h_ft, v_fps, math.radians(-3.0))
    c = np.array(quat_to_dcm(*y[6:10]))
    cr, sr = math.cos(roll_deg * DEG), math.sin(roll_deg * DEG)
    rot = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])  # roll the body about x
    c = c @ rot
    y[6:10] = list(dcm_to_quat(c.tolist()))
    vb = v_fps * np.array([math.cos(alpha_t), math.sin(alpha_t) * math.sin(phi_a),
                           math.sin(alpha_t) * math.cos(phi_a)])
    y[3:6] = list(c @ vb)
    y[10:13] = list(rates)
    plant.state = y
    return plant


def test_lookup_reproduces_nodes_and_the_tool_bilinear():
    lookup = TableLookup()
    ts_deq = {}
    for k, f in enumerate(coeffs.FIELDS):
        ts_deq[f] = np.array(coeffs.DATA[k], float).reshape(17, 64) * 2.0 ** -coeffs.EXPONENTS[k]
    rng = np.random.default_rng(4)
    for _ in range(30):
        a, p = rng.uniform(0, 22.5) * DEG, rng.uniform(-180, 540) * DEG
        got = lookup(a, p)
        for f in ("daatk_ref", "n_yx", "cfbz_aoatk", "rg_x"):
            assert got[lookup.index[f]] == pytest.approx(T.bilinear(ts_deq[f], a, p), rel=1e-12,
                                                         abs=1e-15)
    i, j = 5, 17
    node = lookup(T.alpha_t_nodes_rad()[i], T.phi_a_nodes_rad()[j])
    assert node[lookup.index["dasds_ref"]] == ts_deq["dasds_ref"][i, j]


def test_exact_kinematics_against_the_plant():
    # (4-33..4-37) with the plant's true aero force and local gravity against the rates of
    # phi, alpha, beta from the 6-DOF plant (central difference over +-0.1 ms). The equations
    # neglect the navigation frame's transport rate V / (R + h) (4e-4 rad/s here): tolerance
    # 1e-3 rad/s on rates of order 0.3 rad/s.
    for alpha_t, phi_a, rates in ((6 * DEG, 30 * DEG, (0.3, 0.1, -0.2)),
                                  (12 * DEG, -70 * DEG, (-0.2, 0.25, 0.1))):
        plant = _plant_at(alpha_t, phi_a, rates)
        y0 = list(plant.state)
        m = Measurement.from_truth(plant.truth())
        zero = (0.0, 0.0, 0.0, 0.0)
        (fx, fy, fz), _, _, _ = plant.loads(y0, zero)
        r = math.sqrt(sum(v * v for v in y0[:3]))
        g = MU_EARTH_FT3_S2 / r**2
        a, b = kinematics(m, np.array([fx, fy, fz]) / MASS.mass_slug, g)
        predicted = a + b @ np.array(rates)
        h = 1e-4
        ends = []
        for sign in (1, -1):
            plant.state = list(y0)
            plant.state = plant.rk4(plant.state, zero, sign * h)
            ends.append(np.array(euler_alpha_beta(Measurement.from_truth(plant.truth()))))
        measured = (ends[0] - ends[1]) / (2 * h)
        np.testing.assert_allclose(predicted, measured, atol=1e-3)
        assert np.max(np.abs(measured)) > 0.1  # the check is not vacuous


def test_fast_loop_inverts_the_plant_at_a_node():
    # At a table node the fast loop's elevons, applied to the plant (same aero at 69 %, no
    # damping: the controller's model (4-4)), give the commanded first-order rate response
    # w' = K (w_c - w) (4-10): the linearisation about trim and the gyroscopic term are the
    # only differences (a few % of the commanded acceleration).
    for i, j in ((6, 2), (9, 13), (3, 40)):
        alpha_t, phi_a = T.alpha_t_nodes_rad()[i], T.phi_a_nodes_rad()[j]
        rates = (0.2, -0.1, 0.05)
        plant = _plant_at(alpha_t, phi_a, rates, damping=False)
        ctrl = DIReference()
        ctrl.w_cmd = np.array([0.0, 0.05, -0.05])
        m = Measurement.from_truth(plant.truth())
        d = tuple(ctrl.fast(m))
        assert not ctrl.saturated
        wdot = np.array(plant.derivatives(plant.state, d)[10:13])
        wanted = ctrl.cfg.k_rate * (ctrl.w_cmd - np.array(rates))
        np.testing.assert_allclose(wdot, wanted, rtol=0.03, atol=0.03 * np.max(np.abs(wanted)))


def test_guidance_limits_and_level_flight_command():
    # section 7: |alpha_c| <= 10 deg; with both angles from the guidance the total angle is
    # limited (in a 45 deg bank the demand splits evenly between alpha and beta)
    ctrl = DIReference()
    plant = _plant_at(2 * DEG, 0.0, (0.0, 0.0, 0.0), roll_deg=45.0)
    m = Measurement.from_truth(plant.truth())
    m.h_ft -= 20_000.0  # far below the commanded altitude: the guidance pulls hard
    ctrl.guidance(m, phi_cmd=45 * DEG)
    phi_c, alpha_c, beta_c = ctrl.x_cmd
    assert math.hypot(alpha_c, beta_c) == pytest.approx(10 * DEG, rel=1e-9)
    assert alpha_c == pytest.approx(beta_c, rel=0.05)  # c32 = c33 at 45 deg of bank
    ctrl.guidance(m, phi_cmd=0.0, beta_cmd=-15 * DEG)  # a sideslip manoeuvre: unclipped
    assert ctrl.x_cmd[2] == -15 * DEG and abs(ctrl.x_cmd[1]) <= 10 * DEG + 1e-12
    # level flight at 80 kft, 9 kft/s: the commanded lift balances weight less centrifugal
    # relief, alpha_c = (g - V^2 / r) m / (qbar S CN_alpha) ~ 1.8 deg (CN_alpha 2.47 /rad)
    level = _plant_at(1.8 * DEG, 0.0, (0.0, 0.0, 0.0), roll_deg=0.0)
    y = MrvPlant.initial_state(80_000.0, 9_000.0, 0.0)
    level.state[:3] = y[:3]
    m = Measurement.from_truth(level.truth())
    m.hdot_fps = 0.0
    ctrl.guidance(m, phi_cmd=0.0)
    r = math.sqrt(sum(v * v for v in y[:3]))
    need = MASS.mass_slug * (32.174 - 9_000.0**2 / r) / (m.qbar_psf * 5.4105 * 2.47)
    assert ctrl.x_cmd[1] == pytest.approx(need, rel=0.05)


def test_measurement_from_quantised_sensors():
    # the reference reads the plant's INS/IMU/air-data outputs decoded from their integers
    plant = _plant_at(7 * DEG, 33 * DEG, (0.1, -0.2, 0.05))
    sensors = Sensors(noise=False)
    m_q = Measurement.from_sensors(sensors.decode(sensors.measure(plant.truth())))
    m_t = Measurement.from_truth(plant.truth())
    for name in ("p", "q", "r", "u", "v", "w", "c31", "c32", "c33", "h_ft", "hdot_fps",
                 "vh_fps", "qbar_psf"):
        lsb = sensors.lsb({"p": "p_rad_s", "q": "q_rad_s", "r": "r_rad_s", "u": "u_fps",
                           "v": "v_fps", "w": "w_fps"}.get(name, name))
        assert abs(getattr(m_q, name) - getattr(m_t, name)) <= lsb / 2 + 1e-12, name
