"""Nonlinear hydraulic disk brake of one main-gear wheel (seed 001, eqs 2.1-2.7, Table 4.3).

SI units throughout (m, kg, s, N, Pa, K or deg C as named). One object is one brake: a
proportional servo-valve with a negative cover feeds one pressure chamber that drives ``Np``
small pistons against return springs and, past the zero-torque position, against the disk
stack. State: spool position ``x_v`` and rate, chamber pressure ``P_a``, piston position
``x_a`` (per piston, from its rest stop) and rate, disk temperature.

Equations (the thesis' numbering)::

    servo-valve   x_v'' = w_v^2 (x_cmd - x_v) - 2 zeta_v w_v x_v'       (G_v of sec 2.3.3)
                  x_cmd clipped to +-xv_max, x_v stopped at +-xv_max
    (2.5, 2.6)    A_s = w max(x_v + r, 0),   A_r = w max(r - x_v, 0)    (negative cover r)
    (2.2, 2.3)    q_s = Cd A_s sqrt(2/rho) g(P_s - P_a),  q_r = Cd A_r sqrt(2/rho) g(P_a - P_r)
    (2.4)         q_a = q_s - q_r
    (2.1)         P_a' = beta / V (q_a - Np A_p x_a'),   V = Np A_p (x_a + x_dead)
    (2.7)         m_p x_a'' = A_p P_a - K_sa x_a - (K_d / Np) x_d - C x_a'
                  x_d = max(x_a - x_ztp, 0), piston travel stopped at 0 and xa_max

``g(dp) = dp / (dp^2 + dp_lam^2)^(1/4)`` is the square-root law with its sign for reverse
flow (``g -> sign(dp) sqrt|dp|`` for ``|dp| >> dp_lam``), made smooth through zero by a
laminar region of width ``dp_lam`` = 0.1 bar, so the pressure gain ``-dq/dP`` stays finite
when the chamber reaches a supply or return pressure. Eq 2.7 is the thesis' equation divided
by ``Np`` (one piston); its ``K_d x_d`` is the force of the whole disk stack shared by the
``Np`` pistons, so each piston sees ``K_d/Np``. (The thesis then writes ``k = K_sa + K_d Np``
under eq 2.13; dividing eq 2.7 by ``Np`` gives ``K_sa + K_d/Np``, and that is what reproduces
the printed numerator ``s^2 + 5000 s + 1.582e8`` with ``K_d = E A_disk / (Nd Bd_max)``.)

Torque (sec 2.3.1): ``T = F_d L_dT`` with the disk-stack force ``F_d = K_d x_d`` and
``L_dT = (4/3) (Rext^3 - Rint^3)/(Rext^2 - Rint^2) Nd f`` (= 2 R_m Nd f, R_m the mean friction
radius of a uniformly pressed annulus, two faces per disk), faded above T_lim, capped at
the 4000 N m of Table 4.3. No torque until the pistons reach the disks (x_a > x_ztp, which
at rest is P_a > P_ztp). ``torque_capacity_nm`` is the magnitude the brake can hold; the
vehicle model applies a friction torque of at most that magnitude against the wheel.

Integration (``step``): the tick ``dt`` is cut into ``n = ceil(dt / h_max)`` sub-steps
(h_max = 1e-4 s, the thesis' own step; 10 per 1 ms tick). Per sub-step the spool moves by
the exact discretization of its linear second order (command held, matrix exponential
precomputed), then the pressure/piston block (P_a, x_a, x_a') takes one linearly implicit
(Rosenbrock-Euler) step: the flow is linearized in P_a (slope -K_c from the current state),
the spring/contact force in x_a (slope of the current contact segment), and the 2x2 system in
(x_a'(n+1), P_a(n+1)) is solved in closed form. Stability argument: for the frozen linear
system this is implicit Euler, A- and L-stable, so the stiff modes (the piston/disk-stack
mode near 1.3e4 rad/s, the oil-column mode up to ~5e4 rad/s at small chamber volume, the
pressure-gain pole K_c beta/V up to ~1e4 rad/s) are damped for any h instead of blowing up as
they would under explicit RK4 at h = 1e-4 s (|lambda h| up to 5 > 2.8). Only the chamber volume
V(x_a) is frozen over the sub-step (a W-method); its relative change per sub-step is
below 1e-3. Accuracy is first order: the slow pole of the pressure response (~138 rad/s) gets
a relative error of about lambda h / 2 = 0.7 % at h = 1e-4 s; ``tests/plant_sim/
test_rollout_brake.py`` checks the step response changes by less than that when h is halved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from plant_sim.rollout.jit import compiled
from plant_sim.rollout.params import BrakeParams

__all__ = ["BrakeParams", "BrakeEquilibrium", "HydraulicBrake"]

@dataclass(frozen=True)
class BrakeEquilibrium:
    """Steady state of one brake holding ``torque_nm`` (sec 2.3.1), SI units."""

    torque_nm: float
    fd_n: float        # disk-stack force
    xa_m: float        # piston position
    pa_pa: float       # chamber pressure
    xv_m: float        # spool position (zero chamber flow)


class HydraulicBrake:
    """One brake: ``step(dt, xv_cmd)`` advances it; properties give pressure, force, torque.

    ``initial_pressure_pa`` (default: the return pressure, brake released) sets the starting
    chamber pressure; pistons and spool start at the matching static equilibrium.
    """

    __slots__ = ("p", "xv", "vv", "pa", "xa", "va", "temp_c", "_dt", "_n", "_h",
                 "_phi", "_cs", "_ap", "_npap", "_kd_np", "_ksa", "_xztp", "_kd",
                 "_tlam2", "_ps", "_pr", "_beta", "_c", "_mp", "_xamax", "_xvmax", "_w",
                 "_r", "_ldt", "_tmax", "_heat", "_xdead", "_k")

    def __init__(self, params: BrakeParams | None = None,
                 initial_pressure_pa: float | None = None) -> None:
        p = params if params is not None else BrakeParams()
        if not (p.p_supply_pa > p.p_return_pa >= 0.0):
            raise ValueError("need P_supply > P_return >= 0")
        if not (p.k_spring_n_m > 0 and p.beta_pa > 0 and p.h_max_s > 0 and p.x_dead_m > 0):
            raise ValueError("spring, bulk modulus, dead volume and h_max must be positive")
        self.p = p
        k = math.sqrt(2.0 / p.rho_oil_kg_m3) * p.cd
        self._cs = k * p.w_m          # Cd sqrt(2/rho) w: flow per (m of opening * sqrt(Pa))
        self._ap = p.a_piston_m2
        self._npap = p.n_pistons * p.a_piston_m2
        self._kd = p.kd_n_m
        self._kd_np = p.kd_n_m / p.n_pistons
        self._ksa = p.k_spring_n_m
        self._xztp = p.x_ztp_m
        self._tlam2 = p.dp_lam_pa ** 2
        self._ps, self._pr = p.p_supply_pa, p.p_return_pa
        self._beta, self._c, self._mp = p.beta_pa, p.c_damp_n_s_m, p.m_piston_kg
        self._xamax, self._xvmax = p.xa_max_m, p.xv_max_m
        self._w, self._r = p.w_m, p.r_cover_m
        self._ldt, self._tmax = p.ldt_m, p.torque_max_nm
        self._heat = 1.0 / p.heat_capacity_j_k
        self._xdead = p.x_dead_m
        self._dt = -1.0
        self._n, self._h, self._phi, self._k = 0, 0.0, (1.0, 0.0, 0.0, 1.0, 0.0, 0.0), None
        self.temp_c = p.t_amb_c
        _substeps(np.zeros(23), 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # compiled now (zero steps), not in a tick
        self.reset(p.p_return_pa if initial_pressure_pa is None else initial_pressure_pa)

    # --- state --------------------------------------------------------------------------
    def reset(self, pressure_pa: float) -> None:
        """Static state at chamber pressure ``pressure_pa`` (spool at its zero-flow position)."""
        pa = min(max(float(pressure_pa), self._pr), self._ps)
        self.pa = pa
        self.xa = self.piston_position_at(pa)
        self.va = 0.0
        self.xv = self.zero_flow_spool(pa)
        self.vv = 0.0

    def set_state(self, xv_m: float, pa_pa: float, xa_m: float, vv_m_s: float = 0.0,
                  va_m_s: float = 0.0) -> None:
        """Put the hydraulic state anywhere (analysis, tests)."""
        self.xv, self.pa, self.xa, self.vv, self.va = (float(xv_m), float(pa_pa), float(xa_m),
                                                       float(vv_m_s), float(va_m_s))

    def piston_position_at(self, pa_pa: float) -> float:
        """Static piston position (per piston) at chamber pressure ``pa_pa``, m."""
        f = pa_pa * self._ap
        x = f / self._ksa
        if x > self._xztp:
            x = (f + self._kd_np * self._xztp) / (self._ksa + self._kd_np)
        return min(max(x, 0.0), self._xamax)

    def zero_flow_spool(self, pa_pa: float) -> float:
        """Spool position with q_s = q_r at ``pa_pa`` (the thesis' x_v,eq = r (l-1)/(l+1)), m.

        At the supply (return) pressure itself the spool sits at the cover edge -r (+r).
        """
        gs = self._g(self._ps - pa_pa)
        gr = self._g(pa_pa - self._pr)
        if gs + gr <= 0.0:
            return 0.0
        return self._r * (gr - gs) / (gr + gs)

    # --- flow law ------------------------------------------------------------------------
    def _g(self, dp: float) -> float:
        return dp / (dp * dp + self._tlam2) ** 0.25

    def flows(self, xv_m: float, pa_pa: float) -> tuple[float, float]:
        """(q_s, q_r) of eqs 2.2-2.6 at spool ``xv_m`` and chamber pressure ``pa_pa``, m^3/s."""
        a_s = max(self._w * (xv_m + self._r), 0.0)
        a_r = max(self._w * (self._r - xv_m), 0.0)
        k = self._cs / self._w
        return k * a_s * self._g(self._ps - pa_pa), k * a_r * self._g(pa_pa - self._pr)

    def flow_gains(self, xv_m: float, pa_pa: float) -> tuple[float, float]:
        """(K_v, K_c) = (dq_a/dx_v, -dq_a/dP_a) of the model's flow law (sec 2.3.2).

        K_v in m^2/s, K_c in m^3/(s Pa). For |dP| >> dp_lam they are the thesis' formulas
        ``K_v = Cd sqrt(2/rho) w (sqrt(Ps-Pa) + sqrt(Pa-Pr))`` and
        ``K_c = Cd/2 sqrt(2/rho) (A_s/sqrt(Ps-Pa) + A_r/sqrt(Pa-Pr))`` (printed with
        ``Pr - Paeq`` under the second root: a typo, the root of a negative number).
        """
        k = self._cs / self._w
        a_s = max(self._w * (xv_m + self._r), 0.0)
        a_r = max(self._w * (self._r - xv_m), 0.0)
        ds, dr = self._ps - pa_pa, pa_pa - self._pr
        kv = (self._cs * self._g(ds) if xv_m + self._r > 0 else 0.0) + \
             (self._cs * self._g(dr) if self._r - xv_m > 0 else 0.0)
        kc = k * (a_s * self._dg(ds) + a_r * self._dg(dr))
        return kv, kc

    def _dg(self, dp: float) -> float:
        u = dp * dp + self._tlam2
        return u ** -0.25 * (1.0 - 0.5 * dp * dp / u)

    def rhs(self, xv_m: float, vv_m_s: float, pa_pa: float, xa_m: float, va_m_s: float,
            xv_cmd_m: float) -> tuple[float, float, float, float, float]:
        """Continuous-time derivatives (x_v', x_v'', P_a', x_a', x_a'') away from the stops.

        For linearization and tests; ``step`` integrates the same equations.
        """
        p = self.p
        xc = min(max(xv_cmd_m, -self._xvmax), self._xvmax)
        av = p.omega_v_rad_s ** 2 * (xc - xv_m) - 2 * p.zeta_v * p.omega_v_rad_s * vv_m_s
        qs, qr = self.flows(xv_m, pa_pa)
        dp = self._beta / (self._npap * (xa_m + self._xdead)) * (qs - qr - self._npap * va_m_s)
        fs = self._ksa * xa_m + (self._kd_np * (xa_m - self._xztp) if xa_m > self._xztp else 0.0)
        aa = (self._ap * pa_pa - fs - self._c * va_m_s) / self._mp
        return vv_m_s, av, dp, va_m_s, aa

    # --- integration ---------------------------------------------------------------------
    def prepare(self, dt: float) -> None:
        """The spool's exact zero-order-hold matrix and the sub-step constants for steps of
        ``dt`` s (``step`` calls it when its dt changes; :class:`RolloutPlant` at build, so that
        the first tick does not pay the matrix exponential)."""
        p = self.p
        n = max(1, math.ceil(dt / p.h_max_s - 1e-9))
        h = dt / n
        wv, zv = p.omega_v_rad_s, p.zeta_v
        a = np.array([[0.0, 1.0, 0.0], [-wv * wv, -2 * zv * wv, wv * wv], [0.0, 0.0, 0.0]])
        e = expm(a * h)   # augmented with the held command: exact ZOH of the spool
        self._phi = (float(e[0, 0]), float(e[0, 1]), float(e[1, 0]), float(e[1, 1]),
                     float(e[0, 2]), float(e[1, 2]))
        self._dt, self._n, self._h = dt, n, h
        a = h / self._mp
        self._k = np.array([*self._phi, h, self._xvmax, self._r, self._cs, self._tlam2, self._ps,
                            self._pr, self._beta, self._npap, self._ap, self._ksa, self._kd_np,
                            self._xztp, self._xamax, self._xdead, a, 1.0 + a * self._c])

    def step(self, dt_s: float, xv_cmd_m: float, wheel_speed_rad_s: float = 0.0) -> None:
        """Advance ``dt_s`` seconds with spool command ``xv_cmd_m`` (m) held, wheel at
        ``wheel_speed_rad_s`` (rad/s, only its magnitude heats the disks)."""
        if dt_s != self._dt:
            if not (dt_s > 0.0 and math.isfinite(dt_s)):
                raise ValueError(f"dt must be positive, got {dt_s}")
            self.prepare(dt_s)
        xvmax = self._xvmax
        xc = xv_cmd_m
        if xc != xc:          # NaN command: hold the spool where it is
            xc = self.xv
        xc = xvmax if xc > xvmax else (-xvmax if xc < -xvmax else xc)
        self.xv, self.vv, self.pa, self.xa, self.va = _substeps(
            self._k, self._n, xc, self.xv, self.vv, self.pa, self.xa, self.va)
        if wheel_speed_rad_s:
            self.temp_c += self.torque_capacity_nm * abs(wheel_speed_rad_s) * dt_s * self._heat

    # --- outputs -------------------------------------------------------------------------
    @property
    def pressure_pa(self) -> float:
        """Chamber pressure P_a, Pa."""
        return self.pa

    @property
    def temperature_c(self) -> float:
        """Disk stack temperature, deg C (no cooling: a roll-out is short against minutes)."""
        return self.temp_c

    @property
    def clamp_force_n(self) -> float:
        """Disk-stack force F_d = K_d (x_a - x_ztp), zero before contact, N."""
        xd = self.xa - self._xztp
        return self._kd * xd if xd > 0.0 else 0.0

    @property
    def friction_factor(self) -> float:
        """Fade factor on f: 1 up to T_lim, then linearly to ``fade_min`` over ``fade_span_c``."""
        over = self.temp_c - self.p.t_lim_c
        if over <= 0.0:
            return 1.0
        return max(self.p.fade_min, 1.0 - (1.0 - self.p.fade_min) * over / self.p.fade_span_c)

    @property
    def torque_capacity_nm(self) -> float:
        """Friction torque magnitude the brake can hold now: F_d L_dT * fade, <= T_max, N m."""
        xd = self.xa - self._xztp
        if xd <= 0.0:
            return 0.0
        t = self._kd * xd * self._ldt
        if self.temp_c > self.p.t_lim_c:
            t *= self.friction_factor
        return t if t < self._tmax else self._tmax

    # --- static maps ---------------------------------------------------------------------
    @property
    def pressure_per_torque_pa_per_nm(self) -> float:
        """Slope of the static torque -> pressure map, Pa per N m (see BrakeParams)."""
        return self.p.pressure_per_torque_pa_per_nm

    @property
    def zero_torque_pressure_pa(self) -> float:
        """Intercept of the static torque -> pressure map, Pa (see BrakeParams)."""
        return self.p.zero_torque_pressure_pa

    def torque_to_pressure(self, torque_nm: float) -> float:
        """Static chamber pressure that holds ``torque_nm`` (clipped to [0, T_max]), Pa."""
        t = min(max(torque_nm, 0.0), self._tmax)
        return self.zero_torque_pressure_pa + t * self.pressure_per_torque_pa_per_nm

    def pressure_to_torque(self, pressure_pa: float) -> float:
        """Static torque at chamber pressure ``pressure_pa`` (0 below P_ztp, <= T_max), N m."""
        t = (pressure_pa - self.zero_torque_pressure_pa) / self.pressure_per_torque_pa_per_nm
        return min(max(t, 0.0), self._tmax)

    def equilibrium(self, torque_nm: float) -> BrakeEquilibrium:
        """Steady x_v, P_a, x_a for a torque demand (sec 2.3.1), nominal friction.

        ``x_a,eq = F_d/K_d + x_ztp``, ``P_a,eq = (F_d + K_sa Np x_a,eq)/(A_p Np)``, and the spool
        where q_s = q_r. A demand at or below zero gives the zero-torque point.
        """
        t = min(max(float(torque_nm), 0.0), self._tmax)
        fd = t / self._ldt
        xa = fd / self._kd + self._xztp
        pa = (fd + self._ksa * self.p.n_pistons * xa) / self._npap
        if pa >= self._ps:
            raise ValueError(f"{torque_nm} N m needs {pa / 1e5:.1f} bar, above the supply")
        return BrakeEquilibrium(t, fd, xa, pa, self.zero_flow_spool(pa))


@compiled
def _substeps(k, n: int, xc: float, xv: float, vv: float, pa: float, xa: float,
              va: float) -> tuple[float, float, float, float, float]:
    """``n`` sub-steps of :meth:`HydraulicBrake.step` from (x_v, x_v', P_a, x_a, x_a') in SI
    units with the clipped spool command ``xc`` (m) held; ``k`` holds the step's constants (set
    by ``HydraulicBrake.prepare``). Returns the new (x_v, x_v', P_a, x_a, x_a')."""
    (p00, p01, p10, p11, g0, g1, h, xvmax, r, cs, tl2, ps, pr, beta, npap, ap, ksa, kdn, xztp,
     xamax, xdead, a, ac) = (k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8], k[9], k[10], k[11],
                             k[12], k[13], k[14], k[15], k[16], k[17], k[18], k[19], k[20], k[21], k[22])
    for _ in range(n):
        # spool: exact step of the linear 2nd order, then the travel stops
        xv, vv = p00 * xv + p01 * vv + g0 * xc, p10 * xv + p11 * vv + g1 * xc
        if xv > xvmax:
            xv, vv = xvmax, 0.0 if vv > 0.0 else vv
        elif xv < -xvmax:
            xv, vv = -xvmax, 0.0 if vv < 0.0 else vv
        # orifices: q = c A g(dp), g = dp (dp^2 + dp_lam^2)^-1/4, K_c = -dq_a/dP_a
        os_ = xv + r
        or_ = r - xv
        ds = ps - pa
        dr = pa - pr
        us = ds * ds + tl2
        ur = dr * dr + tl2
        rs = us ** -0.25
        rr = ur ** -0.25
        qa = 0.0
        kc = 0.0
        if os_ > 0.0:
            c = cs * os_
            qa = c * ds * rs
            kc = c * rs * (1.0 - 0.5 * ds * ds / us)
        if or_ > 0.0:
            c = cs * or_
            qa -= c * dr * rr
            kc += c * rr * (1.0 - 0.5 * dr * dr / ur)
        # piston force and its slope on the current contact segment
        if xa > xztp:
            fs = ksa * xa + kdn * (xa - xztp)
            kx = ksa + kdn
        else:
            fs = ksa * xa
            kx = ksa
        b = h * beta / (npap * (xa + xdead))
        # linearly implicit Euler in (va, pa): [m11 m12; m21 m22] [va+; pa+] = [r1; r2]
        m11 = ac + a * h * kx
        m12 = -a * ap
        m21 = b * npap
        m22 = 1.0 + b * kc
        r1 = va - a * fs
        r2 = pa + b * (qa + kc * pa)
        det = m11 * m22 - m12 * m21
        va = (r1 * m22 - m12 * r2) / det
        pa = (m11 * r2 - m21 * r1) / det
        xa += h * va
        if xa < 0.0:
            xa = 0.0
            if va < 0.0:
                va = 0.0
        elif xa > xamax:
            xa = xamax
            if va > 0.0:
                va = 0.0
        if pa < 0.0:      # cavitation: the chamber cannot pull below vapour pressure
            pa = 0.0
    return xv, vv, pa, xa, va
