"""Rigid aircraft of the roll-out plant: 6-DOF body-axis dynamics, kinematics, aero, thrust.

Frames (section 4.1.2, Figure 4.9): inertial x along the runway centre line, y to the right,
z down (runway surface at z = 0); the "vertical local" (heading) frame turned by psi about z;
body axes classical (x forward, y right, z down), reached by the Euler angles psi, theta, phi.

Dynamics in body axes with a diagonal inertia tensor (the products of inertia are unknown and
taken zero; gyroscopic effects of the engines are neglected, chapter 4 hypothesis)::

    m (u' + q w - r v) = X,   m (v' + r u - p w) = Y,   m (w' + p v - q u) = Z
    Ixx p' = L - (Izz - Iyy) q r,   Iyy q' = M - (Ixx - Izz) p r,   Izz r' = N - (Iyy - Ixx) p q

Kinematics (eqs 4.1-4.2): ``v_E = T_BE v_B`` and ``(phi, theta, psi)' = T Omega_B`` with
``T = [[1, sin(phi) tan(theta), cos(phi) tan(theta)], [0, cos(phi), -sin(phi)],
[0, sin(phi)/cos(theta), cos(phi)/cos(theta)]]``.

Aerodynamics: constant coefficients (chapter 4 hypothesis) at the air-relative velocity, which
includes the lateral gust: the air moves along inertial +y at ``vg`` (m/s), so a gust gives
negative sideslip and, with ``Cn_beta > 0``, a nose-left (weathervane) yawing moment.
Thrust acts along body x through the CG (symmetric thrust, chapter 4 hypothesis).
"""

from __future__ import annotations

import math

from plant_sim.rollout.params import RHO_SL, VehicleParams


class AeroModel:
    """Constant-coefficient aerodynamics (forces N and moments N m in body axes)."""

    __slots__ = ("qs", "qsb", "qsc", "half_b", "half_c", "cl", "cd", "cm0", "cm_q", "cy_beta",
                 "cn_beta", "cl_beta", "cl_p", "cn_r", "cy_dr", "cn_dr")

    def __init__(self, prm: VehicleParams) -> None:
        self.qs = 0.5 * RHO_SL * prm.area_m2  # times V^2 gives q S
        self.qsb = self.qs * prm.span_m
        self.qsc = self.qs * prm.chord_m
        self.half_b = 0.5 * prm.span_m
        self.half_c = 0.5 * prm.chord_m
        for name in ("cl", "cd", "cm0", "cm_q", "cy_beta", "cn_beta", "cl_beta", "cl_p", "cn_r",
                     "cy_dr", "cn_dr"):
            setattr(self, name, getattr(prm, name))

    def forces(self, ua: float, va: float, wa: float, p: float, q: float, r: float,
               delta_r: float) -> tuple[float, float, float, float, float, float]:
        """Aerodynamic (X, Y, Z, L, M, N) in body axes at air-relative body velocity (ua, va, wa).

        Lift and drag are taken in the wind axes of the angle of attack (drag along minus the
        relative wind in the body x-z plane, lift normal to it); the side force and the
        moments use the sideslip ``beta = asin(va / V)`` and the rates made dimensionless with
        ``b / 2V`` and ``c / 2V``. ``delta_r`` > 0 (trailing edge left) yaws the nose left.
        """
        v2 = ua * ua + va * va + wa * wa
        if v2 < 1e-6:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        v = math.sqrt(v2)
        beta = math.asin(va / v)
        vxz = math.sqrt(ua * ua + wa * wa)
        ca = ua / vxz if vxz > 0 else 1.0
        sa = wa / vxz if vxz > 0 else 0.0
        qs = self.qs * v2
        lift = qs * self.cl
        drag = qs * self.cd
        x = -drag * ca + lift * sa
        z = -lift * ca - drag * sa
        y = qs * (self.cy_beta * beta + self.cy_dr * delta_r)
        inv_v = 1.0 / v
        qsb = self.qsb * v2
        l_m = qsb * (self.cl_beta * beta + self.cl_p * p * self.half_b * inv_v)
        m_m = self.qsc * v2 * (self.cm0 + self.cm_q * q * self.half_c * inv_v)
        n_m = qsb * (self.cn_beta * beta + self.cn_r * r * self.half_b * inv_v
                     + self.cn_dr * delta_r)
        return x, y, z, l_m, m_m, n_m

    def drag(self, v_mps: float) -> float:
        """Aerodynamic drag at airspeed v with no sideslip, N."""
        return self.qs * v_mps * v_mps * self.cd


def rigid_body_rates(m: float, ixx: float, iyy: float, izz: float, fx: float, fy: float,
                     fz: float, ml: float, mm: float, mn: float, u: float, v: float, w: float,
                     p: float, q: float, r: float) -> tuple[float, float, float, float, float, float]:
    """Body-axis accelerations (u', v', w', p', q', r') from total forces (N) and moments (N m)."""
    inv_m = 1.0 / m
    return (fx * inv_m + r * v - q * w,
            fy * inv_m + p * w - r * u,
            fz * inv_m + q * u - p * v,
            (ml - (izz - iyy) * q * r) / ixx,
            (mm - (ixx - izz) * p * r) / iyy,
            (mn - (iyy - ixx) * p * q) / izz)


def euler_rates(p: float, q: float, r: float, sphi: float, cphi: float, stheta: float,
                ctheta: float) -> tuple[float, float, float]:
    """Euler angle rates (phi', theta', psi') from body rates, eq 4.2, rad/s."""
    a = q * sphi + r * cphi
    inv_c = 1.0 / ctheta
    return p + a * stheta * inv_c, q * cphi - r * sphi, a * inv_c
