"""The rolling airframe of seed 002 in body axes (eqs 1-2 of the document, with Ixx), stepped per tick.

The document "always computed [the dynamics] in the body axis system because the fins and
aerodynamics are truly attached to the body"; so does :class:`SpinPlant`. States (SI):
forward speed U, side and normal velocities V, W (m/s), body pitch and yaw rates Q, R
(rad/s), body fin deflections dP, dY (rad). The roll rate P is constant (``Ixx P' = M_x = 0``)
and the roll angle is ``phi = P t`` (the roll-stabilized frame starts aligned with the body).
Equations, with ``P`` constant and no gravity (section VIII)::

    U' = R V - Q W                      (speed "free"; 0 when "constant")
    V' = F_y / m - R U + P W
    W' = F_z / m - P V + Q U
    Q' = (M_y - (Ixx - I) P R) / I
    R' = (M_z - (I - Ixx) P Q) / I
    dP' = w_a (sat(dP_c) - dP),  dY' = w_a (sat(dY_c) - dY)

    F_y = Z_alpha beta, F_z = Z_alpha alpha, M_y = M_alpha alpha + M_delta dP,
    M_z = -M_alpha beta + M_delta dY        (Y_beta = Z_alpha, N_beta = -M_alpha, N_delta = M_delta)

with ``alpha = atan(W/U)``, ``beta = atan(V/U)`` (aero "atan") or ``W/U``, ``V/U`` ("linear").
The fin actuators are first-order lags toward the command clipped to the position limit, so
the fin position never leaves ``[-limit, +limit]``. Sensors (perfect, at the CG): body
accelerations ``A_y = F_y/(m g)``, ``A_z = F_z/(m g)`` in G, rates Q and R in rad/s, and the
roll angle as a BAM32 integer (``round(phi / 2 pi * 2**32) mod 2**32``, as on the wire).

Integration: classical RK4, ``substeps`` steps per tick, fin commands held over the tick
(zero-order hold in body axes, as the flight software delivers them).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

from plant_sim.spin.params import DEFAULT, DT_S, G_MPS2, RK4_SUBSTEPS, SpinSettings

BAM32 = 1 << 32  # counts per revolution of the roll-angle word


@dataclass(frozen=True)
class Sensors:
    """What the autopilot measures at one tick (body axes)."""

    ay_g: float
    az_g: float
    q_rad_s: float
    r_rad_s: float
    phi_bam32: int


def bam32(phi_rad: float) -> int:
    """Roll angle as an unsigned 32-bit binary angle: ``round(phi / 2 pi * 2**32) mod 2**32``."""
    return round(phi_rad / (2.0 * math.pi) * BAM32) % BAM32


class SpinPlant:
    """Body-axis airframe, fin actuators and sensors; :meth:`step` advances one tick of ``dt_s`` s."""

    def __init__(self, settings: SpinSettings = DEFAULT, dt_s: float = DT_S,
                 substeps: int = RK4_SUBSTEPS, phi0_rad: float = 0.0) -> None:
        v, a = settings.vehicle, settings.actuator
        self.settings = settings
        self.dt_s = dt_s
        self.substeps = substeps
        self.phi0_rad = phi0_rad
        self.P = v.P_rad_s
        self._za_m = v.Z_alpha_n_rad / v.m_kg
        self._ma_i = v.M_alpha_nm_rad / v.I_kgm2
        self._md_i = v.M_delta_nm_rad / v.I_kgm2
        self._gyro = (v.I_kgm2 - v.Ixx_kgm2) / v.I_kgm2  # Q' = ... + gyro P R; R' = ... - gyro P Q
        self._atan = v.aero == "atan"
        self._free = v.speed == "free"
        self._wa = a.w_rad_s
        self._lim = a.limit_rad
        self._to_g = v.Z_alpha_n_rad / (v.m_kg * G_MPS2)
        self.k = 0
        self.state = (v.U_mps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    # --- dynamics -----------------------------------------------------------------------
    def _angles(self, U: float, V: float, W: float) -> tuple[float, float]:
        if self._atan:
            return math.atan(W / U), math.atan(V / U)
        return W / U, V / U

    def derivative(self, s: tuple, dpc: float, dyc: float) -> tuple:
        """State derivative for the (already clipped) fin commands ``dpc``, ``dyc`` (rad)."""
        U, V, W, Q, R, dp, dy = s
        alpha, beta = self._angles(U, V, W)
        P = self.P
        g = self._gyro
        return ((R * V - Q * W) if self._free else 0.0,
                self._za_m * beta - R * U + P * W,
                self._za_m * alpha - P * V + Q * U,
                self._ma_i * alpha + self._md_i * dp + g * P * R,
                -self._ma_i * beta + self._md_i * dy - g * P * Q,
                self._wa * (dpc - dp),
                self._wa * (dyc - dy))

    def step(self, dp_cmd_rad: float, dy_cmd_rad: float) -> None:
        """Advance one tick with the body fin commands held (clipped to the position limit)."""
        lim = self._lim
        dpc = min(max(dp_cmd_rad, -lim), lim)
        dyc = min(max(dy_cmd_rad, -lim), lim)
        h = self.dt_s / self.substeps
        s = self.state
        f = self.derivative
        for _ in range(self.substeps):
            k1 = f(s, dpc, dyc)
            k2 = f(tuple(x + 0.5 * h * d for x, d in zip(s, k1)), dpc, dyc)
            k3 = f(tuple(x + 0.5 * h * d for x, d in zip(s, k2)), dpc, dyc)
            k4 = f(tuple(x + h * d for x, d in zip(s, k3)), dpc, dyc)
            s = tuple(x + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                      for x, a, b, c, d in zip(s, k1, k2, k3, k4))
        self.state = s
        self.k += 1

    # --- outputs ------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self.k * self.dt_s

    @property
    def phi_rad(self) -> float:
        """Roll angle phi = phi0 + P t (rad), unwrapped."""
        return self.phi0_rad + self.P * self.k * self.dt_s

    def accel_body_g(self) -> tuple[float, float]:
        """Accelerometer outputs ``(A_y, A_z)`` at the CG (G): aerodynamic force / (m g)."""
        U, V, W = self.state[:3]
        alpha, beta = self._angles(U, V, W)
        return self._to_g * beta, self._to_g * alpha

    def accel_stabilized_g(self) -> complex:
        """Acceleration in the roll-stabilized (here inertial) frame as ``A_y + i A_z`` (G)."""
        ay, az = self.accel_body_g()
        return cmath.exp(1j * self.phi_rad) * complex(ay, az)

    def sensors(self) -> Sensors:
        ay, az = self.accel_body_g()
        return Sensors(ay, az, self.state[3], self.state[4], bam32(self.phi_rad))
