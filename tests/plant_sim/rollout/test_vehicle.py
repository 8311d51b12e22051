"""Seed 001 roll-out vehicle: tyres, gear, actuators, environment and the composed plant."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

from plant_sim.rollout.actuators import rudder_actuator, steering_actuator
from plant_sim.rollout.environment import LateralGust, Runway, ThrustSchedule
from plant_sim.rollout.gear import WheelLock, strut_force
from plant_sim.rollout.model import IWL, RolloutConfig, RolloutPlant
from plant_sim.rollout.params import DEFAULT, FT, G0
from plant_sim.rollout.tyre import dugoff, slip_ratio

DT = 1e-3


class TorqueBrake:
    """Test double with the HydraulicBrake API whose torque capacity is set by the test.

    It isolates the wheel stick/slip logic from the hydraulics; the real brake is used in
    the integration tests below.
    """

    def __init__(self, torque_nm: float = 0.0, t_on_s: float = 0.0) -> None:
        self.torque = torque_nm
        self.t_on = t_on_s
        self.t = 0.0
        self.pressure_pa = 5e5
        self.temperature_c = 30.0
        self.torque_capacity_nm = 0.0

    def prepare(self, dt_s: float) -> None:  # HydraulicBrake API: nothing to precompute here
        pass

    def step(self, dt_s: float, xv_cmd_m: float, wheel_speed_rad_s: float = 0.0) -> None:
        self.t += dt_s
        self.torque_capacity_nm = self.torque if self.t > self.t_on else 0.0


def _plant(cfg: RolloutConfig | None = None, torque: float = 0.0, t_on: float = 0.0,
           dt: float = DT) -> RolloutPlant:
    return RolloutPlant(cfg or RolloutConfig(), dt,
                        brakes=(TorqueBrake(torque, t_on), TorqueBrake(torque, t_on)))


def _run(plant: RolloutPlant, t_end: float, ds: float = 0.0, dr: float = 0.0) -> None:
    n = int(round(t_end / plant.dt))
    for _ in range(n):
        plant.step(0.0, 0.0, ds, dr)


# ---------------------------------------------------------------- tyre (Dugoff)

def test_dugoff_small_slip_is_linear_in_the_stiffnesses():
    # Dugoff 1969: lambda >= 1 (no sliding) gives Fx = -Cx s/(1-s), Fy = -Cy tan(alpha)/(1-s)
    fx, fy = dugoff(20e3, 0.8, 2e5, 6e4, 0.01, 0.005)
    assert fx == pytest.approx(-2e5 * 0.01 / 0.99, rel=1e-12)
    assert fy == pytest.approx(-6e4 * 0.005 / 0.99, rel=1e-12)


def test_dugoff_locked_wheel_slides_at_mu_fz():
    # s = 1: lambda = 0, f = 2 lambda, the force is mu Fz along the sliding direction
    fx, fy = dugoff(20e3, 0.8, 2e5, 6e4, 1.0, 0.0)
    assert fx == pytest.approx(-0.8 * 20e3, rel=1e-12) and fy == 0.0


@settings(max_examples=300, deadline=None)
@given(fz=st.floats(0.0, 5e4), mu=st.floats(0.05, 1.0), s=st.floats(0.0, 1.0),
       ta=st.floats(-3.0, 3.0))
def test_dugoff_never_exceeds_the_friction_circle(fz, mu, s, ta):
    # Dugoff's resultant is at most mu Fz (f(lambda) <= 1 and the sliding branch's identity)
    fx, fy = dugoff(fz, mu, 2e5, 6e4, s, ta)
    assert math.hypot(fx, fy) <= mu * fz * (1 + 1e-9) + 1e-9


def test_dugoff_is_continuous_at_the_sliding_boundary():
    # lambda = 1 exactly where mu Fz (1 - s) = 2 Cx s (pure slip): both branches give Cx s/(1-s)
    mu, fz, cx = 0.8, 20e3, 2e5
    s1 = mu * fz / (2 * cx + mu * fz)
    lo = dugoff(fz, mu, cx, 6e4, s1 * (1 - 1e-9), 0.0)[0]
    hi = dugoff(fz, mu, cx, 6e4, s1 * (1 + 1e-9), 0.0)[0]
    assert lo == pytest.approx(hi, rel=1e-6)


def test_slip_ratio_definition_and_bounds():
    assert slip_ratio(50.0, 45.0, 0.5) == pytest.approx(0.1)  # (Vx - w Re)/Vx, braking
    assert slip_ratio(50.0, 0.0, 0.5) == 1.0  # locked
    assert -1.0 <= slip_ratio(1.0, 60.0, 0.5) <= 1.0  # spin faster than rolling: bounded


# ---------------------------------------------------------------- gear

def test_strut_only_pushes():
    assert strut_force(1e5, 1e4, -0.01, -1.0) == 0.0  # off the ground
    assert strut_force(1e5, 1e4, 0.01, -1.0) == 0.0  # extending fast: damper cannot pull
    assert strut_force(1e5, 1e4, 0.01, 0.0) == pytest.approx(1e3)


def test_wheel_lock_stick_slip_logic():
    lock = WheelLock()
    assert lock.after_step(-0.1, t_cap_nm=0.0) == 0.0 and not lock.locked  # unbraked: clamp
    assert lock.after_step(-0.1, t_cap_nm=100.0) == 0.0 and lock.locked and lock.events == 1
    lock.before_step(hold_torque_nm=90.0, t_cap_nm=100.0)
    assert lock.locked  # the brake holds
    lock.before_step(hold_torque_nm=110.0, t_cap_nm=100.0)
    assert not lock.locked  # the tyre overcomes the brake: slips again


# ---------------------------------------------------------------- actuators

def test_steering_actuator_follows_h_steer_in_its_linear_range():
    # section 3.1: H_steer = 2700/((s+20)(s+135)); small step, below rate and saturation
    act = steering_actuator(math.radians(13.0), math.radians(6.0), DT)
    n = 300
    y = np.array([act.step(k * DT, 1e-3) for k in range(n)])
    t = np.arange(0, n + 1) * DT  # y[k] is the angle after tick k, at t = (k + 1) dt
    _, ref = scipy.signal.step(([2700.0], [1.0, 155.0, 2700.0]), T=t)
    assert np.max(np.abs(y - 1e-3 * ref[1:])) < 1e-9  # exact ZOH of a held step


def test_steering_rate_limit_and_saturation():
    act = steering_actuator(math.radians(13.0), math.radians(6.0), DT)
    y = [act.step(k * DT, math.radians(30.0)) for k in range(1000)]
    slope = (y[200] - y[100]) / (100 * DT)
    assert slope == pytest.approx(math.radians(13.0), rel=1e-9)  # Figure 4.18 rate limit
    assert max(y) == pytest.approx(math.radians(6.0), rel=1e-12)  # saturation


def test_rudder_actuator_first_order_and_fault():
    act = rudder_actuator(25.0, math.radians(70.0), math.radians(30.0), DT, fail_t_s=0.5)
    y = [act.step(k * DT, 1e-3) for k in range(1000)]
    assert y[39] == pytest.approx(1e-3 * (1 - math.exp(-25.0 * 0.04)), rel=1e-9)
    assert y[-1] == y[501]  # stuck from 0.5 s on
    assert act.failed


# ---------------------------------------------------------------- environment

def test_cs23_gust_shape_and_count():
    length = 25 * DEFAULT.chord_m
    ude = 50 * FT
    g = LateralGust(3.0, ude, length, count=2, spacing_m=2 * length)
    assert g.velocity(2.9, 0.0) == 0.0
    assert g.velocity(3.0, 100.0) == 0.0  # s = 0 where the aircraft is at t0
    assert g.velocity(3.5, 100.0 + length / 2) == pytest.approx(ude)  # U = Ude at s = 12.5 c
    assert g.velocity(4.0, 100.0 + 1.5 * length) == 0.0  # the gap
    assert g.velocity(5.0, 100.0 + 2.5 * length) == pytest.approx(ude)  # the second gust
    assert g.velocity(6.0, 100.0 + 4.5 * length) == 0.0  # only two


def test_thrust_cut_of_figure_5_1():
    th = ThrustSchedule(1600.0, 2.0)
    assert th.thrust(1.0) == 1600.0
    assert th.thrust(2.5) == pytest.approx(800.0)  # -Tmax/2 per engine per second
    assert th.thrust(3.5) == 0.0


def test_runway_puddle_patch():
    rw = Runway("puddle", 0.8, 0.4, 0.1, 150.0, 200.0, -4.0, -1.0)
    assert rw.mu_at(160.0, -2.465) == 0.1
    assert rw.mu_at(160.0, 2.465) == 0.8
    assert rw.mu_at(100.0, -2.465) == 0.8
    assert Runway("wet", 0.8, 0.4, 0.1, 0, 0, 0, 0).mu_at(0.0, 0.0) == 0.4
    with pytest.raises(ValueError):
        Runway("icy", 0.8, 0.4, 0.1, 0, 0, 0, 0)


# ---------------------------------------------------------------- composed plant

def test_static_loads_settle_to_the_gear_geometry():
    # Table 1.1 geometry: the mains carry b_N/(b_M + b_N) = 85 % of what the wings do not
    # lift (section 2.3.1 uses the same 85 %). Checked at 50 m/s with thrust = drag, wheels
    # rolling, no gust: vertical balance within 1 %, split within 3 points (drag, thrust and
    # rolling resistance act at different heights and shift a little load).
    cfg = RolloutConfig(wheel_spinup="rolling", gust_count=0, thrust_cut_t_s=-1.0)
    p = _plant(cfg)
    _run(p, 2.0)
    fz = p.fz_left_n + p.fz_right_n + p.fz_nose_n
    lift = DEFAULT.dynamic_pressure(p.v_mps) * DEFAULT.area_m2 * DEFAULT.cl
    assert fz + lift == pytest.approx(DEFAULT.mass_kg * G0, rel=0.01)
    assert (p.fz_left_n + p.fz_right_n) / fz == pytest.approx(4.19 / 4.93, abs=0.03)
    assert p.fz_left_n == pytest.approx(p.fz_right_n, rel=1e-9)


def test_touchdown_spin_up_from_zero():
    # chapter 5: omega_w0 = 0; the tyre friction spins the wheels up to free rolling
    p = _plant(RolloutConfig(gust_count=0))
    assert p.omega_left == 0.0
    _run(p, 2.0)
    re = DEFAULT.wheel_radius_m - p.fz_left_n / DEFAULT.tyre_kz_main_n_m
    assert p.omega_left * re == pytest.approx(p.vx_mps, rel=0.01)
    assert abs(p.slip_left) < 0.01
    assert p.wheel_lock_events == 0


def test_heading_signs_match_section_3_1():
    # section 3.1 signs: +delta_s nose right (+1.23), +delta_r nose left (-0.28), right brake
    # nose right (+3.76e-5), gust along +y nose left (-0.012)
    def psi_after(**kw):
        cfg = RolloutConfig(wheel_spinup="rolling", thrust_cut_t_s=-1.0,
                            gust_count=1 if "gust" in kw else 0, gust_t0_s=0.0,
                            gust_ude_mps=kw.get("gust", 0.0))
        tr = kw.get("right_torque", 0.0)
        p = RolloutPlant(cfg, DT, brakes=(TorqueBrake(0.0), TorqueBrake(tr)))
        _run(p, 0.5, ds=kw.get("ds", 0.0), dr=kw.get("dr", 0.0))
        return p.psi_rad

    assert psi_after(ds=math.radians(1.0)) > 1e-4
    assert psi_after(dr=math.radians(5.0)) < -1e-4
    assert psi_after(right_torque=500.0) > 1e-4
    assert psi_after(gust=2.0) < -1e-4
    assert abs(psi_after()) < 1e-9  # symmetric: no input, no yaw


def test_wheel_locks_once_without_chattering_and_counts_the_event():
    # a brake capacity far above mu Fz Re locks the wheel; it stays locked, slip 1, one event.
    # With the printed I_w = 20 kg m^2 (Table 4.4) the wheel needs ~2.5 s to stop from V/R.
    p = _plant(RolloutConfig(wheel_spinup="rolling", gust_count=0), torque=4000.0, t_on=0.1)
    _run(p, 4.0)
    assert p.omega_left == 0.0 and p.slip_left == pytest.approx(1.0)
    assert p.wheel_lock_events == 2  # left and right, once each
    # the locked wheel transmits only what the tyre gives: mu Fz Re
    assert p.torque_left_nm < 4000.0
    # releasing the brake: the tyre spins the wheel up again
    p.brake_left.torque = 0.0
    p.brake_right.torque = 0.0
    _run(p, 1.0)
    assert p.omega_left > 0.9 * p.vx_mps / DEFAULT.wheel_radius_m
    assert p.wheel_lock_events == 2


def test_braked_rollout_stops_and_flags_it():
    # a moderate brake torque below the lock limit stops the aircraft: v < v_stop
    p = _plant(RolloutConfig(wheel_spinup="rolling", gust_count=0), torque=1500.0, t_on=2.0)
    while not p.stopped and p.t_s < 60.0:
        p.step(0.0, 0.0, 0.0, 0.0)
    assert p.stopped and p.v_mps < 1.0
    assert 200.0 < p.x_m < 800.0  # 1500 N m per wheel: ~ 2.1 m/s^2 after 2 s at 50 m/s
    assert p.wheel_lock_events == 0
    assert abs(p.y_m) < 1e-6 and abs(p.psi_rad) < 1e-9  # symmetric: straight


def test_rk4_converges_when_the_step_is_halved():
    # fixed-step RK4 at the 1 ms tick vs two sub-steps per tick, over a gust with braking
    # and steering: the difference bounds the integration error (RK4: ~1/16 of it remains)
    cfg1 = RolloutConfig(gust_t0_s=0.5)
    cfg2 = RolloutConfig(gust_t0_s=0.5, substeps=2)
    a = _plant(cfg1, torque=1200.0, t_on=1.5)
    b = _plant(cfg2, torque=1200.0, t_on=1.5)
    for k in range(4000):
        ds = math.radians(2.0) * math.sin(2.0 * k * DT)
        a.step(0.0, 0.0, ds, 0.0)
        b.step(0.0, 0.0, ds, 0.0)
    # measured: 1e-7 m, 3e-10 rad, 4e-7 m, 7e-7 rad/s; bounds 10-100x above that
    assert abs(a.y_m - b.y_m) < 1e-6
    assert abs(a.psi_rad - b.psi_rad) < 1e-8
    assert abs(a.x_m - b.x_m) < 1e-5
    assert abs(a.omega_left - b.omega_left) < 1e-5


def test_steering_failure_castor_gives_no_nose_side_force_and_stuck_rudder():
    cfg = RolloutConfig(wheel_spinup="rolling", gust_count=0, steer_fail_t_s=0.2,
                        rudder_fail_t_s=0.2)
    p = _plant(cfg)
    _run(p, 0.1, ds=math.radians(2.0), dr=math.radians(4.0))
    _run(p, 0.2, ds=math.radians(2.0), dr=math.radians(4.0))
    dr_stuck = p.delta_r_rad
    _run(p, 0.5, ds=-math.radians(4.0), dr=-math.radians(10.0))
    assert p.delta_r_rad == dr_stuck  # rudder stuck
    assert p._castor  # steering free: reports the castor angle
    assert p.delta_s_rad == pytest.approx(p.castor_rad, abs=1e-3)


def test_steering_failure_stuck_mode():
    cfg = RolloutConfig(wheel_spinup="rolling", gust_count=0, steer_fail_t_s=0.2,
                        steer_fail_mode="stuck")
    p = _plant(cfg)
    _run(p, 0.3, ds=math.radians(2.0))
    held = p.delta_s_rad
    _run(p, 0.3, ds=-math.radians(4.0))
    assert p.delta_s_rad == held and held > 0.0


def test_sensor_dict_and_truth_attributes():
    p = _plant()
    p.step(0.0, 0.0, 0.0, 0.0)
    s = p.sensors()
    assert set(s) == {"w_left", "w_right", "w_nose", "p_left", "p_right", "delta_s",
                      "delta_r", "psi", "y", "r", "vx", "x"}
    assert s["vx"] == pytest.approx(50.0, abs=0.1) and s["x"] == pytest.approx(0.05, abs=1e-3)
    for name in ("t_s", "x_m", "y_m", "psi_rad", "phi_rad", "theta_rad", "r_rad_s", "v_mps",
                 "vx_mps", "omega_left", "omega_right", "omega_nose", "slip_left",
                 "slip_right", "fz_left_n", "fz_right_n", "fz_nose_n", "p_brake_left_pa",
                 "p_brake_right_pa", "torque_left_nm", "torque_right_nm", "delta_s_rad",
                 "delta_r_rad", "nose_y_m", "gust_mps", "thrust_n", "mu_left", "mu_right",
                 "brake_temp_left_c", "brake_temp_right_c", "stopped"):
        assert math.isfinite(float(getattr(p, name))), name


def test_with_the_real_hydraulic_brakes():
    # integration with plant_sim.rollout.brake: a held spool opening raises the chamber
    # pressure, the wheels brake (torque > 0) and the aircraft decelerates more than unbraked
    cfg = RolloutConfig(wheel_spinup="rolling", gust_count=0)
    braked = RolloutPlant(cfg, DT)
    free = RolloutPlant(cfg, DT)
    for _ in range(1500):
        braked.step(2e-5, 2e-5, 0.0, 0.0)
        free.step(0.0, 0.0, 0.0, 0.0)
    assert braked.p_brake_left_pa > 15e5  # above the zero-torque pressure of Table 4.3
    assert braked.torque_left_nm > 0.0
    assert braked.v_mps < free.v_mps - 1.0
    assert braked.state[IWL] >= 0.0
