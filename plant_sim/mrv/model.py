"""6-DOF rigid-body plant of the seed 003 maneuvering reentry vehicle.

A rigid body over a spherical, non-rotating Earth (radius and GM in :mod:`.params`,
inverse-square gravity), in an atmosphere at rest (USSA-1976 from :mod:`plant_sim.atmosphere`,
to 300 kft and above), under the aerodynamics of :mod:`.aero` (with damping and the model
errors of the settings) and four elevon servos (:mod:`.actuators`). US customary units.

State (13 floats): inertial position r and velocity v (ft, ft/s; Earth-centred axes, the
pole on +Z), attitude quaternion q = (q0, q1, q2, q3) of body -> inertial (scalar first), body
rates omega = (p, q, r) in rad/s. Equations::

    r' = v
    v' = C_b^I F_aero / m - GM r / |r|^3
    q' = 1/2 q (x) (0, omega)
    omega' = I^-1 (M_aero - omega x I omega)        (I diagonal: Ixx, Iyy = Izz)

with ``V_b = C_I^b v`` the body velocity relative to the air. Classical RK4 at ``dt_s``
(1 ms), the elevon angles held over each step (advanced once before it, ZOH as a sampled
bench applies them); the quaternion is renormalised after every step. The local navigation
frame is north-east-down at the current position (north towards +Z), and the Euler angles,
the direction cosines c_ij of C_b^n and the flight-path angle are taken in it.

The CG of the flown aero model is ``vehicle.cg_frac``; mass and inertia do not change with it
(the document perturbs the aero model only: "the aerodynamics of the vehicle are for a 68%
center of gravity").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from plant_sim.atmosphere import density_slug_ft3, speed_of_sound_fps
from plant_sim.mrv.actuators import ElevonServos
from plant_sim.mrv.aero import AeroModel, flow_angles
from plant_sim.mrv.params import DT_S, EARTH_RADIUS_FT, GEOMETRY, MASS, MU_EARTH_FT3_S2
from plant_sim.mrv.settings import MrvSettings


def quat_to_dcm(q0: float, q1: float, q2: float, q3: float) -> tuple:
    """Rotation matrix (row-major 3x3 tuple of tuples) of a unit quaternion, body -> inertial."""
    return (
        (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 - q0 * q3), 2.0 * (q1 * q3 + q0 * q2)),
        (2.0 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q2 * q3 - q0 * q1)),
        (2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3),
    )


def dcm_to_quat(c) -> tuple[float, float, float, float]:
    """Unit quaternion (scalar first, q0 >= 0) of a rotation matrix (Shepperd's method)."""
    tr = c[0][0] + c[1][1] + c[2][2]
    k = max(range(4), key=lambda i: (tr, c[0][0], c[1][1], c[2][2])[i])
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = (0.25 * s, (c[2][1] - c[1][2]) / s, (c[0][2] - c[2][0]) / s, (c[1][0] - c[0][1]) / s)
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + c[0][0] - c[1][1] - c[2][2])
        q = ((c[2][1] - c[1][2]) / s, 0.25 * s, (c[0][1] + c[1][0]) / s, (c[0][2] + c[2][0]) / s)
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 - c[0][0] + c[1][1] - c[2][2])
        q = ((c[0][2] - c[2][0]) / s, (c[0][1] + c[1][0]) / s, 0.25 * s, (c[1][2] + c[2][1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 - c[0][0] - c[1][1] + c[2][2])
        q = ((c[1][0] - c[0][1]) / s, (c[0][2] + c[2][0]) / s, (c[1][2] + c[2][1]) / s, 0.25 * s)
    return q if q[0] >= 0.0 else (-q[0], -q[1], -q[2], -q[3])


def ned_axes(x: float, y: float, z: float) -> tuple:
    """North, east, down unit vectors (inertial components) at position (x, y, z), ft."""
    rn = math.sqrt(x * x + y * y + z * z)
    dx, dy, dz = -x / rn, -y / rn, -z / rn
    # north: the pole axis +Z less its radial part
    k = -dz  # (0, 0, 1) . r_hat
    nx, ny, nz = -k * (-dx), -k * (-dy), 1.0 - k * (-dz)
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx / nn, ny / nn, nz / nn
    # east = down x north
    ex, ey, ez = dy * nz - dz * ny, dz * nx - dx * nz, dx * ny - dy * nx
    return (nx, ny, nz), (ex, ey, ez), (dx, dy, dz)


@dataclass(frozen=True)
class Truth:
    """The plant's true state in the quantities the document plots and the INS measures."""

    t_s: float
    h_ft: float
    speed_fps: float
    gamma_rad: float  # flight-path angle in the local NED frame
    hdot_fps: float
    vh_fps: float  # horizontal speed
    qbar_psf: float
    mach: float
    alpha_t_rad: float
    phi_a_rad: float
    alpha_rad: float  # atan2(w, u) (4-14)
    beta_rad: float  # atan2(v, u) (4-15), the cruciform "yaw-plane alpha"
    phi_rad: float  # Euler roll atan2(c32, c33) (4-13)
    theta_rad: float
    psi_rad: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    u_fps: float
    v_fps: float
    w_fps: float
    c_bn: tuple  # C_b^n, row-major 3x3
    elevon_rad: tuple  # right, left, top, bottom
    energy_ft2_s2: float  # specific mechanical energy v^2 / 2 - GM / |r|


class MrvPlant:
    """The vehicle: :meth:`step` advances it by ``dt_s`` with four elevon commands (rad)."""

    def __init__(self, settings: MrvSettings | None = None, dt_s: float = DT_S) -> None:
        self.settings = settings or MrvSettings.from_overrides()
        s = self.settings
        self.dt_s = dt_s
        self.aero = AeroModel(cg_frac=s.vehicle_cg_frac, mach=s.aero_mach, damping=True,
                              scale_cn=s.aero_scale_cn, scale_cm=s.aero_scale_cm,
                              scale_ctrl=s.aero_scale_ctrl)
        self.servos = ElevonServos(s.actuator_wn_hz, s.actuator_zeta, s.actuator_limit_deg,
                                   s.actuator_rate_deg_s, dt_s)
        self._m = MASS.mass_slug
        self._ix, self._iy, self._iz = MASS.ixx_slug_ft2, MASS.iyy_slug_ft2, MASS.izz_slug_ft2
        self._sref = GEOMETRY.s_ref_ft2
        self._lref = GEOMETRY.l_ref_ft
        self.t_s = 0.0
        self.state = self.initial_state(s.entry_h_ft, s.entry_v_fps, math.radians(s.entry_gamma_deg))

    @staticmethod
    def initial_state(h_ft: float, v_fps: float, gamma_rad: float,
                      heading_rad: float = math.radians(90.0)) -> list[float]:
        """State at altitude ``h_ft`` on the equator (+X), speed ``v_fps`` at flight-path angle
        ``gamma_rad`` and ``heading_rad`` (east by default), body x along the velocity, wings
        level (phi = alpha = beta = 0, section 7), rates zero."""
        r0 = EARTH_RADIUS_FT + h_ft
        n, e, d = ned_axes(r0, 0.0, 0.0)
        cg, sg = math.cos(gamma_rad), math.sin(gamma_rad)
        ch, sh = math.cos(heading_rad), math.sin(heading_rad)
        xb_ned = (cg * ch, cg * sh, -sg)
        yb_ned = (-sh, ch, 0.0)
        zb_ned = (xb_ned[1] * yb_ned[2] - xb_ned[2] * yb_ned[1],
                  xb_ned[2] * yb_ned[0] - xb_ned[0] * yb_ned[2],
                  xb_ned[0] * yb_ned[1] - xb_ned[1] * yb_ned[0])

        def to_inertial(vec):
            return tuple(vec[0] * n[i] + vec[1] * e[i] + vec[2] * d[i] for i in range(3))

        bx, by, bz = to_inertial(xb_ned), to_inertial(yb_ned), to_inertial(zb_ned)
        c_bi = tuple((bx[i], by[i], bz[i]) for i in range(3))
        q = dcm_to_quat(c_bi)
        return [r0, 0.0, 0.0, v_fps * bx[0], v_fps * bx[1], v_fps * bx[2], *q, 0.0, 0.0, 0.0]

    def loads(self, y, elevons) -> tuple:
        """Aerodynamic force (body, lbf) and moment (body, lbf ft) and qbar (psf) at state y."""
        x, yy, z, vx, vy, vz, q0, q1, q2, q3, p, q, r = y
        c = quat_to_dcm(q0, q1, q2, q3)
        u = c[0][0] * vx + c[1][0] * vy + c[2][0] * vz
        v = c[0][1] * vx + c[1][1] * vy + c[2][1] * vz
        w = c[0][2] * vx + c[1][2] * vy + c[2][2] * vz
        h = math.sqrt(x * x + yy * yy + z * z) - EARTH_RADIUS_FT
        qbar = 0.5 * density_slug_ft3(h) * (u * u + v * v + w * w)
        cx, cy, cz, cl, cm, cn = self.aero.coefficients(u, v, w, p, q, r, *elevons)
        qs = qbar * self._sref
        qsl = qs * self._lref
        return (qs * cx, qs * cy, qs * cz), (qsl * cl, qsl * cm, qsl * cn), qbar, c

    def derivatives(self, y, elevons) -> list[float]:
        """Time derivative of the 13-element state with the elevon angles held (rad)."""
        x, yy, z, vx, vy, vz, q0, q1, q2, q3, p, q, r = y
        (fx, fy, fz), (mx, my, mz), _, c = self.loads(y, elevons)
        rn2 = x * x + yy * yy + z * z
        g = -MU_EARTH_FT3_S2 / (rn2 * math.sqrt(rn2))
        m = self._m
        ax = (c[0][0] * fx + c[0][1] * fy + c[0][2] * fz) / m + g * x
        ay = (c[1][0] * fx + c[1][1] * fy + c[1][2] * fz) / m + g * yy
        az = (c[2][0] * fx + c[2][1] * fy + c[2][2] * fz) / m + g * z
        dq0 = 0.5 * (-q1 * p - q2 * q - q3 * r)
        dq1 = 0.5 * (q0 * p + q2 * r - q3 * q)
        dq2 = 0.5 * (q0 * q - q1 * r + q3 * p)
        dq3 = 0.5 * (q0 * r + q1 * q - q2 * p)
        ix, iy, iz = self._ix, self._iy, self._iz
        dp = (mx - (iz - iy) * q * r) / ix
        dqr = (my - (ix - iz) * r * p) / iy
        dr = (mz - (iy - ix) * p * q) / iz
        return [vx, vy, vz, ax, ay, az, dq0, dq1, dq2, dq3, dp, dqr, dr]

    def step(self, cmd_rad) -> None:
        """Advance by ``dt_s`` with elevon commands (right, left, top, bottom, rad) held."""
        elevons = tuple(self.servos.step(cmd_rad))
        self.state = self.rk4(self.state, elevons, self.dt_s)
        self.t_s += self.dt_s

    def rk4(self, y, elevons, dt: float) -> list[float]:
        """One classical RK4 step of ``dt`` s; the quaternion is renormalised at the end."""
        f = self.derivatives
        k1 = f(y, elevons)
        k2 = f([a + 0.5 * dt * b for a, b in zip(y, k1)], elevons)
        k3 = f([a + 0.5 * dt * b for a, b in zip(y, k2)], elevons)
        k4 = f([a + dt * b for a, b in zip(y, k3)], elevons)
        out = [a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
               for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]
        qn = math.sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
        for i in range(6, 10):
            out[i] /= qn
        return out

    def truth(self) -> Truth:
        """The current true state (:class:`Truth`)."""
        y = self.state
        x, yy, z, vx, vy, vz, q0, q1, q2, q3, p, q, r = y
        c_bi = quat_to_dcm(q0, q1, q2, q3)
        n, e, d = ned_axes(x, yy, z)
        rows = (n, e, d)
        # C_b^n = C_I^n C_b^I: row i of C_I^n is the i-th NED axis in inertial components
        # (0.0 + ...: a zero product sum is +0.0, as sum() gives, so atan2 keeps its quadrant)
        c0, c1, c2 = c_bi
        c_bn = tuple((0.0 + a * c0[0] + b * c1[0] + c * c2[0], 0.0 + a * c0[1] + b * c1[1] + c * c2[1],
                      0.0 + a * c0[2] + b * c1[2] + c * c2[2]) for a, b, c in rows)
        u = c_bi[0][0] * vx + c_bi[1][0] * vy + c_bi[2][0] * vz
        v = c_bi[0][1] * vx + c_bi[1][1] * vy + c_bi[2][1] * vz
        w = c_bi[0][2] * vx + c_bi[1][2] * vy + c_bi[2][2] * vz
        rn = math.sqrt(x * x + yy * yy + z * z)
        h = rn - EARTH_RADIUS_FT
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        vdown = d[0] * vx + d[1] * vy + d[2] * vz
        vh = math.sqrt(max(speed * speed - vdown * vdown, 0.0))
        qbar = 0.5 * density_slug_ft3(h) * speed * speed
        alpha_t, phi_a = flow_angles(u, v, w)
        return Truth(
            t_s=self.t_s, h_ft=h, speed_fps=speed, gamma_rad=math.atan2(-vdown, vh),
            hdot_fps=-vdown, vh_fps=vh, qbar_psf=qbar, mach=speed / speed_of_sound_fps(h),
            alpha_t_rad=alpha_t, phi_a_rad=phi_a, alpha_rad=math.atan2(w, u),
            beta_rad=math.atan2(v, u), phi_rad=math.atan2(c_bn[2][1], c_bn[2][2]),
            theta_rad=-math.asin(max(-1.0, min(1.0, c_bn[2][0]))),
            psi_rad=math.atan2(c_bn[1][0], c_bn[0][0]), p_rad_s=p, q_rad_s=q, r_rad_s=r,
            u_fps=u, v_fps=v, w_fps=w, c_bn=c_bn, elevon_rad=tuple(self.servos.angle),
            energy_ft2_s2=0.5 * speed * speed - MU_EARTH_FT3_S2 / rn)
