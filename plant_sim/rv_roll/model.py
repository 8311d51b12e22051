"""Reentry-vehicle roll, pitch and coning dynamics of seed 000 (eqs 6-10), with its thrusters.

US customary units throughout: ft, lbf, slug, s, rad. State and equations:

* roll (eq 6):   Ix p' = 2 rm f - N_th y0 (c * theta sin(phi) + alpha_t)
* roll angle relative to the coning plane (eq 7): phi' = p - psi' cos(theta)
* body roll angle: Phi' = p (the angle the out-of-plane trim rotates through; see below)
* pitch (eq 8):  I theta'' - M_q theta' - M_th theta = -M_th alpha_t cos(Phi)
* coefficients (eq 9): N_th = CN_th S q', M_q = CM_q S l^2 q' / (2V), M_th = CM_th S l q'
* coning rate (eq 10): psi' = sqrt(-M_th / I)
* thrusters (eq 35): tau f' + f = F0 u(t - T_Td), f the thrust of each nozzle of the firing pair;
  the control torque is L_u = 2 rm f and the total impulse is the integral of 2 |f|.

Choices the OCR leaves open, and why:

* The pitch forcing is printed "cos pt". The trim angle alpha_t is fixed in the body and so
  turns at the body roll rate p, so the forcing angle is the integral of p (``Phi``), not the
  relative angle phi of eq 7 (which turns at p - psi'): with cos(phi) the pitch oscillator,
  whose natural frequency is psi', would resonate at p = 2 psi' instead of at p = psi', and
  the document's Figures 7-9 show the angle of attack growing "whenever the roll rate equals
  the yaw rate".
* The pitch damping CM_q is illegible. CM_q = -1.0 /rad (reference length l, rate normalised
  by 2V) gives a damping ratio near 0.045 at peak q', so a resonance amplifies the trim angle
  about elevenfold: a 1 deg trim then peaks near the 12.75 deg of Figure 9. It is a parameter.
* ``c`` (``vehicle.pitch_coupling``, default 1) scales the lock-in term theta sin(phi); 0 drops
  it, which is the analysis' own assumption (p far from psi').

Integration: classical RK4 with a fixed step equal to the base tick (1 ms by default), u held
constant over the step (the valve command of that tick) and q', V held at their value at the
start of the step. At peak q' the coning rate is about 106 rad/s, so h*omega = 0.11 and RK4's
amplitude and phase errors per step are of order (h*omega)^5/120 = 1e-7; over a 60 s run they
stay below 1e-2 rad in phase. ``tests/plant_sim/test_rv_roll.py`` checks this by halving the step.
With tau = 0 the thrust follows u instantly (f = F0 u) and is not integrated.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass


@dataclass(frozen=True)
class RvRollParams:
    """Vehicle (Table I), asymmetry, thruster and sensor parameters, in document units."""

    S_ft2: float = 0.852
    I_slugft2: float = 3.61
    Ix_slugft2: float = 0.225
    l_ft: float = 4.58
    CN_theta_per_rad: float = 1.433
    CM_theta_per_rad: float = -0.1347
    CM_q_per_rad: float = -1.0
    y0_ft: float = 0.0
    alpha_t_rad: float = 0.0
    p0_rad_s: float = 18.8
    theta0_rad: float = 0.0
    pitch_coupling: float = 1.0
    F0_lbf: float = 10.0
    rm_ft: float = 0.5
    tau_s: float = 0.05
    thruster_dead_ticks: int = 0
    sensor_delay_ticks: int = 0
    sensor_noise_rad_s: float = 0.0
    sensor_seed: int = 0
    sensor_lsb_rad_s: float = 2.0 ** -7
    sensor_range_rad_s: float = 256.0


class RvRollPlant:
    """The vehicle's state, advanced one tick at a time by :meth:`step`.

    ``q_psf`` and ``V_fps`` are supplied per tick by the caller (the environment profile).
    Attributes after a step: ``p`` (rad/s), ``phi``, ``Phi``, ``theta`` (rad), ``theta_dot``,
    ``f`` (lbf), ``impulse`` (lbf s), ``psi_dot`` (rad/s), ``u_applied`` (valve state at the nozzle).
    """

    def __init__(self, params: RvRollParams, dt_s: float) -> None:
        self.prm = params
        self.dt = dt_s
        self.p = params.p0_rad_s
        self.phi = 0.0
        self.Phi = 0.0
        self.theta = params.theta0_rad
        self.theta_dot = 0.0
        self.f = 0.0
        self.impulse = 0.0
        self.psi_dot = 0.0
        self.u_applied = 0
        self._u_line = [0] * max(1, params.thruster_dead_ticks)
        self._u_i = 0
        self._p_line = [params.p0_rad_s] * max(1, params.sensor_delay_ticks)
        self._p_i = 0
        self._rng = random.Random(params.sensor_seed)

    def measure(self) -> int:
        """Roll-rate gyro output as a raw integer of ``sensor_lsb_rad_s`` (delayed, noisy, quantized)."""
        prm = self.prm
        p = self.p
        if prm.sensor_delay_ticks:
            i = self._p_i
            p, self._p_line[i] = self._p_line[i], p
            self._p_i = (i + 1) % prm.sensor_delay_ticks
        if prm.sensor_noise_rad_s:
            p += self._rng.gauss(0.0, prm.sensor_noise_rad_s)
        p = max(-prm.sensor_range_rad_s, min(prm.sensor_range_rad_s - prm.sensor_lsb_rad_s, p))
        return int(math.floor(p / prm.sensor_lsb_rad_s + 0.5))

    def step(self, u: int, q_psf: float, V_fps: float) -> None:
        """Advance one tick with valve command ``u`` in {-1, 0, 1} at dynamic pressure q', speed V."""
        prm = self.prm
        if prm.thruster_dead_ticks:
            i = self._u_i
            u, self._u_line[i] = self._u_line[i], u
            self._u_i = (i + 1) % prm.thruster_dead_ticks
        self.u_applied = u
        S, l, I, Ix = prm.S_ft2, prm.l_ft, prm.I_slugft2, prm.Ix_slugft2
        n_y0 = prm.CN_theta_per_rad * S * q_psf * prm.y0_ft
        m_q = prm.CM_q_per_rad * S * l * l * q_psf / (2.0 * V_fps) / I if V_fps > 0 else 0.0
        m_th = prm.CM_theta_per_rad * S * l * q_psf / I
        psi_dot = math.sqrt(-m_th) if m_th < 0 else 0.0
        alpha_t = prm.alpha_t_rad
        c = prm.pitch_coupling
        two_rm = 2.0 * prm.rm_ft
        tau = prm.tau_s
        f_cmd = prm.F0_lbf * u
        sin, cos = math.sin, math.cos
        # RK4, the four evaluations of eqs 6-8 and 35 written out (no per-tick closure, tuple or
        # list): the same float operations in the same order as one derivative function would
        # do, so the state is bit-identical to it (the run digests of tests/tools/test_digest.py)
        m_th_at = m_th * alpha_t
        h = self.dt
        hh = 0.5 * h
        p0, phi0, Phi0, th0, thd0 = self.p, self.phi, self.Phi, self.theta, self.theta_dot
        f0 = self.f if tau > 0 else f_cmd
        # k1 at y
        a1 = (two_rm * f0 - n_y0 * (c * th0 * sin(phi0) + alpha_t)) / Ix
        b1 = p0 - psi_dot * cos(th0)
        d1 = m_q * thd0 + m_th * th0 - m_th_at * cos(Phi0)
        e1 = (f_cmd - f0) / tau if tau > 0 else 0.0
        g1 = 2.0 * abs(f0)
        # k2 at y + h/2 k1
        p, phi, Phi, th, thd, f = (p0 + hh * a1, phi0 + hh * b1, Phi0 + hh * p0, th0 + hh * thd0,
                                   thd0 + hh * d1, f0 + hh * e1)
        a2 = (two_rm * f - n_y0 * (c * th * sin(phi) + alpha_t)) / Ix
        b2 = p - psi_dot * cos(th)
        c2, t2 = p, thd
        d2 = m_q * thd + m_th * th - m_th_at * cos(Phi)
        e2 = (f_cmd - f) / tau if tau > 0 else 0.0
        g2 = 2.0 * abs(f)
        # k3 at y + h/2 k2
        p, phi, Phi, th, thd, f = (p0 + hh * a2, phi0 + hh * b2, Phi0 + hh * c2, th0 + hh * t2,
                                   thd0 + hh * d2, f0 + hh * e2)
        a3 = (two_rm * f - n_y0 * (c * th * sin(phi) + alpha_t)) / Ix
        b3 = p - psi_dot * cos(th)
        c3, t3 = p, thd
        d3 = m_q * thd + m_th * th - m_th_at * cos(Phi)
        e3 = (f_cmd - f) / tau if tau > 0 else 0.0
        g3 = 2.0 * abs(f)
        # k4 at y + h k3
        p, phi, Phi, th, thd, f = (p0 + h * a3, phi0 + h * b3, Phi0 + h * c3, th0 + h * t3,
                                   thd0 + h * d3, f0 + h * e3)
        a4 = (two_rm * f - n_y0 * (c * th * sin(phi) + alpha_t)) / Ix
        b4 = p - psi_dot * cos(th)
        c4, t4 = p, thd
        d4 = m_q * thd + m_th * th - m_th_at * cos(Phi)
        e4 = (f_cmd - f) / tau if tau > 0 else 0.0
        g4 = 2.0 * abs(f)
        h6 = h / 6.0
        self.p = p0 + h6 * (a1 + 2.0 * (a2 + a3) + a4)
        self.phi = phi0 + h6 * (b1 + 2.0 * (b2 + b3) + b4)
        self.Phi = Phi0 + h6 * (p0 + 2.0 * (c2 + c3) + c4)
        self.theta = th0 + h6 * (thd0 + 2.0 * (t2 + t3) + t4)
        self.theta_dot = thd0 + h6 * (d1 + 2.0 * (d2 + d3) + d4)
        self.f = f0 + h6 * (e1 + 2.0 * (e2 + e3) + e4)
        self.impulse += h6 * (g1 + 2.0 * (g2 + g3) + g4)
        if tau <= 0:
            self.f = f_cmd
        self.psi_dot = psi_dot

    def aero_roll_torque(self, q_psf: float) -> float:
        """Steady aerodynamic roll torque -N_th y0 alpha_t (eq 12), ft lbf."""
        prm = self.prm
        return -prm.CN_theta_per_rad * prm.S_ft2 * q_psf * prm.y0_ft * prm.alpha_t_rad
