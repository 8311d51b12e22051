"""LTI analysis of the four autopilots on the rolling airframe at constant roll rate (seed 002).

**Complex form** (notes section 3). With constant roll rate P each y-z pair is one complex
number ``x~ = x_y + i x_z``. In the roll-stabilized frame, with linear aerodynamics::

    v~' = (Z_alpha/(m U)) v~ + i U w~
    w~' = -i (M_alpha/(I U)) v~ + (M_delta/I) d~ + i (Ixx/I) P w~
    d~' = -(w_a - i P) d~ + w_a d~_c                 (first-order CAS on the body fins)
    A~  = (Z_alpha/(m g U)) v~                       (G)

two-loop ``d~_c = -i K_A (K_SS A~_c - A~) + K_q w~`` (the same matrix for 2B and 2R: the
law commutes with rotations); three-loop ``xi~' = sigma xi~ - i K_IA (K_SS A~_c - A~) +
K_theta w~``, ``d~_c = xi~ + K_q w~`` with ``sigma = i P`` for 3B (integrator in body axes)
and 0 for 3R. Here ``v~ = V + i W``, ``w~ = Q + i R``, ``d~ = dP + i dY``, and
``x~_stab = exp(i phi) x~_body``. Stable when ``max Re(lambda) < 0``; the DC response to an
inertial command is ``T = A~ / A~_c`` at s = 0: in-plane ``Re T``, out-of-plane ``Im T``.

**Sampled at 1 kHz** with the fin commands held in body axes (the bench): in body axes the
plant is LTI (``x~_body' = (A_stab - i P) x~_body + B d~_c``), so its zero-order-hold
discretization is exact; the laws are applied at the ticks (the 3R integrator seen in body
axes turns by ``exp(-i P T)`` per tick). Stable when the spectral radius is < 1; the growth
rate of a mode is ``ln|z| / T``. Seen from the roll-stabilized frame the sampled system is
``exp(i P T)`` times the body one (same spectral radius), which gives the DC response.

**Real oracle**: :func:`real_continuous` and :func:`real_discrete` build the 2n-state real
system from the body-axis equations (V, W, Q, R, dP, dY and the integrators), with the
roll-stabilized laws written with explicit rotation matrices at an arbitrary roll angle.
Their eigenvalues are those of the complex form shifted by ``-i P`` (body axes) together
with their conjugates (tested), and 2B and 2R give the same real matrix for any angle.

Damping ratios are taken from the roll-stabilized-frame eigenvalues (for discrete ones
``s = ln(z)/T``), the frame the command is given in.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from plant_sim.spin.params import DT_S, G_MPS2, SpinSettings
from tools.spin.gains import TOPOLOGIES, Gains
from tools.spin.small_linalg import expm

ONSET_HZ_MAX = 150.0  # scans stop here (notes: "none to 150")
ONSET_SCAN_HZ = 0.25  # scan step before bisection


@dataclass(frozen=True)
class ComplexModel:
    """``x' = A x + B A~_c`` (or ``x[k+1] = A x[k] + B A~_c``), ``A~ = C x``; complex."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray


def _coefficients(s: SpinSettings):
    v = s.vehicle
    return dict(za=v.Z_alpha_n_rad / (v.m_kg * v.U_mps), ma=v.M_alpha_nm_rad / (v.I_kgm2 * v.U_mps),
                md=v.M_delta_nm_rad / v.I_kgm2, ka=v.Z_alpha_n_rad / (v.m_kg * G_MPS2 * v.U_mps),
                ixr=v.Ixx_kgm2 / v.I_kgm2, U=v.U_mps, P=v.P_rad_s, wa=s.actuator.w_rad_s)


def _check(topology: str) -> None:
    if topology not in TOPOLOGIES:
        raise ValueError(f"topology {topology!r}: choose one of {', '.join(TOPOLOGIES)}")


