"""Float reference of the seed 003 dynamic-inversion controller (the oracle of the fixed-point
flight app), using the same generated tables (``fsw/apps/mrv/coefficients.py``, dequantised).

Structure (document sections 4-5, design notes section 1):

* **fast loop** (body rates, 200 Hz, (4-9..4-12) with the trim form (4-5/4-6)):
  ``tau = I K (w_c - w) + w x I w``, ``v = D^-1 N^-1 tau / (qbar_eff S L)`` with the table's
  ``g_a = N D`` (5-6), ``u = u0 + v``, ``u0 = (ddatk_ref, daatk_ref, dasds_ref)``, allocation
  (5-4/5-5) ``d_r,l = dy +- dx/2``, ``d_t,b = dz +- dx/2``, saturated at +-20 deg keeping
  (5-2): pitch and yaw modes clipped first, the roll mode at what is left;
  ``qbar_eff = max(qbar, 200 psf)`` (notes section 3);
* **slow loop** (phi, alpha, beta, 100 Hz): the exact kinematics (4-33..4-37)
  ``[phi', alpha', beta'] = a(x) + B(x) w`` with the forces from the tables
  ``f = qbar S [cfb_ref + sum_j cfb_j (x_j - x_j_ref)]``, inverted (4-38):
  ``w_c = B^-1 ([x']_des - a)``; desired dynamics second order (3-18/4-39/4-40)
  ``[x']_des = k``, ``k' = -2 zeta wn k + wn^2 (x_c - x)`` (trapezoidal in k, error held),
  or first order ``[x']_des = w0 (x_c - x)`` with ``w0 = wn / (2 zeta)``, the second order's
  low-frequency lag [C] (the document's Figure 7-15 case); wn on qbar by
  (7-1) reading A unless constant (Figure 7-16);
* **guidance** (20 Hz, notes' reconstruction of 4-41..4-43): ``h''_c = wh^2 (h_c - h) -
  2 zh wh h'``, vertical aero acceleration ``a_d = -(h''_c + g) + V_h^2 / (R_E + h)``, body
  commands ``a_y = c32 a_d``, ``a_z = c33 a_d`` (4-42), angles from the lift coefficients
  ``alpha_c = alpha_ref + (m a_z / (qbar S) - cfbz_ref) / cfbz_aoatk`` (same for beta with
  cfby), limited to 10 deg: alpha alone when beta is commanded (section 7), the total angle
  sqrt(alpha_c^2 + beta_c^2) when both come from the guidance [C] (in a slow roll a per-axis
  clip lets aT reach 14 deg at 45 deg of roll).

Units: ft, s, rad, lbf, slug; qbar in psf. Inputs are a :class:`Measurement` (the INS/IMU/air
data outputs of :mod:`plant_sim.mrv.sensors`, in physical units).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import fsw.apps.mrv.coefficients as coefficients
from plant_sim.mrv.params import EARTH_RADIUS_FT, G0_FPS2, GEOMETRY, MASS
from tools.mrv import tables
from tools.mrv.analysis import DESIGN, desired_wn


@dataclass(frozen=True)
class ControllerConfig:
    """Gains, limits and switches of the reference controller [C] unless a source is given."""

    k_rate: float = DESIGN.k_rate  # kp = kq = kr, rad/s (analysis: 57 deg inner PM at 20 Hz)
    wn_max: float = DESIGN.wn_max  # (7-1) reading A
    wn_qbar_lo: float = 1000.0     # its break points, psf
    wn_qbar_hi: float = 10_000.0
    zeta: float = DESIGN.zeta  # section 7: damping constant one
    outer_order: int = 2  # 2: second-order desired dynamics (nominal); 1: Figure 7-15
    constant_wn: float = 0.0  # > 0: wn held at this value (Figure 7-16: 3.0)
    qbar_floor_psf: float = 200.0  # notes section 3: qbar_eff = max(qbar, 200 psf)
    elevon_limit_rad: float = math.radians(20.0)  # Table 7-1 deflection limit
    alpha_limit_rad: float = math.radians(10.0)  # section 7: |alpha_c| <= 10 deg
    h_cmd_ft: float = 80_000.0  # section 7: commanded altitude
    wh_rad_s: float = 0.2  # guidance altitude loop natural frequency [C]
    zh: float = 1.0  # guidance damping [C]
    centrifugal: bool = True  # notes [C]: + V_h^2 / (R_E + h) in a_d (480 ft high without)
    g_fps2: float = G0_FPS2  # (4-32): vertical gravity only, constant
    inertia: tuple = (MASS.ixx_slug_ft2, MASS.iyy_slug_ft2, MASS.izz_slug_ft2)
    mass_slug: float = MASS.mass_slug


@dataclass
class Measurement:
    """One sample of the navigation outputs the controller reads (physical units)."""

    p: float
    q: float
    r: float
    u: float
    v: float
    w: float
    c31: float
    c32: float
    c33: float
    h_ft: float
    hdot_fps: float
    vh_fps: float
    qbar_psf: float

    @classmethod
    def from_truth(cls, t) -> "Measurement":
        """From a :class:`plant_sim.mrv.model.Truth` (perfect sensors)."""
        c = t.c_bn
        return cls(t.p_rad_s, t.q_rad_s, t.r_rad_s, t.u_fps, t.v_fps, t.w_fps, c[2][0], c[2][1],
                   c[2][2], t.h_ft, t.hdot_fps, t.vh_fps, t.qbar_psf)

    @classmethod
    def from_sensors(cls, phys: dict) -> "Measurement":
        """From :meth:`plant_sim.mrv.sensors.Sensors.decode` output."""
        return cls(phys["p_rad_s"], phys["q_rad_s"], phys["r_rad_s"], phys["u_fps"],
                   phys["v_fps"], phys["w_fps"], phys["c31"], phys["c32"], phys["c33"],
                   phys["h_ft"], phys["hdot_fps"], phys["vh_fps"], phys["qbar_psf"])


class TableLookup:
    """Bilinear interpolation of all fields of the generated tables at once (float)."""

    def __init__(self, module=coefficients) -> None:
        self.fields = module.FIELDS
        self.index = {f: k for k, f in enumerate(self.fields)}
        data = np.array(module.DATA, dtype=float)
        scale = 2.0 ** -np.array(module.EXPONENTS, dtype=float)
        self._t = (data * scale[:, None]).reshape(len(self.fields), module.N_ALPHA_T, module.N_PHI_A)
        self._na, self._np = module.N_ALPHA_T, module.N_PHI_A

    def __call__(self, alpha_t: float, phi_a: float) -> np.ndarray:
        """All fields at (rad): alpha_t clamped to the grid, phi_a periodic."""
        x = min(max(math.degrees(alpha_t) / tables.ALPHA_T_STEP_DEG, 0.0), self._na - 1.0)
        y = (math.degrees(phi_a) / tables.PHI_A_STEP_DEG) % self._np
        i = min(int(x), self._na - 2)
        j = int(y) % self._np
        fx, fy = x - i, y - int(y)
        j1 = (j + 1) % self._np
        t = self._t
        return ((1 - fx) * ((1 - fy) * t[:, i, j] + fy * t[:, i, j1])
                + fx * ((1 - fy) * t[:, i + 1, j] + fy * t[:, i + 1, j1]))


def euler_alpha_beta(m: Measurement) -> tuple[float, float, float]:
    """(phi, alpha, beta) of (4-13..4-15), rad."""
    return math.atan2(m.c32, m.c33), math.atan2(m.w, m.u), math.atan2(m.v, m.u)


class DIReference:
    """The three rate groups of the controller, float. Call :meth:`guidance` at 20 Hz,
    :meth:`slow` at 100 Hz and :meth:`fast` at 200 Hz (each returns what it commands)."""

    def __init__(self, config: ControllerConfig = ControllerConfig(),
                 lookup: TableLookup | None = None) -> None:
        self.cfg = config
        self.lookup = lookup or TableLookup()
        ix = self.lookup.index
        self._i_u0 = (ix["ddatk_ref"], ix["daatk_ref"], ix["dasds_ref"])
        self._i_n = [[None, ix["n_xy"], ix["n_xz"]], [ix["n_yx"], None, ix["n_yz"]],
                     [ix["n_zx"], ix["n_zy"], None]]
        self._i_rg = (ix["rg_x"], ix["rg_y"], ix["rg_z"])
        self._i_fref = (ix["cfbx_ref"], ix["cfby_ref"], ix["cfbz_ref"])
        self._i_xref = (ix["aoatk_ref"], ix["aosds_ref"], ix["daatk_ref"], ix["dasds_ref"],
                        ix["ddatk_ref"], ix["ddsds_ref"])
        self._i_fder = [[ix[f"cfb{a}_{v}"] for v in tables.ANGLES + tables.MODES] for a in "xyz"]
        self.s_ref = GEOMETRY.s_ref_ft2
        self.l_ref = GEOMETRY.l_ref_ft
        self.reset()

    def reset(self) -> None:
        """Controller states to zero: rate commands, desired-dynamics states, commands."""
        self.w_cmd = np.zeros(3)
        self.k_state = np.zeros(3)  # second-order desired dynamics states ([x']_des)
        self.x_cmd = np.zeros(3)  # phi_c, alpha_c, beta_c
        self.u = np.zeros(3)  # dx, dy, dz last commanded
        self.elevons = np.zeros(4)
        self.saturated = False
        self.wn = 0.0

    # --- guidance, 20 Hz ------------------------------------------------------------------
    def guidance(self, m: Measurement, phi_cmd: float, beta_cmd: float | None = None) -> None:
        """Altitude-hold guidance: sets x_cmd = (phi_c, alpha_c, beta_c); ``beta_cmd`` (rad)
        overrides the guidance's sideslip, unclipped (the document's +10 / -15 deg sideslip
        manoeuvres and the "commanded to zero" of the pull-out)."""
        c = self.cfg
        tab = self.lookup(*_flow(m))
        hdd = c.wh_rad_s ** 2 * (c.h_cmd_ft - m.h_ft) - 2.0 * c.zh * c.wh_rad_s * m.hdot_fps
        a_d = -(hdd + c.g_fps2)
        if c.centrifugal:
            a_d += m.vh_fps ** 2 / (EARTH_RADIUS_FT + m.h_ft)
        a_y, a_z = m.c32 * a_d, m.c33 * a_d
        qs = max(m.qbar_psf, c.qbar_floor_psf) * self.s_ref
        ix = self.lookup.index
        alpha_c = tab[ix["aoatk_ref"]] + (c.mass_slug * a_z / qs - tab[ix["cfbz_ref"]]) / tab[ix["cfbz_aoatk"]]
        beta_c = tab[ix["aosds_ref"]] + (c.mass_slug * a_y / qs - tab[ix["cfby_ref"]]) / tab[ix["cfby_aosds"]]
        if beta_cmd is None:  # both from the guidance: limit the total angle
            scale = min(1.0, c.alpha_limit_rad / max(math.hypot(alpha_c, beta_c), 1e-12))
            alpha_c, beta_c = scale * alpha_c, scale * beta_c
        else:
            alpha_c, beta_c = _clip(alpha_c, c.alpha_limit_rad), beta_cmd
        self.x_cmd[:] = (phi_cmd, alpha_c, beta_c)

    def set_commands(self, phi_c: float, alpha_c: float, beta_c: float) -> None:
        """Direct slow-loop commands (rad), when no guidance runs."""
        self.x_cmd[:] = (phi_c, alpha_c, beta_c)

    # --- slow loop, 100 Hz ----------------------------------------------------------------
    def slow(self, m: Measurement, dt_s: float) -> np.ndarray:
        """Body-rate commands w_c (rad/s) from (4-38) with the desired dynamics."""
        c = self.cfg
        x = np.array(euler_alpha_beta(m))
        err = self.x_cmd - x
        err[0] = math.remainder(err[0], 2.0 * math.pi)
        self.wn = c.constant_wn if c.constant_wn > 0.0 else desired_wn(m.qbar_psf, c.wn_max, c.wn_qbar_lo, c.wn_qbar_hi)
        wn = self.wn
        if c.outer_order == 2:
            a_k = c.zeta * wn * dt_s
            self.k_state = ((1.0 - a_k) * self.k_state + wn * wn * dt_s * err) / (1.0 + a_k)
            xdot_des = self.k_state
        else:  # first order with the second order's low-frequency lag 2 zeta / wn
            xdot_des = wn / (2.0 * c.zeta) * err
        a, b = self.kinematics(m)
        self.w_cmd = np.linalg.solve(b, xdot_des - a)
        return self.w_cmd

    def specific_force(self, m: Measurement, tab: np.ndarray) -> np.ndarray:
        """Aero force / mass in body axes from the tables at the current angles and the last
        commanded elevon modes, ft/s^2."""
        _, alpha, beta = euler_alpha_beta(m)
        dx, dy, dz = self.u
        xs = (alpha, beta, dy, dz, dx, dx)
        qs = m.qbar_psf * self.s_ref / self.cfg.mass_slug
        out = np.empty(3)
        for k in range(3):
            f = tab[self._i_fref[k]]
            for j in range(6):
                f += tab[self._i_fder[k][j]] * (xs[j] - tab[self._i_xref[j]])
            out[k] = qs * f
        return out

    def kinematics(self, m: Measurement) -> tuple[np.ndarray, np.ndarray]:
        """a(x) and B(x) of (4-33..4-37) with the tables' specific force."""
        f = self.specific_force(m, self.lookup(*_flow(m)))
        return kinematics(m, f, self.cfg.g_fps2)

    # --- fast loop, 200 Hz ----------------------------------------------------------------
    def fast(self, m: Measurement) -> np.ndarray:
        """Elevon commands (right, left, top, bottom), rad, from the rate commands."""
        c = self.cfg
        tab = self.lookup(*_flow(m))
        ix, iy, iz = c.inertia
        w = np.array([m.p, m.q, m.r])
        iw = np.array([ix * m.p, iy * m.q, iz * m.r])
        tau = np.array([ix, iy, iz]) * c.k_rate * (self.w_cmd - w) + np.cross(w, iw)
        n = np.eye(3)
        for i in range(3):
            for j in range(3):
                if i != j:
                    n[i, j] = tab[self._i_n[i][j]]
        qsl = max(m.qbar_psf, c.qbar_floor_psf) * self.s_ref * self.l_ref
        v = np.array([tab[k] for k in self._i_rg]) * np.linalg.solve(n, tau) / qsl
        self.u = np.array([tab[k] for k in self._i_u0]) + v
        dx, dy, dz = self.u
        lim = c.elevon_limit_rad
        # (5-2) kept in saturation: pitch and yaw modes first, roll at what is left
        # (fsw.apps.mrv.fast_loop: the same priority)
        y, z = _clip(dy, lim), _clip(dz, lim)
        half = _clip(0.5 * dx, lim - max(abs(y), abs(z)))
        self.saturated = y != dy or z != dz or half != 0.5 * dx
        self.elevons = np.array([y + half, y - half, z + half, z - half])
        return self.elevons


