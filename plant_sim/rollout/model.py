"""The composed landing roll-out plant of seed 001 (chapter 4), stepped by the bench every tick.

One :class:`RolloutPlant` holds the rigid aircraft (6 DOF, :mod:`.aircraft`), the tricycle gear
(shock absorbers and wheel spin, :mod:`.gear`), Dugoff tyres (:mod:`.tyre`), the steering and
rudder actuators (:mod:`.actuators`), the runway, gust and thrust (:mod:`.environment`) and the
two hydraulic brakes (:mod:`.brake`, another module's). :meth:`RolloutPlant.step` advances it by
one tick ``dt_s`` (s) with the four commands of the flight software, held over the tick.

Integration: classical RK4 on the 15 continuous states (body velocities u, v, w and rates
p, q, r; Euler angles phi, theta, psi; inertial position x, y, z; the three wheel speeds), with
``substeps`` RK4 steps per tick (1 by default). Held over a tick (zero-order hold, as a sampled
bench delivers them): the actuator angles, the brake torque capacities, thrust, gust and the
friction under each wheel. The actuators and brakes are advanced once per tick before the RK4
step; the wheel lock logic (:class:`.gear.WheelLock`) is decided between ticks. The
derivatives and the RK4 steps are :mod:`.kernel`'s, compiled (:mod:`.jit`); this class holds
their arrays (state, constants, held inputs, stage outputs) and the per-tick logic around them.

The tyre contact points are taken fixed in the body at ``cg_height_m`` below the CG (the strut
stroke, <= ~0.1 m, is neglected in the moment arms). Truth outputs such as vertical loads and
slips are those of RK4's last stage of the tick (the end of the step to first order in dt).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant_sim.rollout.actuators import RateSatActuator, rudder_actuator, steering_actuator
from plant_sim.rollout.aircraft import AeroModel
from plant_sim.rollout.environment import LateralGust, Runway, ThrustSchedule
from plant_sim.rollout.gear import WheelLock
from plant_sim.rollout.kernel import (C_AERO, C_CWN, C_FRR, C_G0, C_IW, C_IXX, C_IYY, C_IZZ, C_LEG,
                                      C_MASS, C_RR, C_VEPS, H_CASTOR, H_DR, H_DS, H_LIN_FREE, H_LIN_T,
                                      H_LIN_T1, H_LOCK, H_LOCK1, H_MU, H_MU1, H_MU2, H_TCAP, H_TCAP1,
                                      H_THRUST, H_VG, IPHI, IPSI, IR, ITHETA, IU, IV, IW, IWL, IWN, IWR,
                                      IX, IY, IZ, N_HELD, N_STAGE, N_STATE, S_FX, S_RE, S_SLIP, S_FZ,
                                      deriv, rk4)
from plant_sim.rollout.params import DEFAULT, G0, VehicleParams


@dataclass(frozen=True)
class RolloutConfig:
    """Scenario of one roll-out (SI units; -1 for a time means never)."""

    v0_mps: float = 50.0  # chapter 5: V_xland = 50 m/s
    y0_m: float = 0.0  # initial CG offset from the centre line
    psi0_rad: float = 0.0  # initial heading (velocity along the heading at touchdown)
    sink_rate_mps: float = 0.0  # vertical speed at touchdown (struts fully extended, 5.1)
    wheel_spinup: str = "zero"  # "zero": omega_w0 = 0 (5.1); "rolling": V0 / R_r (4.2)
    runway: str = "dry"  # "dry" | "wet" | "puddle"
    mu_dry: float = 0.8  # chapter 5: dry runway
    mu_wet: float = 0.4  # wet concrete, ~half the dry value (ESDU 71026 range 0.3-0.5)
    puddle_x0_m: float = 150.0
    puddle_x1_m: float = 200.0
    puddle_y0_m: float = -4.0  # under the left main wheel only (asymmetric braking case)
    puddle_y1_m: float = -1.0
    mu_puddle: float = 0.1  # standing water, near aquaplaning
    gust_t0_s: float = 3.0  # chapter 5: t_gust = 3 s
    gust_ude_mps: float = DEFAULT.gust_ude_mps  # chapter 5: 50 ft/s
    gust_count: int = 1
    gust_spacing_m: float = 2.0 * DEFAULT.gust_length_chords * DEFAULT.chord_m
    thrust_cut_t_s: float = 2.0  # Figure 5.1
    thrust0_n: float = -1.0  # -1: balance the aerodynamic drag at v0 (Figure 5.1)
    steer_fail_t_s: float = -1.0
    steer_fail_mode: str = "castor"  # "castor" (free, no side force) | "stuck"
    rudder_fail_t_s: float = -1.0
    v_stop_mps: float = 1.0  # chapter 5: V_xstop
    substeps: int = 1  # RK4 steps per tick


__all__ = ["IWL", "RolloutConfig", "RolloutPlant"]  # IWL: the state index tests read


class RolloutPlant:
    """Landing roll-out vehicle, advanced one tick at a time by :meth:`step` (SI units).

    ``brakes`` = (left, right) objects with the :class:`plant_sim.rollout.brake.HydraulicBrake`
    API (``step(dt_s, xv_cmd_m, wheel_speed_rad_s)``, ``pressure_pa``, ``torque_capacity_nm``,
    ``temperature_c``); by default two real ones with their default parameters.
    """

    def __init__(self, cfg: RolloutConfig | None = None, dt_s: float = 1e-3,
                 params: VehicleParams = DEFAULT, brakes: tuple | None = None) -> None:
        cfg = cfg if cfg is not None else RolloutConfig()
        prm = params
        self.cfg = cfg
        self.prm = prm
        self.dt = dt_s
        if brakes is None:
            from plant_sim.rollout.brake import BrakeParams, HydraulicBrake
            brakes = (HydraulicBrake(BrakeParams()), HydraulicBrake(BrakeParams()))
        self.brake_left, self.brake_right = brakes
        if cfg.steer_fail_mode not in ("castor", "stuck"):
            raise ValueError(f"steer_fail_mode must be castor or stuck, not {cfg.steer_fail_mode!r}")
        if cfg.wheel_spinup not in ("zero", "rolling"):
            raise ValueError(f"wheel_spinup must be zero or rolling, not {cfg.wheel_spinup!r}")
        self.steer: RateSatActuator = steering_actuator(prm.steer_rate_rad_s, prm.steer_max_rad,
                                                        dt_s, cfg.steer_fail_t_s)
        self.rudder: RateSatActuator = rudder_actuator(prm.rudder_bw_rad_s, prm.rudder_rate_rad_s,
                                                       prm.rudder_max_rad, dt_s,
                                                       cfg.rudder_fail_t_s)
        self.aero = AeroModel(prm)
        self.runway = Runway(cfg.runway, cfg.mu_dry, cfg.mu_wet, cfg.mu_puddle, cfg.puddle_x0_m,
                             cfg.puddle_x1_m, cfg.puddle_y0_m, cfg.puddle_y1_m)
        self.gust = LateralGust(cfg.gust_t0_s, cfg.gust_ude_mps,
                                prm.gust_length_chords * prm.chord_m, cfg.gust_count,
                                cfg.gust_spacing_m)
        t0 = cfg.thrust0_n if cfg.thrust0_n >= 0.0 else self.aero.drag(cfg.v0_mps)
        self.thrust_schedule = ThrustSchedule(t0, cfg.thrust_cut_t_s)
        self.lock_left = WheelLock()
        self.lock_right = WheelLock()
        half = 0.5 * prm.track_m
        h = prm.cg_height_m
        # legs: body contact point (x, y, z), strut k, c, tyre kz, cx, cy
        self._legs = ((prm.main_x_m, -half, h, prm.k_main_n_m, prm.c_main_ns_m,
                       prm.tyre_kz_main_n_m, prm.cx_main_n, prm.cy_main_n_rad),
                      (prm.main_x_m, half, h, prm.k_main_n_m, prm.c_main_ns_m,
                       prm.tyre_kz_main_n_m, prm.cx_main_n, prm.cy_main_n_rad),
                      (prm.nose_x_m, 0.0, h, prm.k_nose_n_m, prm.c_nose_ns_m,
                       prm.tyre_kz_nose_n_m, prm.cx_nose_n, prm.cy_nose_n_rad))
        w0 = cfg.v0_mps / prm.wheel_radius_m if cfg.wheel_spinup == "rolling" else 0.0
        self.state = np.zeros(N_STATE)  # float64, integrated in place by kernel.rk4
        st = self.state
        st[IU] = cfg.v0_mps
        st[IW] = cfg.sink_rate_mps
        st[IPSI] = cfg.psi0_rad
        st[IY] = cfg.y0_m
        st[IZ] = -h
        st[IWL] = st[IWR] = st[IWN] = w0
        # the kernel's arrays (kernel module docstring): constants, held inputs, per-stage tyre
        # quantities (the last RK4 stage's are reported), RK4 scratch
        c = np.zeros(C_AERO + len(self.aero.coef))
        for i, leg in enumerate(self._legs):
            c[C_LEG + 8 * i:C_LEG + 8 * i + 8] = leg
        (c[C_RR], c[C_VEPS], c[C_FRR], c[C_IW], c[C_CWN], c[C_MASS], c[C_G0], c[C_IXX], c[C_IYY],
         c[C_IZZ]) = (prm.wheel_radius_m, prm.v_eps_mps, prm.rolling_resistance, prm.wheel_inertia_kgm2,
                      prm.nose_c_wn_kgm2_s, prm.mass_kg, G0, prm.ixx_kgm2, prm.iyy_kgm2, prm.izz_kgm2)
        c[C_AERO:] = self.aero.coef
        self._c = c
        self._held = np.zeros(N_HELD)
        self._stage = np.zeros(N_STAGE)
        self._stage[S_RE:S_RE + 2] = prm.wheel_radius_m
        self._work = np.zeros((5, N_STATE))
        # compile (or load from numba's cache) the RK4 now, not inside the first tick: zero
        # steps change nothing
        rk4(self.state, c, self._held, self._stage, dt_s, 0, self._work)
        # the brakes' exact spool ZOH for this tick (scipy expm: 5-13 ms a brake on this machine)
        # now, not inside the first tick (the realtime loop's first cycle): it depends on dt only
        self.brake_left.prepare(dt_s)
        self.brake_right.prepare(dt_s)
        # held inputs of the tick (zero-order hold)
        self._ds = 0.0
        self._dr = 0.0
        self._castor = False
        self._thrust = t0
        self._vg = 0.0
        self._mu = [cfg.mu_dry, cfg.mu_dry, cfg.mu_dry]
        self._tcap_l = 0.0
        self._tcap_r = 0.0
        # extra inputs for linearization (N m added to each main wheel's brake torque; it is
        # signed and bypasses the friction logic, see linearize.py); zero in normal use
        self.lin_torque_left_nm = 0.0
        self.lin_torque_right_nm = 0.0
        self.lin_free_wheels = False
        # truth outputs (the ones the sensors read every tick; the others are properties)
        self.t_s = 0.0
        self.delta_r_rad = 0.0
        self._deriv(self.state)
        self._update_truth()

    # ------------------------------------------------------------------ dynamics
    def _hold(self) -> None:
        """Copy the inputs held over the tick into the kernel's ``held`` array."""
        hd = self._held
        hd[H_DS] = self._ds
        hd[H_CASTOR] = 1.0 if self._castor else 0.0
        hd[H_THRUST] = self._thrust
        hd[H_VG] = self._vg
        hd[H_MU], hd[H_MU1], hd[H_MU2] = self._mu
        hd[H_TCAP] = self._tcap_l
        hd[H_TCAP1] = self._tcap_r
        hd[H_LOCK] = 1.0 if self.lock_left.locked else 0.0
        hd[H_LOCK1] = 1.0 if self.lock_right.locked else 0.0
        hd[H_LIN_T] = self.lin_torque_left_nm
        hd[H_LIN_T1] = self.lin_torque_right_nm
        hd[H_LIN_FREE] = 1.0 if self.lin_free_wheels else 0.0
        hd[H_DR] = self.delta_r_rad

    def _deriv(self, y: list[float]) -> list[float]:
        """Time derivative of the 15 states at ``y`` with the inputs held over the tick
        (:func:`.kernel.deriv`; the stage outputs are those at ``y``)."""
        self._hold()
        out = np.empty(N_STATE)
        deriv(np.asarray(y, dtype=np.float64), self._c, self._held, self._stage, out)
        self._sg = self._stage.tolist()
        return out.tolist()

    # ------------------------------------------------------------------ tick
    def step(self, xv_left_m: float, xv_right_m: float, delta_s_cmd_rad: float,
             delta_r_cmd_rad: float) -> None:
        """Advance one tick: spool commands (m), steering and rudder angle commands (rad)."""
        cfg = self.cfg
        dt = self.dt
        t = self.t_s
        st = self.state
        bl, br = self.brake_left, self.brake_right
        bl.step(dt, xv_left_m, self.omega_left)  # = st[IWL], as a float (set by _update_truth)
        br.step(dt, xv_right_m, self.omega_right)
        self._tcap_l = bl.torque_capacity_nm
        self._tcap_r = br.torque_capacity_nm
        ds = self.steer.step(t, delta_s_cmd_rad)
        if self.steer.failed and cfg.steer_fail_mode == "castor":
            self._castor = True
        self._ds = self.castor_rad if self._castor else ds
        self.delta_r_rad = self.rudder.step(t, delta_r_cmd_rad)
        self._thrust = self.thrust_schedule.thrust(t)
        self._vg = self.gust.velocity(t, st[IX])
        self._update_mu()
        # stick/slip: release a locked wheel the tyre can turn against the brake (the last
        # stage's outputs, as Python floats: _update_truth)
        sg = self._sg
        self.lock_left.before_step(-sg[S_FX] * sg[S_RE], self._tcap_l)
        self.lock_right.before_step(-sg[S_FX + 1] * sg[S_RE + 1], self._tcap_r)
        self._hold()
        n = cfg.substeps
        rk4(st, self._c, self._held, self._stage, dt / n, n, self._work)
        st[IWL] = self.lock_left.after_step(st[IWL], self._tcap_l)
        st[IWR] = self.lock_right.after_step(st[IWR], self._tcap_r)
        if st[IWN] < 0.0:
            st[IWN] = 0.0
        self.t_s = t + dt
        self._update_truth()

    def _update_mu(self) -> None:
        rw = self.runway
        if rw.kind != "puddle":  # one friction everywhere
            mu = self._mu
            mu[0] = mu[1] = mu[2] = rw.mu_base
            return
        st = self.state
        x, y, psi = st[IX], st[IY], st[IPSI]
        c, s = math.cos(psi), math.sin(psi)
        for i in range(3):
            xi, yi = self._legs[i][0], self._legs[i][1]
            self._mu[i] = rw.mu_at(x + c * xi - s * yi, y + s * xi + c * yi)

    def _update_truth(self) -> None:
        """The truth outputs every tick needs (sensors, stop test, the truth log's nose y), from
        the state at t_s; the last RK4 stage's outputs as a list of Python floats (``_sg``: one
        conversion a tick for every property and lock test that reads them)."""
        st = self.state.tolist()
        self._sg = self._stage.tolist()
        u, v, w = st[IU], st[IV], st[IW]
        phi, th, psi = st[IPHI], st[ITHETA], st[IPSI]
        sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
        spsi, cpsi = math.sin(psi), math.cos(psi)
        xd = cth * cpsi * u + (sphi * sth * cpsi - cphi * spsi) * v + (cphi * sth * cpsi + sphi * spsi) * w
        yd = cth * spsi * u + (sphi * sth * spsi + cphi * cpsi) * v + (cphi * sth * spsi - sphi * cpsi) * w
        self.x_m, self.y_m = st[IX], st[IY]
        self.psi_rad, self.phi_rad, self.theta_rad = psi, phi, th
        self.r_rad_s = st[IR]
        self.v_mps = math.hypot(xd, yd)
        self.vx_mps = xd * cpsi + yd * spsi
        self.omega_left, self.omega_right, self.omega_nose = st[IWL], st[IWR], st[IWN]
        self.p_brake_left_pa, self.p_brake_right_pa = self.brake_left.pressure_pa, self.brake_right.pressure_pa
        self.delta_s_rad = self._ds
        self.stopped = self.v_mps < self.cfg.v_stop_mps
        # lateral position of the nose wheel's contact point, m
        self.nose_y_m = (st[IY] + self.prm.nose_x_m * cth * spsi
                         + self.prm.cg_height_m * (cphi * sth * spsi - sphi * cpsi))

    # truth outputs read from the tick's results when asked (the same values at any time
    # between two steps): loads (N), slips, tyre forces (N), brake torques (N m) and
    # temperatures (deg C), gust (m/s), thrust (N), friction, castor angle (rad)
    fz_left_n = property(lambda self: self._sg[S_FZ])
    fz_right_n = property(lambda self: self._sg[S_FZ + 1])
    fz_nose_n = property(lambda self: self._sg[S_FZ + 2])
    slip_left = property(lambda self: self._sg[S_SLIP])
    slip_right = property(lambda self: self._sg[S_SLIP + 1])
    fx_left_n = property(lambda self: self._sg[S_FX])
    fx_right_n = property(lambda self: self._sg[S_FX + 1])
    brake_temp_left_c = property(lambda self: self.brake_left.temperature_c)
    brake_temp_right_c = property(lambda self: self.brake_right.temperature_c)
    gust_mps = property(lambda self: self._vg)
    thrust_n = property(lambda self: self._thrust)
    mu_left = property(lambda self: self._mu[0])
    mu_right = property(lambda self: self._mu[1])
    # brake torque actually transmitted: the holding torque of a locked wheel, else capacity
    torque_left_nm = property(lambda self: self._brake_torque(self.lock_left.locked, 0))
    torque_right_nm = property(lambda self: self._brake_torque(self.lock_right.locked, 1))

    @property
    def castor_rad(self) -> float:
        """Castor angle of the nose wheel: direction of its ground velocity relative to the
        heading, rad (0 when not rolling forward)."""
        st = self.state
        u = float(st[IU])
        vyn = float(st[IV]) + float(st[IR]) * self.prm.nose_x_m
        return math.atan2(vyn, u) if u > 0.0 else 0.0

    def _brake_torque(self, locked: bool, i: int) -> float:
        cap = self._tcap_l if i == 0 else self._tcap_r
        if locked:
            sg = self._sg
            hold = -sg[S_FX + i] * sg[S_RE + i]
            return hold if hold < cap else cap
        return cap if (self.omega_left if i == 0 else self.omega_right) > 0.0 else 0.0

    @property
    def wheel_lock_events(self) -> int:
        """Number of times a braked main wheel locked since touchdown."""
        return self.lock_left.events + self.lock_right.events

    def sensors(self) -> dict[str, float]:
        """True sensor values (SI): wheel speeds, brake pressures, actuator angles, INS."""
        return {"w_left": self.omega_left, "w_right": self.omega_right,
                "w_nose": self.omega_nose, "p_left": self.p_brake_left_pa,
                "p_right": self.p_brake_right_pa, "delta_s": self.delta_s_rad,
                "delta_r": self.delta_r_rad, "psi": self.psi_rad, "y": self.y_m,
                "r": self.r_rad_s, "vx": self.vx_mps, "x": self.x_m}