def complex_continuous(s: SpinSettings, g: Gains, topology: str) -> ComplexModel:
    """Closed loop in the roll-stabilized frame (continuous), states v~, w~, d~ [, xi~]."""
    _check(topology)
    c = _coefficients(s)
    P, wa = c["P"], c["wa"]
    n = 3 if topology[0] == "2" else 4
    A = np.zeros((n, n), complex)
    B = np.zeros(n, complex)
    A[0, 0], A[0, 1] = c["za"], 1j * c["U"]
    A[1, 0], A[1, 1], A[1, 2] = -1j * c["ma"], 1j * c["ixr"] * P, c["md"]
    A[2, 2] = -(wa - 1j * P)
    if n == 3:  # d~_c = -i K_A K_SS A~_c + i K_A ka v~ + K_q w~
        A[2, 0] += wa * 1j * g.K_A * c["ka"]
        A[2, 1] += wa * g.K_q2
        B[2] = -1j * g.K_A * g.K_SS2 * wa
    else:  # d~_c = xi~ + K_q w~
        A[2, 1] += wa * g.K_q3
        A[2, 3] = wa
        A[3, 0], A[3, 1] = 1j * g.K_IA * c["ka"], g.K_theta
        A[3, 3] = 1j * P if topology == "3B" else 0.0
        B[3] = -1j * g.K_IA * g.K_SS3
    C = np.zeros(n, complex)
    C[0] = c["ka"]
    return ComplexModel(A, B, C)


def _body_plant_zoh(c: dict, dt: float):
    """ZOH discretization of the body-axis complex plant (v~, w~, d~) with input d~_c."""
    P = c["P"]
    A = np.array([[c["za"] - 1j * P, 1j * c["U"], 0.0],
                  [-1j * c["ma"], 1j * (c["ixr"] - 1.0) * P, c["md"]],
                  [0.0, 0.0, -c["wa"]]], complex)
    aug = np.zeros((4, 4), complex)
    aug[:3, :3] = A
    aug[2, 3] = c["wa"]
    E = expm(aug * dt)
    return E[:3, :3], E[:3, 3]


def complex_discrete(s: SpinSettings, g: Gains, topology: str, dt: float = DT_S) -> ComplexModel:
    """Sampled closed loop in body axes: ``z[k+1] = A z[k] + B exp(-i P k T) A~_c``.

    ``z = (v~, w~, d~)`` for the two-loop, plus ``eta[k]`` (the integrator before tick k's
    update, in body axes) for the three-loop. Fin commands held in body axes over the tick.
    """
    _check(topology)
    c = _coefficients(s)
    Phi, Gam = _body_plant_zoh(c, dt)
    ka = c["ka"]
    if topology[0] == "2":
        K = np.array([1j * g.K_A * ka, g.K_q2, 0.0])
        A = Phi + np.outer(Gam, K)
        B = Gam * (-1j * g.K_A * g.K_SS2)
        C = np.array([ka, 0, 0], complex)
        return ComplexModel(A, B, C)
    turn = cmath.exp(-1j * c["P"] * dt) if topology == "3R" else 1.0
    e_row = np.array([1j * g.K_IA * ka * dt, g.K_theta * dt, 0.0])  # xi[k] = eta[k] + e_row z + ...
    fin_row = e_row + np.array([0.0, g.K_q3, 0.0])  # d~_c = xi[k] + K_q w~
    A = np.zeros((4, 4), complex)
    A[:3, :3] = Phi + np.outer(Gam, fin_row)
    A[:3, 3] = Gam
    A[3, :3] = turn * e_row
    A[3, 3] = turn
    cmd = -1j * g.K_IA * g.K_SS3 * dt
    B = np.concatenate([Gam * cmd, [turn * cmd]])
    C = np.array([ka, 0, 0, 0], complex)
    return ComplexModel(A, B, C)


# --- figures of merit ------------------------------------------------------------------------

def max_real_part(s: SpinSettings, g: Gains, topology: str) -> float:
    """Largest real part of the continuous closed-loop eigenvalues (1/s)."""
    return float(np.linalg.eigvals(complex_continuous(s, g, topology).A).real.max())


def spectral_radius(s: SpinSettings, g: Gains, topology: str, dt: float = DT_S) -> float:
    """Spectral radius of the sampled closed loop."""
    return float(np.abs(np.linalg.eigvals(complex_discrete(s, g, topology, dt).A)).max())


