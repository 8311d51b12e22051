"""Tricycle landing gear of the roll-out plant: shock absorbers and wheel spin (section 4.1.2).

Shock absorbers are linear spring-dampers along the inertial vertical, one per leg, fully
extended at touchdown (chapter 5): the compression ``d`` (m) is how far the leg's contact point
would sit below the runway, ``d_dot`` its rate; the vertical load is ``k d + c d_dot`` when in
contact, never negative (a strut cannot pull the aircraft down). The tyre's own vertical
stiffness only sets its crush ``S = F_z / k_tyre`` and so the effective rolling radius
``R_e = R_r - S`` of the wheel equations.

Main wheels (section 4.1.2): ``I_w omega' = -T_b + F_x (R_r - S_m)`` with ``F_x`` the tyre's
longitudinal ground force (positive spins the wheel up) and ``T_b`` the brake friction torque:
the brake is dry friction of capacity ``T_cap`` (N m, from the brake model) opposing rotation.
A turning wheel feels ``T_b = T_cap``; a stopped wheel stays locked (``omega = 0``) as long as
the torque needed to hold it, ``F_x R_e``, does not exceed ``T_cap`` (the stick/slip logic is in
:class:`WheelLock`, decided once per tick, so it cannot chatter within a step).

Nose wheel: the thesis prints ``I_w omega' + C_wn omega = V_x / (R_r - S_n)``, whose two sides
do not have the same unit (N m against rad/s). Read with ``C_wn`` multiplying the speed error,
``I_w omega' = C_wn (V_x / R_e - omega)``, it is a first-order lag of time constant
``I_w / C_wn = 0.25 s`` towards the free-rolling speed: a dimensionally consistent free-rolling
nose wheel, spun up by the runway without a brake. Like the printed equation it has no tyre
force term, so the nose tyre is taken free rolling (slip ratio 0, rolling resistance only)
and its spin-up reaction on the aircraft is neglected (with the printed I_w = 20 kg m^2 a
friction-limited spin-up would take seconds and leave the nose tyre without side force).
"""

from __future__ import annotations

from plant_sim.rollout.jit import compiled


@compiled
def strut_force(k_n_m: float, c_ns_m: float, d_m: float, d_dot_m_s: float) -> float:
    """Vertical load of a shock absorber, N: spring-damper in compression, zero off the ground."""
    if d_m <= 0.0:
        return 0.0
    f = k_n_m * d_m + c_ns_m * d_dot_m_s
    return f if f > 0.0 else 0.0


def main_wheel_accel(fx_ground_n: float, re_m: float, t_cap_nm: float, locked: bool,
                     inertia_kgm2: float) -> float:
    """Spin acceleration of a braked main wheel, rad/s^2 (``I_w omega' = -T_b + F_x R_e``).

    ``fx_ground_n`` is the runway's longitudinal force on the tyre, positive backwards on the
    contact patch (it spins the wheel up); a locked wheel does not accelerate.
    """
    if locked:
        return 0.0
    return (fx_ground_n * re_m - t_cap_nm) / inertia_kgm2


def nose_wheel_accel(vx_mps: float, omega_rad_s: float, re_m: float, c_wn: float,
                     inertia_kgm2: float) -> float:
    """Nose-wheel spin acceleration, rad/s^2: ``I_w omega' = C_wn (V_x / R_e - omega)``."""
    return c_wn * (vx_mps / re_m - omega_rad_s) / inertia_kgm2


class WheelLock:
    """Stick/slip state of one braked wheel, updated once per tick (not inside the integrator).

    A wheel locks when its speed reaches zero under braking; it unlocks when the tyre torque
    that would be needed to hold it, ``F_x R_e`` (N m), exceeds the brake capacity.
    """

    __slots__ = ("locked", "events")

    def __init__(self) -> None:
        self.locked = False
        self.events = 0

    def before_step(self, hold_torque_nm: float, t_cap_nm: float) -> None:
        """Release a locked wheel whose holding torque exceeds the brake capacity."""
        if self.locked and hold_torque_nm > t_cap_nm:
            self.locked = False

    def after_step(self, omega_rad_s: float, t_cap_nm: float) -> float:
        """Clamp a wheel that reached zero speed, locking it if braked; returns the speed.

        A wheel standing still with no brake torque (touchdown, before the tyre is loaded) is
        only clamped, not counted as a lock event.
        """
        if omega_rad_s <= 0.0:
            if t_cap_nm > 0.0 and not self.locked:
                self.locked = True
                self.events += 1
            return 0.0
        return omega_rad_s
