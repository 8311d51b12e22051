"""Antiskid torque regulators of the two main wheels and the brake torque split (4.1.3).

The reference ``w_ref`` is the speed a free-rolling main wheel would turn at
(:mod:`fsw.apps.rollout.wheel_reference`: the INS ground speed over the loaded rolling radius, or the
nose wheel): the slip ratio of a main wheel is ``1 - w_main / w_ref``, so the slip target
``s*`` (0.1, chapter 5) is met when ``w_main = (1 - s*) w_ref``. No division: per wheel the
regulator works on the error ``e = w_main - (1 - s*) w_ref`` (rad/s), positive while the wheel
slips less than the target. A PI on ``e``, clamped to ``[0, T_max]`` (4000 N m, Table 4.3), gives the torque the
slip target allows, ``T_as``; it runs from the brake-on time (2 s after touchdown), before
which it is reset to zero. The final demand of each wheel is the symmetric base
``min(T_as_left, T_as_right)`` plus or minus half the differential demand
``delta_c = T_right - T_left`` of the heading loop, limited to ``[0, T_as]`` of that wheel:
the heading loop can take torque off a wheel but never push it beyond its slip limit.

Brake application: the allowance ``T_as`` may rise by at most ``rise_nm_s`` (N m/s: 10 kN m/s,
4000 N m in 0.4 s) and fall at once: at brake-on the PI alone jumped to the 4000 N m limit for
~0.15 s (the wheels turning free give the largest error), a torque spike that the wheel's spin
inertia turns into a slip overshoot; releasing is never slowed.

Anti-windup: a wheel's integrator holds while ``e > 0`` and either its final demand sits below
its ``T_as`` (the antiskid is not the binding limit) or, at the previous tick, the rise limit
held ``T_as`` back (otherwise the integral ran ahead of the rising allowance at brake-on, to the
4000 N m limit, and a wheel that then hit a puddle kept its torque rising for 10 ms and
unwound it over 30 ms instead of being released at once; with the learned speed reference the
brake-on error is the full 10 % target), so ``T_as`` stays near the torque
actually applied and a sudden loss of friction meets a regulator that can react at once.

Scaling: wheel speeds in :data:`WHEEL_LSB` (rad/s per count of ``WHEEL_SPEED.W_*``), the
target factor ``1 - s*`` in Q15, the error in counts; torques in :data:`TORQUE_Q`
(N m, 4 fractional bits, 32-bit); the proportional gain is a Q16 multiplier, the integral
an :class:`fsw.filters.Integrator` (30 extra fractional bits, clamped: exact to 2**-30 LSB).
"""

from __future__ import annotations

from fsw.filters import Integrator
from fsw.fixedpoint import QFormat

WHEEL_LSB = 0.005             #: rad/s per count (WHEEL_SPEED.W_LEFT/W_RIGHT/W_NOSE)
TORQUE_Q = QFormat(32, 4)     #: brake torque demands, N m
ROLLING_RADIUS_M = 0.275      #: Rr of section 4.1.2, main and nose wheels alike
T_MAX_NM = 4000.0             #: Table 4.3 maximum brake torque
_KP_SHIFT = 16
_SLIP_SHIFT = 15


