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

import numpy as np

from plant_sim.rollout.jit import compiled
from plant_sim.rollout.params import RHO_SL, VehicleParams


#: the aerodynamic constants in the order of :func:`aero_forces`' coefficient array (SI units:
#: ``qs``, ``qsb``, ``qsc`` are q S, q S b and q S c per (m/s)^2; ``half_b``, ``half_c`` in m)
AERO_FIELDS = ("qs", "qsb", "qsc", "half_b", "half_c", "cl", "cd", "cm0", "cm_q", "cy_beta",
               "cn_beta", "cl_beta", "cl_p", "cn_r", "cy_dr", "cn_dr")
_QS, _QSB, _QSC, _HALF_B, _HALF_C, _CL, _CD, _CM0, _CM_Q, _CY_BETA, _CN_BETA, _CL_BETA, _CL_P, \
    _CN_R, _CY_DR, _CN_DR = range(len(AERO_FIELDS))


class AeroModel:
    """Constant-coefficient aerodynamics (forces N and moments N m in body axes).

    ``coef`` holds the constants of :data:`AERO_FIELDS` as a float64 array, for :func:`aero_forces`.
    """

    __slots__ = (*AERO_FIELDS, "coef")

    def __init__(self, prm: VehicleParams) -> None:
        self.qs = 0.5 * RHO_SL * prm.area_m2  # times V^2 gives q S
        self.qsb = self.qs * prm.span_m
        self.qsc = self.qs * prm.chord_m
        self.half_b = 0.5 * prm.span_m
        self.half_c = 0.5 * prm.chord_m
        for name in AERO_FIELDS[5:]:
            setattr(self, name, getattr(prm, name))
        self.coef = np.array([getattr(self, name) for name in AERO_FIELDS], dtype=np.float64)

    def forces(self, ua: float, va: float, wa: float, p: float, q: float, r: float,
               delta_r: float) -> tuple[float, float, float, float, float, float]:
        """Aerodynamic (X, Y, Z, L, M, N) in body axes: :func:`aero_forces` with these constants."""
        return aero_forces(self.coef, ua, va, wa, p, q, r, delta_r)

    def drag(self, v_mps: float) -> float:
        """Aerodynamic drag at airspeed v with no sideslip, N."""
        return self.qs * v_mps * v_mps * self.cd


@compiled
def aero_forces(k, ua: float, va: float, wa: float, p: float, q: float, r: float,
                delta_r: float) -> tuple[float, float, float, float, float, float]:
    """Aerodynamic (X, Y, Z, L, M, N) in body axes (N, N m) at air-relative body velocity
    (ua, va, wa) (m/s) and body rates (p, q, r) (rad/s), with the constants ``k`` laid out as
    :data:`AERO_FIELDS`.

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
    qs = k[_QS] * v2
    lift = qs * k[_CL]
    drag = qs * k[_CD]
    x = -drag * ca + lift * sa
    z = -lift * ca - drag * sa
    y = qs * (k[_CY_BETA] * beta + k[_CY_DR] * delta_r)
    inv_v = 1.0 / v
    qsb = k[_QSB] * v2
    l_m = qsb * (k[_CL_BETA] * beta + k[_CL_P] * p * k[_HALF_B] * inv_v)
    m_m = k[_QSC] * v2 * (k[_CM0] + k[_CM_Q] * q * k[_HALF_C] * inv_v)
    n_m = qsb * (k[_CN_BETA] * beta + k[_CN_R] * r * k[_HALF_B] * inv_v
                 + k[_CN_DR] * delta_r)
    return x, y, z, l_m, m_m, n_m


@compiled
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


@compiled
def euler_rates(p: float, q: float, r: float, sphi: float, cphi: float, stheta: float,
                ctheta: float) -> tuple[float, float, float]:
    """Euler angle rates (phi', theta', psi') from body rates, eq 4.2, rad/s."""
    a = q * sphi + r * cphi
    inv_c = 1.0 / ctheta
    return p + a * stheta * inv_c, q * cphi - r * sphi, a * inv_c
