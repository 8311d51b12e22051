"""The seed 002 plant: integration order, the body-axis equations' physics, sensors, fin limit, settings."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from plant_sim.settings import resolve
from plant_sim.spin.model import BAM32, SpinPlant, bam32
from plant_sim.spin.params import DEFAULT, G_MPS2, SETTINGS, SpinSettings, from_values, to_values

LINEAR = DEFAULT.with_(**{"vehicle.aero": "linear", "vehicle.roll_hz": 0.0})


def _fly(settings, ticks, dp=0.0, dy=0.0, substeps=4, state=None):
    p = SpinPlant(settings, substeps=substeps)
    if state is not None:
        p.state = state
    for _ in range(ticks):
        p.step(dp, dy)
    return p


def test_rk4_step_halving_is_fourth_order():
    # 50 Hz roll (h P = 0.31 rad per tick with one substep), Ixx = 5, atan aero, a fin step:
    # errors against a 64-substep run fall 16-fold per halving (order 4).
    s = DEFAULT.with_(**{"vehicle.roll_hz": 50.0, "vehicle.Ixx_kgm2": 5.0})
    ref = np.array(_fly(s, 60, 0.05, -0.03, substeps=64).state)
    err = [np.abs(np.array(_fly(s, 60, 0.05, -0.03, substeps=n).state) - ref).max() for n in (1, 2, 4)]
    orders = [math.log2(err[i] / err[i + 1]) for i in range(2)]
    assert all(3.6 < o < 4.4 for o in orders), (err, orders)
    assert err[2] < 1e-7  # default substeps (SI states of order 1-50): far below what the laws resolve


def test_open_loop_short_period_of_the_default_airframe():
    # notes section 1: "short period 0.876 Hz, zeta 0.19" (non-rolling, fins fixed).
    # Free response from W0 = 1 m/s with linear aero, logged 10 s: fit the decaying oscillation.
    p = SpinPlant(LINEAR)
    p.state = (50.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    w = []
    for _ in range(4000):
        w.append(p.state[2])
        p.step(0.0, 0.0)
    w = np.array(w)
    peaks = [i for i in range(1, len(w) - 1) if w[i - 1] < w[i] > w[i + 1]]
    period = np.diff(peaks).mean() * 1e-3
    decrement = math.log(w[peaks[0]] / w[peaks[1]])
    zeta = decrement / math.sqrt(4 * math.pi ** 2 + decrement ** 2)
    wd = 2 * math.pi / period
    assert wd / math.sqrt(1 - zeta ** 2) / (2 * math.pi) == pytest.approx(0.876, abs=0.002)
    assert zeta == pytest.approx(0.19, abs=0.005)


def test_yaw_plane_is_the_pitch_plane_turned_by_90_degrees():
    # Axisymmetry (Y_beta = Z_alpha, N_beta = -M_alpha, N_delta = M_delta): with no roll, turning
    # a solution by +90 deg about x is a solution. In complex form (x~ = x_y + i x_z, every pair
    # multiplied by i): V -> -W, W -> V, Q -> -R, R -> Q, dP -> -dY, dY -> dP. So a yaw fin dY
    # gives the turned response of the same pitch fin dP.
    a = _fly(DEFAULT.with_(**{"vehicle.roll_hz": 0.0}), 300, dp=0.02).state
    b = _fly(DEFAULT.with_(**{"vehicle.roll_hz": 0.0}), 300, dy=0.02).state
    assert a[1] == 0.0 and a[4] == 0.0  # pitch fin alone stays in the pitch plane
    assert b[1] == pytest.approx(-a[2], rel=1e-12) and b[2] == 0.0
    assert b[3] == 0.0 and b[4] == pytest.approx(a[3], rel=1e-12)
    assert b[6] == pytest.approx(a[5], rel=1e-12)


def test_steady_pull_up_matches_the_static_balance():
    # Non-rolling, linear aero, fin held: q' = 0 gives alpha = -M_delta d / M_alpha, and
    # A_z = Z_alpha alpha / (m g) (document eq 2 with Fz = Z_alpha alpha).
    d = 0.01
    p = _fly(LINEAR, 12000, dp=d)  # 12 s: the short period (decay 1.05 /s) has died out
    v = DEFAULT.vehicle
    alpha = -v.M_delta_nm_rad * d / v.M_alpha_nm_rad
    assert p.accel_body_g()[1] == pytest.approx(v.Z_alpha_n_rad * alpha / (v.m_kg * G_MPS2), rel=1e-4)
    # kinematics of the steady turn: W' = 0 = Fz/m + Q U
    assert p.state[3] == pytest.approx(-v.Z_alpha_n_rad * alpha / (v.m_kg * v.U_mps), rel=1e-4)


def test_roll_rate_couples_the_planes_through_the_body_axis_terms():
    # At 2 Hz roll the held pitch fin rotates with the body: in the roll-stabilized frame the
    # steady acceleration turns by ~ the roll angle travelled; its magnitude is that of the
    # non-rolling balance only when P = 0. Here: the plane of the response is not body z.
    s = DEFAULT.with_(**{"vehicle.aero": "linear", "vehicle.roll_hz": 2.0})
    p = _fly(s, 2000, dp=0.01)
    ay, az = p.accel_body_g()
    assert abs(ay) > 0.05 * abs(az)  # the gyroscopic and P W, P V terms at work
    assert p.phi_rad == pytest.approx(2 * math.pi * 2.0 * 2.0)


def test_accelerometers_and_the_atan_aerodynamics():
    s = DEFAULT.with_(**{"vehicle.roll_hz": 0.0})
    p = SpinPlant(s)
    p.state = (50.0, -20.0, 30.0, 0.1, -0.2, 0.0, 0.0)
    v = s.vehicle
    ay, az = p.accel_body_g()
    assert az == pytest.approx(v.Z_alpha_n_rad * math.atan(30 / 50) / (v.m_kg * G_MPS2), rel=1e-14)
    assert ay == pytest.approx(v.Z_alpha_n_rad * math.atan(-20 / 50) / (v.m_kg * G_MPS2), rel=1e-14)
    lin = SpinPlant(s.with_(**{"vehicle.aero": "linear"}))
    lin.state = p.state
    assert abs(lin.accel_body_g()[1]) > abs(az)  # atan(x) < x
    sn = p.sensors()
    assert (sn.q_rad_s, sn.r_rad_s) == (0.1, -0.2)
    assert p.accel_stabilized_g() == pytest.approx(complex(ay, az))  # phi = 0


def test_fin_actuator_first_order_with_position_limit():
    s = DEFAULT
    p = _fly(s, 1, dp=0.1)
    wa = 2 * math.pi * 16.0
    assert p.state[5] == pytest.approx(0.1 * (1 - math.exp(-wa * 1e-3)), rel=1e-8)  # RK4, 4 substeps
    p = _fly(s, 3000, dp=10.0, dy=-10.0)
    lim = math.radians(s.actuator.limit_deg)
    assert p.state[5] == pytest.approx(lim, rel=1e-9) and p.state[6] == pytest.approx(-lim, rel=1e-9)
    assert all(abs(x) <= lim for x in p.state[5:])


def test_roll_angle_bam32():
    assert bam32(0.0) == 0 and bam32(math.pi) == 1 << 31 and bam32(-math.pi / 2) == 3 << 30
    assert bam32(2 * math.pi * 3 + 1e-12) == 0
    p = _fly(DEFAULT.with_(**{"vehicle.roll_hz": 0.2}), 1250)  # a quarter turn at 0.2 Hz
    assert p.sensors().phi_bam32 == BAM32 // 4


def test_free_speed_exchanges_energy_only_through_the_aerodynamic_force():
    # speed "free": d/dt |v|^2 / 2 = (V F_y + W F_z) / m (no axial force): integrate the power.
    s = DEFAULT.with_(**{"vehicle.speed": "free", "vehicle.roll_hz": 3.0})
    p = SpinPlant(s)
    v = s.vehicle
    work = 0.0
    e0 = sum(x * x for x in p.state[:3]) / 2
    for _ in range(1500):
        U, V, W = p.state[:3]
        f = lambda st: (st[1] * v.Z_alpha_n_rad * math.atan(st[1] / st[0])  # noqa: E731
                        + st[2] * v.Z_alpha_n_rad * math.atan(st[2] / st[0])) / v.m_kg
        before = f(p.state)
        p.step(0.05, 0.02)
        work += 0.5 * (before + f(p.state)) * 1e-3  # trapezoid
    e1 = sum(x * x for x in p.state[:3]) / 2
    assert p.state[0] != 50.0
    assert e1 - e0 == pytest.approx(work, rel=1e-4)


def test_settings_keys_defaults_and_round_trip():
    keys = {"vehicle.roll_hz", "vehicle.Ixx_kgm2", "vehicle.U_mps", "vehicle.m_kg", "vehicle.I_kgm2",
            "vehicle.Z_alpha_n_rad", "vehicle.M_alpha_nm_rad", "vehicle.M_delta_nm_rad", "vehicle.aero",
            "actuator.bw_hz", "actuator.limit_deg"}
    schema = {st.key: st for st in SETTINGS}
    assert keys <= set(schema)
    assert to_values(DEFAULT) == {k: st.default for k, st in schema.items()}
    values = resolve(SETTINGS, {"vehicle.roll_hz": "10", "vehicle.aero": "linear"})
    s = from_values(values)
    assert isinstance(s, SpinSettings) and s.vehicle.roll_hz == 10.0 and s.vehicle.aero == "linear"
    assert s.vehicle.P_rad_s == pytest.approx(2 * math.pi * 10.0)
    assert from_values(to_values(s)) == s


def test_stabilized_acceleration_rotates_by_the_roll_angle():
    s = DEFAULT.with_(**{"vehicle.roll_hz": 1.0})
    p = SpinPlant(s)
    p.state = (50.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0)
    p.k = 125  # phi = 2 pi * 0.125 = 45 deg
    ay, az = p.accel_body_g()
    assert p.accel_stabilized_g() == pytest.approx(cmath.exp(1j * math.pi / 4) * complex(ay, az))