def discrete_growth_rate(s: SpinSettings, g: Gains, topology: str, dt: float = DT_S) -> float:
    """``ln(spectral radius) / T`` (1/s): the envelope growth rate of the sampled loop's worst mode."""
    return math.log(spectral_radius(s, g, topology, dt)) / dt


def eigenvalues(s: SpinSettings, g: Gains, topology: str, discrete: bool = False,
                dt: float = DT_S) -> np.ndarray:
    """Roll-stabilized-frame eigenvalues as s-plane values (discrete: ``ln(exp(iPT) z)/T``)."""
    if not discrete:
        return np.linalg.eigvals(complex_continuous(s, g, topology).A)
    z = np.linalg.eigvals(complex_discrete(s, g, topology, dt).A)
    return np.log(z * cmath.exp(1j * s.vehicle.P_rad_s * dt)) / dt


def zeta_min(s: SpinSettings, g: Gains, topology: str, discrete: bool = False, dt: float = DT_S) -> float:
    """Smallest damping ratio ``-Re(lambda)/|lambda|`` of the closed-loop modes."""
    lam = eigenvalues(s, g, topology, discrete, dt)
    lam = lam[np.abs(lam) > 1e-9]
    return float((-lam.real / np.abs(lam)).min())


def dc_gain(s: SpinSettings, g: Gains, topology: str, discrete: bool = False, dt: float = DT_S) -> complex:
    """``T = A~/A~_c`` in steady state (roll-stabilized frame): in-plane Re T, out-of-plane Im T."""
    if not discrete:
        m = complex_continuous(s, g, topology)
        x = np.linalg.solve(m.A, -m.B)
        return complex(m.C @ x)
    m = complex_discrete(s, g, topology, dt)
    r = cmath.exp(1j * s.vehicle.P_rad_s * dt)
    z = np.linalg.solve(np.eye(len(m.B)) - r * m.A, r * m.B)
    return complex(m.C @ z)


def is_unstable(s: SpinSettings, g: Gains, topology: str, discrete: bool = False, dt: float = DT_S) -> bool:
    if discrete:
        return spectral_radius(s, g, topology, dt) >= 1.0
    return max_real_part(s, g, topology) >= 0.0


def onset_roll_hz(s: SpinSettings, g: Gains, topology: str, discrete: bool = False, dt: float = DT_S,
                  hz_max: float = ONSET_HZ_MAX, scan_hz: float = ONSET_SCAN_HZ, tol_hz: float = 1e-4) -> float | None:
    """Lowest roll rate (Hz, >= 0) at which the loop is unstable; None if stable up to ``hz_max``.

    A scan in steps of ``scan_hz`` finds the first unstable rate, then bisection narrows the
    boundary to ``tol_hz``. (An unstable band narrower than the scan step can be missed.)
    """
    def unstable(hz: float) -> bool:
        return is_unstable(s.with_(**{"vehicle.roll_hz": hz}), g, topology, discrete, dt)

    if unstable(0.0):
        return 0.0
    lo = 0.0
    n = int(math.ceil(hz_max / scan_hz))
    for i in range(1, n + 1):
        hi = min(i * scan_hz, hz_max)
        if unstable(hi):
            while hi - lo > tol_hz:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
            return hi
        lo = hi
    return None


@dataclass(frozen=True)
class Analysis:
    """All figures of one topology at one flight condition."""

    topology: str
    roll_hz: float
    max_re: float  # 1/s, continuous
    zeta_min: float  # continuous
    dc: complex  # continuous
    rho: float  # spectral radius at the tick
    growth_d: float  # 1/s, ln(rho)/T
    zeta_min_d: float
    dc_d: complex


def analyse(s: SpinSettings, g: Gains, topology: str, dt: float = DT_S) -> Analysis:
    rho = spectral_radius(s, g, topology, dt)
    return Analysis(topology, s.vehicle.roll_hz, max_real_part(s, g, topology), zeta_min(s, g, topology),
                    dc_gain(s, g, topology), rho, math.log(rho) / dt, zeta_min(s, g, topology, True, dt),
                    dc_gain(s, g, topology, True, dt))


# --- the real oracle, from the body-axis equations ---------------------------------------------