def kinematics(m: Measurement, f_over_m, g_fps2: float) -> tuple[np.ndarray, np.ndarray]:
    """a(x) and B(x) of (4-33..4-37), ``[phi', alpha', beta'] = a + B (p, q, r)``, for the aero
    specific force ``f_over_m`` (body axes, ft/s^2) and vertical gravity ``g_fps2`` over a
    flat, non-rotating Earth (4-27..4-32). Singular only at zero speed or with the body x
    axis vertical (c32 = c33 = 0)."""
    fx, fy, fz = f_over_m
    u, v, w = m.u, m.v, m.w
    g = g_fps2
    d_phi = m.c32 ** 2 + m.c33 ** 2
    d_a = u * u + w * w
    d_b = u * u + v * v
    a = np.array([0.0,
                  (u * (fz + m.c33 * g) - w * (fx + m.c31 * g)) / d_a,
                  (u * (fy + m.c32 * g) - v * (fx + m.c31 * g)) / d_b])
    b = np.array([[1.0, -m.c31 * m.c32 / d_phi, -m.c31 * m.c33 / d_phi],
                  [-u * v / d_a, 1.0, -v * w / d_a],
                  [u * w / d_b, v * w / d_b, -1.0]])
    return a, b


def _flow(m: Measurement) -> tuple[float, float]:
    return math.atan2(math.hypot(m.v, m.w), m.u), math.atan2(m.v, m.w)


def _clip(x: float, lim: float) -> float:
    return min(max(x, -lim), lim)