class AntiskidBrakes:
    """``step(w_left, w_right, w_ref, dc_q4, armed)``: sets ``t_left``, ``t_right`` (TORQUE_Q).

    ``armed`` != 0 after the brake-on time; ``dc_q4`` is the differential torque demand.
    """

    __slots__ = ("dt", "m_ref", "kp", "int_l", "int_r", "t_max", "rise", "as_l", "as_r", "t_left", "t_right",
                 "e_l", "e_r", "hold_l", "hold_r", "rise_l", "rise_r")

    def __init__(self, slip_target: float = 0.1, kp_nm_per_rad_s: float = 60.0,
                 ki_nm_per_rad: float = 1500.0, t_max_nm: float = T_MAX_NM,
                 dt: float = 0.001, rise_nm_s: float = 10000.0) -> None:
        self.dt = dt
        self.int_l = Integrator(1.0, dt, 0, 1)
        self.int_r = Integrator(1.0, dt, 0, 1)
        self.as_l = self.as_r = self.t_left = self.t_right = 0
        self.e_l = self.e_r = 0
        self.hold_l = self.hold_r = 0
        self.rise_l = self.rise_r = 0
        self.configure(slip_target, kp_nm_per_rad_s, ki_nm_per_rad, t_max_nm, rise_nm_s)

    def configure(self, slip_target: float, kp_nm_per_rad_s: float, ki_nm_per_rad: float,
                  t_max_nm: float, rise_nm_s: float) -> None:
        """New target, gains, limit and rise rate between steps (parameters in flight): the
        regulators' states are kept."""
        if not 0.0 < slip_target < 0.5:
            raise ValueError(f"slip target {slip_target} is out of (0, 0.5)")
        if kp_nm_per_rad_s < 0 or ki_nm_per_rad <= 0:
            raise ValueError("antiskid gains must be kp >= 0, ki > 0")
        if rise_nm_s <= 0:
            raise ValueError("antiskid torque rise rate must be positive")
        self.m_ref = round((1.0 - slip_target) * (1 << _SLIP_SHIFT))
        lsb_per_count = WHEEL_LSB / TORQUE_Q.lsb   # TORQUE_Q LSB per (N m / rad/s) per count
        self.kp = round(kp_nm_per_rad_s * lsb_per_count * (1 << _KP_SHIFT))
        self.t_max = TORQUE_Q.from_float(t_max_nm)
        self.rise = max(1, TORQUE_Q.from_float(rise_nm_s * self.dt))
        self.int_l.configure(ki_nm_per_rad * lsb_per_count, self.dt, 0, self.t_max)
        self.int_r.configure(ki_nm_per_rad * lsb_per_count, self.dt, 0, self.t_max)

    def reset(self) -> None:
        """Brakes released, regulators at zero."""
        self.int_l.reset()
        self.int_r.reset()
        self.as_l = self.as_r = self.t_left = self.t_right = 0
        self.e_l = self.e_r = 0
        self.hold_l = self.hold_r = 0
        self.rise_l = self.rise_r = 0

    def step(self, w_left: int, w_right: int, w_ref: int, dc_q4: int, armed: int) -> None:
        if not armed:
            self.reset()
            return
        ref = (w_ref * self.m_ref + (1 << (_SLIP_SHIFT - 1))) >> _SLIP_SHIFT
        e_l = w_left - ref
        e_r = w_right - ref
        self.e_l = e_l
        self.e_r = e_r
        hold_l = 1 if (e_l > 0 and (self.t_left < self.as_l or self.rise_l)) else 0
        hold_r = 1 if (e_r > 0 and (self.t_right < self.as_r or self.rise_r)) else 0
        self.hold_l = hold_l
        self.hold_r = hold_r
        a_l = self.int_l.step(e_l, hold_l) + ((e_l * self.kp + (1 << (_KP_SHIFT - 1))) >> _KP_SHIFT)
        a_r = self.int_r.step(e_r, hold_r) + ((e_r * self.kp + (1 << (_KP_SHIFT - 1))) >> _KP_SHIFT)
        if a_l > self.t_max:
            a_l = self.t_max
        elif a_l < 0:
            a_l = 0
        if a_r > self.t_max:
            a_r = self.t_max
        elif a_r < 0:
            a_r = 0
        self.rise_l = self.rise_r = 0
        if a_l > self.as_l + self.rise:
            a_l = self.as_l + self.rise
            self.rise_l = 1
        if a_r > self.as_r + self.rise:
            a_r = self.as_r + self.rise
            self.rise_r = 1
        self.as_l = a_l
        self.as_r = a_r
        base = a_l if a_l < a_r else a_r
        half = (dc_q4 + 1) >> 1
        t_l = base - half
        t_r = base + dc_q4 - half
        if t_l > a_l:
            t_l = a_l
        elif t_l < 0:
            t_l = 0
        if t_r > a_r:
            t_r = a_r
        elif t_r < 0:
            t_r = 0
        self.t_left = t_l
        self.t_right = t_r