def _rot(phi: float) -> np.ndarray:
    """Body -> roll-stabilized components of a y-z pair: ``(c y - s z, s y + c z)``."""
    c, sn = math.cos(phi), math.sin(phi)
    return np.array([[c, -sn], [sn, c]])


_JACC = np.array([[0.0, -1.0], [1.0, 0.0]])  # (e_z, e_y) = (-A_z, A_y) for zero command


def _body_real_plant(s: SpinSettings):
    """Real body-axis plant: states (V, W, Q, R, dP, dY), input (dP_c, dY_c), and C_A, C_w."""
    v = s.vehicle
    P, U, m, I = v.P_rad_s, v.U_mps, v.m_kg, v.I_kgm2
    za, ma, md = v.Z_alpha_n_rad / (m * U), v.M_alpha_nm_rad / (I * U), v.M_delta_nm_rad / I
    gy = (I - v.Ixx_kgm2) / I
    wa = s.actuator.w_rad_s
    A = np.zeros((6, 6))
    A[0, 0], A[0, 1], A[0, 3] = za, P, -U  # V' = Fy/m + P W - R U
    A[1, 0], A[1, 1], A[1, 2] = -P, za, U  # W' = Fz/m - P V + Q U
    A[2, 1], A[2, 3], A[2, 4] = ma, gy * P, md  # Q' = M_a W/U + M_d dP + (1 - Ixx/I) P R
    A[3, 0], A[3, 2], A[3, 5] = -ma, -gy * P, md  # R' = -M_a V/U + M_d dY - (1 - Ixx/I) P Q
    A[4, 4] = A[5, 5] = -wa
    B = np.zeros((6, 2))
    B[4, 0] = B[5, 1] = wa
    CA = np.zeros((2, 6))
    CA[0, 0] = CA[1, 1] = v.Z_alpha_n_rad / (m * G_MPS2 * U)  # (A_y, A_z) in G
    Cw = np.zeros((2, 6))
    Cw[0, 2] = Cw[1, 3] = 1.0
    return A, B, CA, Cw


def _law_matrices(g: Gains, topology: str, phi: float):
    """Fin command (dP, dY) = KA_y (A_y, A_z) + Kw (Q, R) [+ xi], built with rotations at ``phi``."""
    rin, rout = _rot(phi), _rot(-phi)
    if topology == "2B":
        return g.K_A * _JACC, g.K_q2 * np.eye(2)
    if topology == "2R":  # rotate measurements into the stabilized frame, fins back
        return rout @ (g.K_A * _JACC) @ rin, rout @ (g.K_q2 * np.eye(2)) @ rin
    raise ValueError(topology)


def real_continuous(s: SpinSettings, g: Gains, topology: str, phi: float = 0.7) -> np.ndarray:
    """Closed-loop real matrix in body axes (2n states), from the body-axis equations.

    3R's integrator is carried as its body-axis image ``xi_b = R(-phi) xi_stab``, whose
    derivative picks up ``d/dt R(-phi) = P [[0, 1], [-1, 0]] R(-phi)``.
    """
    _check(topology)
    A, B, CA, Cw = _body_real_plant(s)
    if topology[0] == "2":
        KA, Kw = _law_matrices(g, topology, phi)
        return A + B @ (KA @ CA + Kw @ Cw)
    rin, rout = _rot(phi), _rot(-phi)
    # integrator input seen in body axes: R(-phi) (K_IA J R(phi) A + K_theta R(phi) w) for 3R
    if topology == "3B":
        EA, Ew, turn = g.K_IA * _JACC, g.K_theta * np.eye(2), np.zeros((2, 2))
    else:
        EA, Ew = rout @ (g.K_IA * _JACC) @ rin, rout @ (g.K_theta * np.eye(2)) @ rin
        turn = s.vehicle.P_rad_s * np.array([[0.0, 1.0], [-1.0, 0.0]])
    Kw = g.K_q3 * np.eye(2) if topology == "3B" else rout @ (g.K_q3 * np.eye(2)) @ rin
    M = np.zeros((8, 8))
    M[:6, :6] = A + B @ (Kw @ Cw)
    M[:6, 6:] = B
    M[6:, :6] = EA @ CA + Ew @ Cw
    M[6:, 6:] = turn
    return M


