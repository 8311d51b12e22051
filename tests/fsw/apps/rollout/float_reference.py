"""Float reference of the roll-out control chain (TEST ONLY): same structure, no quantization.

:class:`FloatRolloutChain` has the constructor, methods and attributes of
:class:`fsw.apps.rollout.chain.RolloutChain`: raw wire integers in, wire integers out
(``xv_*``, ``delta_*`` rounded to nearest only at the wire), internals in the same units as
the fixed-point chain but as floats. Each controller is the same Tustin design
(:mod:`tools.rollout.design`), run as a float integrator with the same clamp in series with float second-order sections (transposed direct form II, the
design's roots paired by scipy's ``zpk2sos``), so the only differences from the flight chain
are coefficient and signal quantization.

Swap in an app: ``app.use_chain(FloatRolloutChain)``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

from tools.rollout import design as rc
from tools.design.tustin import DiscreteZpk
from fsw.apps.rollout.antiskid import TORQUE_Q, WHEEL_LSB
from fsw.apps.rollout.brake_pressure import (VALVE_TRAVEL_M, friction_radius_m, torque_per_pa, DEMAND_HEADROOM_COUNTS, FILL_BELOW_BAR, FILL_TARGET_BAR, PRESS_FRAC,
                                     PRESS_LSB_BAR, SPOOL_LSB_M)
from fsw.apps.rollout.ground_path import OFFSET_LSB_M
from fsw.apps.rollout.heading import (ANGLE_LSB_RAD, AXIS_DIFF, AXIS_RUDDER, AXIS_STEER, HEADING_LSB_RAD,
                              PSI_FINE_LSB_RAD)
from fsw.apps.rollout.chain import ChainConfig


class FloatSos:
    """Float cascade of a DiscreteZpk (SI units), transposed direct form II per section."""

    def __init__(self, d: DiscreteZpk) -> None:
        self.sos = signal.zpk2sos(np.array(d.zeros), np.array(d.poles), d.k, pairing="nearest")
        self.s = np.zeros((len(self.sos), 2))

    def reset(self) -> None:
        self.s[:] = 0.0

    def step(self, x: float) -> float:
        for i, (b0, b1, b2, _, a1, a2) in enumerate(self.sos):
            s = self.s[i]
            y = b0 * x + s[0]
            s[0] = b1 * x - a1 * y + s[1]
            s[1] = b2 * x - a2 * y
            x = y
        return x


class FloatSeries:
    """Float integrator (clamped) + float cascade R(z), output clamped (SI)."""

    def __init__(self, d: DiscreteZpk, limit: float, margin: float = 1.0) -> None:
        poles = [0j if abs(p - 1) < 1e-12 else p for p in d.poles]
        rem = DiscreteZpk(d.zeros, tuple(poles), d.k, d.fs)
        self.r = FloatSos(rem)
        g = rem.k * np.prod([1 - z for z in rem.zeros]) / np.prod([1 - p for p in rem.poles])
        g = float(np.real(g))
        self.dirn = 1 if g > 0 else -1
        self.w_max = margin * limit / abs(g)
        self.limit = limit
        self.w = 0.0
        self.sat = 0
        self.y = 0.0

    def reset(self) -> None:
        self.r.reset()
        self.w = 0.0
        self.sat = 0
        self.y = 0.0

    def step(self, e: float) -> float:
        self.w = min(self.w_max, max(-self.w_max, self.w + e))
        y = self.r.step(self.w)
        self.sat = 1 if y > self.limit else (-1 if y < -self.limit else 0)
        self.y = min(self.limit, max(-self.limit, y))
        return self.y


class FloatRolloutChain:
    """Float twin of :class:`fsw.apps.rollout.chain.RolloutChain` (same calls, same units)."""

    def __init__(self, config: ChainConfig, tables) -> None:
        design = tables.DESIGN  # the same design inputs as the fixed-point tables, unquantized
        c = self.config = config
        self.gp = FloatSos(rc.ground_path_discrete())
        self.steer = FloatSeries(rc.heading_discrete("steering", design["HDG_ROLLOFF"]), design["STR_LIM"])
        self.brake = FloatSeries(rc.heading_discrete("brake", design["HDG_ROLLOFF"]), max(1.0, design["DIFF_LIM"]))
        self.rudder = FloatSeries(rc.heading_discrete("rudder", design["HDG_ROLLOFF"]), design["RUD_LIM"])
        self.press = [FloatSeries(rc.pressure_discrete(), VALVE_TRAVEL_M) for _ in range(2)]
        self.k = torque_per_pa(n_faces=c.n_faces)
        self.i = [0.0, 0.0]
        self.as_ = [0.0, 0.0]
        self.t = [0.0, 0.0]
        self.rise = [False, False]
        self.psi_cmd = self.dc = self.t_left = self.t_right = 0.0
        self.psi_ref, self.ramp_slope, self.ramp_left = 0.0, 0.0, 0   # command ramp (rad)
        tau = config.psi_cmd_tau_s
        self.lag_a, self.psi_lag = (1.0 if tau == 0 else 1.0 - math.exp(-1e-3 / tau)), 0.0
        # the flight slew moves whole PSI_FINE counts per tick: the same exact step here
        self.slew_step = max(1, round(config.psi_slew_rad_s * 1e-3 / PSI_FINE_LSB_RAD)) * PSI_FINE_LSB_RAD
        self.psi_slew, self.engaged = 0.0, 0
        # engagement transition: the same semi-implicit Euler model, unquantized (rad, rad/tick)
        w = config.psi_ref_wn_rad_s * 1e-3
        self.tr_k1, self.tr_k2, self.tr_x, self.tr_v = w * w, 2.0 * w, 0.0, 0.0
        # spin-up track demand (rad): the lateral velocity from the offset's increments, lagged
        self.trk_dt = config.guidance_div * 1e-3
        self.trk_a = 1.0 - math.exp(-self.trk_dt / config.track_tau_s)
        self.trk_started, self.trk_y, self.trk_rate, self.trk_value = False, 0, 0.0, 0.0
        self.p_dem_left = self.p_dem_right = 0.0
        self.xv_left = self.xv_right = self.delta_s = self.delta_r = 0
        self.n_sat = 0

    def saturations(self) -> dict:
        return {"any": self.n_sat}

    def reset_guidance(self) -> None:
        self.gp.reset()
        self.psi_cmd = 0.0
        self.psi_ref, self.ramp_slope, self.ramp_left = 0.0, 0.0, 0
        self.psi_lag = 0.0
        self.trk_started, self.trk_rate, self.trk_value = False, 0.0, 0.0

    def step_guidance(self, y: int) -> None:
        psi = self.gp.step(-y * OFFSET_LSB_M)
        lim = self.config.psi_limit_rad
        self.psi_cmd = min(lim, max(-lim, psi)) / PSI_FINE_LSB_RAD   # PSI_FINE counts (float)
        n = self.config.guidance_div
        self.ramp_slope = (self.psi_cmd * PSI_FINE_LSB_RAD - self.psi_ref) / n
        self.ramp_left = n
        if not self.trk_started:
            self.trk_started, self.trk_y = True, y
        self.trk_rate += ((y - self.trk_y) * OFFSET_LSB_M / self.trk_dt - self.trk_rate) * self.trk_a
        self.trk_y = y
        lim = self.config.track_limit_rad
        self.trk_value = -min(lim, max(-lim, self.config.track_gain_rad_per_mps * self.trk_rate))

    def _axis(self, ctl: FloatSeries, on: int, e: float) -> float:
        if on:
            return ctl.step(e)
        ctl.reset()
        return 0.0

    def _antiskid(self, w: list[int], w_ref: int, dc: float, armed: int) -> None:
        c = self.config
        if not armed:
            self.i = [0.0, 0.0]
            self.as_ = [0.0, 0.0]
            self.t = [0.0, 0.0]
            self.rise = [False, False]
            return
        ref = (1 - c.slip_target) * w_ref * WHEEL_LSB
        for j in (0, 1):
            e = w[j] * WHEEL_LSB - ref
            if not (e > 0 and (self.t[j] < self.as_[j] or self.rise[j])):
                self.i[j] = min(c.t_max_nm, max(0.0, self.i[j] + c.as_ki * e * 1e-3))
            want = min(c.t_max_nm, max(0.0, self.i[j] + c.as_kp * e))
            self.rise[j] = want > self.as_[j] + c.as_rise_nm_s * 1e-3
            self.as_[j] = min(want, self.as_[j] + c.as_rise_nm_s * 1e-3)
        base = min(self.as_)
        self.t = [min(self.as_[0], max(0.0, base - dc / 2)), min(self.as_[1], max(0.0, base + dc / 2))]

    def step_control(self, psi: int, w_left: int, w_right: int, w_ref: int, p_left: int,
                     p_right: int, armed: int, axes: int, wheels_ok: int, press_ok: int) -> None:
        c = self.config
        if self.ramp_left:
            self.ramp_left -= 1
            self.psi_ref = (self.psi_cmd * PSI_FINE_LSB_RAD if self.ramp_left == 0
                            else self.psi_ref + self.ramp_slope)
        self.psi_lag += (self.psi_ref - self.psi_lag) * self.lag_a
        if axes and not self.engaged:
            # bumpless engagement, as the flight chain: the slew starts at the command, the
            # difference to the measured heading decays through the transition model
            self.psi_slew = self.psi_lag
            self.tr_x, self.tr_v = psi * PSI_FINE_LSB_RAD - self.psi_lag, 0.0
        self.engaged = 1 if axes else 0
        self.psi_slew += max(-self.slew_step, min(self.slew_step, self.psi_lag - self.psi_slew))
        target = 0.0 if armed else self.trk_value
        self.tr_v += self.tr_k1 * (target - self.tr_x) - self.tr_k2 * self.tr_v
        self.tr_x += self.tr_v
        ref = max(-math.pi, min(math.pi, self.psi_slew + self.tr_x))
        e = max(-math.pi, min(math.pi, ref - psi * PSI_FINE_LSB_RAD))
        n = bin(axes & (AXIS_STEER | AXIS_RUDDER | AXIS_DIFF)).count("1")
        e = e / n if n else 0.0   # each active axis' share of the error (fsw.apps.rollout.heading)
        d_s = self._axis(self.steer, axes & AXIS_STEER, e)
        d_c = self._axis(self.brake, axes & AXIS_DIFF, e)
        d_r = self._axis(self.rudder, axes & AXIS_RUDDER, e)
        self.delta_s = round(d_s / ANGLE_LSB_RAD)
        self.delta_r = round(d_r / ANGLE_LSB_RAD)
        self.dc = d_c / TORQUE_Q.lsb
        if wheels_ok:
            self._antiskid([w_left, w_right], w_ref, d_c, armed)
        else:
            self._antiskid([0, 0], 0, 0.0, 0)
        self.t_left, self.t_right = self.t[0] / TORQUE_Q.lsb, self.t[1] / TORQUE_Q.lsb
        pmax = (4095 - DEMAND_HEADROOM_COUNTS) * PRESS_LSB_BAR * 1e5
        p_dem = [min(pmax, c.pztp_bar * 1e5 + t / self.k) for t in self.t]     # Pa
        q = PRESS_LSB_BAR * 1e5 / (1 << PRESS_FRAC)
        self.p_dem_left, self.p_dem_right = p_dem[0] / q, p_dem[1] / q
        if armed and wheels_ok and press_ok:
            meas = [p_left * PRESS_LSB_BAR * 1e5, p_right * PRESS_LSB_BAR * 1e5]
            fill = [m < (c.pztp_bar + FILL_BELOW_BAR) * 1e5 for m in meas]
            dem = [min(p_dem[j], (c.pztp_bar + FILL_TARGET_BAR) * 1e5) if fill[j] else p_dem[j] for j in (0, 1)]
            xv = [self.press[0].step(dem[0] - meas[0]), self.press[1].step(dem[1] - meas[1])]
        else:
            for p in self.press:
                p.reset()
            xv = [-VALVE_TRAVEL_M, -VALVE_TRAVEL_M]
        self.xv_left = round(xv[0] / SPOOL_LSB_M)
        self.xv_right = round(xv[1] / SPOOL_LSB_M)