def real_discrete(s: SpinSettings, g: Gains, topology: str, dt: float = DT_S, phi: float = 0.7) -> np.ndarray:
    """Sampled closed loop, real, body axes (ZOH of the real plant by ``expm``, laws at the ticks)."""
    _check(topology)
    A, B, CA, Cw = _body_real_plant(s)
    aug = np.zeros((8, 8))
    aug[:6, :6], aug[:6, 6:] = A, B
    E = expm(aug * dt)
    Phi, Gam = E[:6, :6], E[:6, 6:]
    if topology[0] == "2":
        KA, Kw = _law_matrices(g, topology, phi)
        return Phi + Gam @ (KA @ CA + Kw @ Cw)
    rin, rout = _rot(phi), _rot(-phi)
    if topology == "3B":
        EA, Ew, turn = g.K_IA * _JACC, g.K_theta * np.eye(2), np.eye(2)
        Kw = g.K_q3 * np.eye(2)
    else:  # stabilized integrator, body image; from tick to tick it turns by R(-P T)
        EA, Ew = rout @ (g.K_IA * _JACC) @ rin, rout @ (g.K_theta * np.eye(2)) @ rin
        turn = _rot(-s.vehicle.P_rad_s * dt)
        Kw = rout @ (g.K_q3 * np.eye(2)) @ rin
    E_row = dt * (EA @ CA + Ew @ Cw)  # xi[k] = eta[k] + E_row x[k]
    M = np.zeros((8, 8))
    M[:6, :6] = Phi + Gam @ (E_row + Kw @ Cw)
    M[:6, 6:] = Gam
    M[6:, :6] = turn @ E_row
    M[6:, 6:] = turn
    return M


# --- the tables of the notes, for the command line and the app's analysis ----------------------

def onset_table(s: SpinSettings, g: Gains, ixx_values: tuple[float, ...] = (0.0, 5.0)) -> dict:
    """``{(topology, Ixx, discrete): onset Hz or None}`` for 2B (= 2R), 3B, 3R."""
    return {(top, ixx, d): onset_roll_hz(s.with_(**{"vehicle.Ixx_kgm2": ixx}), g, top, d)
            for top in ("2B", "3B", "3R") for ixx in ixx_values for d in (False, True)}


def format_report(s: SpinSettings, g: Gains, roll_hz: tuple[float, ...] = (0.2, 2.0, 10.0, 20.0)) -> str:
    """Onset table and 1 kHz DC responses (in-plane, out-of-plane) as text."""
    lines = [f"gains: {g.source}; airframe U = {s.vehicle.U_mps:g} m/s, CAS {s.actuator.bw_hz:g} Hz",
             "instability onset (Hz): topology  Ixx  continuous  1 kHz"]
    table = onset_table(s, g)
    fmt = lambda x: "none<=150" if x is None else f"{x:.2f}"  # noqa: E731
    for top in ("2B", "3B", "3R"):
        for ixx in (0.0, 5.0):
            lines.append(f"  {top:3s} {ixx:4g}  {fmt(table[(top, ixx, False)]):>10s}  {fmt(table[(top, ixx, True)]):>9s}")
    lines.append(f"DC response at 1 kHz, Ixx {s.vehicle.Ixx_kgm2:g}: roll Hz  topology  in-plane  out-of-plane")
    for hz in roll_hz:
        for top in ("2B", "3B", "3R"):
            sh = s.with_(**{"vehicle.roll_hz": hz})
            if is_unstable(sh, g, top, True):
                lines.append(f"  {hz:5g}  {top}  unstable (growth {discrete_growth_rate(sh, g, top):+.3f} /s)")
            else:
                T = dc_gain(sh, g, top, True)
                lines.append(f"  {hz:5g}  {top}  {T.real:8.4f}  {T.imag:8.4f}")
    return "\n".join(lines)


if __name__ == "__main__":
    from plant_sim.spin.params import DEFAULT
    from tools.spin.design import document_gains

    print(format_report(DEFAULT, document_gains()))  # noqa: T201 (command-line output)
