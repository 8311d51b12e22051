"""Linearized heading dynamics of the roll-out plant, compared with the thesis (section 3.1).

The thesis prints four heading transfer functions of its own plant at 50 m/s over one
denominator ``s (s^2 + 0.8939 s + 0.7089)(s^2 + 0.6772 s + 5.353)``. Their labels "Psi/delta_c"
and "Psi/delta_s" are swapped with respect to the controllers that invert them (see
:data:`THESIS_TFS`): steering is the 1.23 one (per rad) and the differential brake the 3.76e-5
one (per N m of right-minus-left brake torque).

Method: finite-difference state-space linearization of :meth:`RolloutPlant._deriv` about a
straight roll at constant speed ``v`` (thrust balancing drag and rolling resistance, struts
and pitch at their static equilibrium, no brake, tyres free rolling). Like the thesis' five-pole
model the wheel-spin states are left out: the brake torque is passed straight to the ground
(``F_x = -T / R_e``, the quasi-static wheel), so the brake input is a differential torque.
At a symmetric equilibrium the longitudinal and lateral motions decouple exactly, so the
lateral-directional block (v, p, r, phi, psi) carries all four transfer functions; it has five
poles like the thesis' denominator: the heading integrator, the yaw-sideslip pair, and the
roll-on-struts pair.

Calibration (:func:`calibrate`): the yaw inertia, the tyre cornering stiffnesses and the
lateral aerodynamic derivatives (:data:`FIT_FIELDS`) are fitted by least squares on the log
frequency response over 0.1-10 rad/s of the steering, rudder and gust transfer functions
(``calibrate(exclude=("brake",))``; the values are in params.py). Achieved at 50 m/s
(``python -m plant_sim.rollout.linearize``)::

              gain (thesis)          real zero (thesis)   |G/G_thesis| 0.1-10 rad/s  phase
    steering  +1.231  (+1.23)        -0.760 (-0.7821)     0.977-1.027               2.3 deg
    rudder    -0.2775 (-0.28)        -0.682 (-0.6907)     0.990-1.035               1.9 deg
    gust      -0.0122 (-0.012)       -0.658 (-0.6427)     0.957-1.070               5.1 deg
    brake     +1.175e-4 (+3.76e-5)   -0.711 (-0.7349)     3.04-3.43                 5.3 deg
    yaw-sideslip poles -0.4431 +- 0.7103j  (thesis -0.4469 +- 0.7135j)

What cannot be matched, and why:

* The brake gain. Its high-frequency value is the yaw moment per N m of differential torque
  over Izz, ``(l_gear/2) / (R_e Izz)`` = 2.465 / (0.263 Izz): with the Izz the other three
  need (7.97e4 kg m^2) that is 3.1x the printed 3.76e-5. Matching it needs Izz ~ 2.5e5
  kg m^2, and fitting all four together leaves every one 30-45 % off (rms log error 0.17
  against 0.015). The printed value is close to what a lever of b_M = 0.74 m instead of the
  half-track would give (3.5e-5): a guess at the thesis' slip, not a fact. The brake loop of
  section 3.3 therefore has ~3.1x its designed gain on this plant (linear crossover
  11 rad/s, phase margin 66 deg with H_brake, instead of 4.2 rad/s and 55 deg).
* The second pole pair (thesis wn 2.31 rad/s, zeta 0.15) is the roll-on-gear mode, which
  nearly cancels in every Psi/input. With struts that carry the aircraft (0.1 m static
  stroke) and the Ixx of a 4.5 t jet it sits at ~14 rad/s; 2.31 rad/s would need ~8.5 kN/m
  struts (2.2 m static stroke) or Ixx ~ 4e5 kg m^2. Ours is the physical pair; it cancels as
  the thesis' does, so the heading responses above are unaffected.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.optimize
import scipy.signal

from plant_sim.rollout.kernel import IP, IPHI, IPSI, IQ, IR, ITHETA, IU, IV, IW, IZ, N_STATE
from plant_sim.rollout.model import RolloutConfig, RolloutPlant
from plant_sim.rollout.params import DEFAULT, VehicleParams

#: the thesis' common denominator (section 3.1), as polynomial factors
THESIS_DEN = ((1.0, 0.0), (1.0, 0.8939, 0.7089), (1.0, 0.6772, 5.353))
#: section 3.1 numerators: gain and factors, keyed by our input names (labels corrected)
THESIS_TFS = {
    "rudder": (-0.28, ((1.0, 0.6907), (1.0, 0.6491, 5.316))),
    "steering": (1.23, ((1.0, 0.7821), (1.0, 0.6682, 5.265))),  # printed "Psi/delta_c"
    "brake": (3.76e-5, ((1.0, 0.7349), (1.0, 0.6413, 5.155))),  # printed "Psi/delta_s"
    "gust": (-0.012, ((1.0, 0.6427), (1.0, 0.6562, 5.513))),
}
INPUTS = ("steering", "rudder", "brake", "gust")
LATERAL = (IV, IP, IR, IPHI, IPSI)


def thesis_tf(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) polynomial coefficients of a section 3.1 heading transfer function."""
    k, factors = THESIS_TFS[name]
    num = np.array([k])
    for f in factors:
        num = np.polymul(num, f)
    den = np.array([1.0])
    for f in THESIS_DEN:
        den = np.polymul(den, f)
    return num, den


class _Linearizer:
    """Holds a plant set up for linearization at a straight constant-speed roll."""

    def __init__(self, params: VehicleParams, v_mps: float, mu: float) -> None:
        cfg = RolloutConfig(v0_mps=v_mps, wheel_spinup="rolling", gust_count=0,
                            thrust_cut_t_s=-1.0, mu_dry=mu)
        pl = RolloutPlant(cfg, 1e-3, params=params)
        pl.lin_free_wheels = True
        pl._mu = [mu, mu, mu]
        self.plant = pl
        self.v = v_mps
        self.x0 = self._equilibrium()

    def f(self, x: list[float], u: tuple[float, float, float, float]) -> np.ndarray:
        pl = self.plant
        pl._ds, pl.delta_r_rad = u[0], u[1]
        pl.lin_torque_left_nm = -0.5 * u[2]
        pl.lin_torque_right_nm = 0.5 * u[2]
        pl._vg = u[3]
        return np.array(pl._deriv(list(x)))

    def _equilibrium(self) -> list[float]:
        x = [0.0] * N_STATE
        x[IU] = self.v
        x[IZ] = -self.plant.prm.cg_height_m + 0.05

        def res(z):
            x[IZ], x[ITHETA], self.plant._thrust = z[0], z[1], z[2] * 1e3
            d = self.f(x, (0.0, 0.0, 0.0, 0.0))
            return [d[IW], d[IQ] * 10.0, d[IU]]

        sol, _info, ier, msg = scipy.optimize.fsolve(res, [x[IZ], 0.0, 1.0], full_output=True,
                                                     xtol=1e-12)
        if ier != 1:
            raise RuntimeError(f"no roll-out equilibrium at {self.v} m/s: {msg}")
        res(sol)
        return list(x)

    def jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of the full 15-state model, inputs (delta_s, delta_r, delta_c, v_g)."""
        x0 = self.x0
        u0 = (0.0, 0.0, 0.0, 0.0)
        a = np.zeros((N_STATE, N_STATE))
        for j in range(N_STATE):
            h = 1e-6 * max(1.0, abs(x0[j]))
            xp, xm = list(x0), list(x0)
            xp[j] += h
            xm[j] -= h
            a[:, j] = (self.f(xp, u0) - self.f(xm, u0)) / (2 * h)
        steps = (1e-5, 1e-5, 1.0, 1e-3)
        b = np.zeros((N_STATE, 4))
        for j in range(4):
            up, um = list(u0), list(u0)
            up[j] += steps[j]
            um[j] -= steps[j]
            b[:, j] = (self.f(x0, tuple(up)) - self.f(x0, tuple(um))) / (2 * steps[j])
        return a, b


def lateral_state_space(params: VehicleParams = DEFAULT, v_mps: float = 50.0,
                        mu: float = 0.8) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Lateral-directional (A, B, A_full, B_full) about a straight roll at speed v.

    States (v, p, r, phi, psi) in SI; inputs (delta_s rad, delta_r rad, delta_c N m, v_g m/s).
    The full 15-state matrices are returned too (to check the decoupling).
    """
    lin = _Linearizer(params, v_mps, mu)
    a, b = lin.jacobians()
    idx = list(LATERAL)
    return a[np.ix_(idx, idx)], b[idx, :], a, b


def heading_tfs(params: VehicleParams = DEFAULT, v_mps: float = 50.0,
                mu: float = 0.8) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Psi/input transfer functions (num, den) of our plant, keyed by :data:`INPUTS`."""
    a, b, _, _ = lateral_state_space(params, v_mps, mu)
    c = np.zeros((1, 5))
    c[0, 4] = 1.0
    out = {}
    for j, name in enumerate(INPUTS):
        num, den = scipy.signal.ss2tf(a, b[:, j:j + 1], c, np.zeros((1, 1)))
        num = np.trim_zeros(np.where(np.abs(num[0]) < 1e-12 * np.max(np.abs(num[0])), 0.0,
                                     num[0]), "f")
        out[name] = (num, den)
    return out


def zpk_summary(num: np.ndarray, den: np.ndarray) -> dict:
    """High-frequency gain, zeros and poles of a transfer function (sorted by magnitude)."""
    z = np.roots(num)
    p = np.roots(den)
    return {"gain": float(num[0] / den[0]), "zeros": sorted(z, key=abs),
            "poles": sorted(p, key=abs)}


def quadratic_of(roots: list[complex]) -> tuple[float, float] | None:
    """(2 zeta wn, wn^2) of the first complex pair among ``roots``, or None."""
    for r in roots:
        if abs(r.imag) > 1e-9:
            return float(-2 * r.real), float(abs(r) ** 2)
    return None


def log_response_error(num: np.ndarray, den: np.ndarray, name: str,
                       w: np.ndarray) -> np.ndarray:
    """log(G_ours / G_thesis) at frequencies w (complex: real part = log gain ratio)."""
    tn, td = thesis_tf(name)
    s = 1j * w
    g = np.polyval(num, s) / np.polyval(den, s)
    gt = np.polyval(tn, s) / np.polyval(td, s)
    return np.log(g / gt)


#: parameters fitted by :func:`calibrate` and how they are mapped (log for positive ones)
FIT_FIELDS = ("izz_kgm2", "cy_main_n_rad", "cy_nose_n_rad", "cy_beta", "cn_beta", "cn_r",
              "cy_dr", "cn_dr")


def calibrate(params: VehicleParams = DEFAULT, v_mps: float = 50.0,
              exclude: tuple[str, ...] = ()) -> tuple[VehicleParams, float]:
    """Least-squares fit of :data:`FIT_FIELDS` to the section 3.1 responses (0.1-10 rad/s).

    ``exclude`` names inputs left out of the fit. Returns the fitted parameters and the RMS
    log error (dimensionless: 0.1 is about 10 % in gain or 5.7 deg in phase).
    """
    w = np.logspace(-1, 1, 25)
    names = [n for n in INPUTS if n not in exclude]
    x0 = np.array([getattr(params, f) for f in FIT_FIELDS])
    sign = np.sign(x0)
    sign[sign == 0] = 1.0

    def make(z: np.ndarray) -> VehicleParams:
        vals = sign * np.exp(z)
        return dataclasses.replace(params, **{f: float(v) for f, v in zip(FIT_FIELDS, vals)})

    def res(z: np.ndarray) -> np.ndarray:
        tfs = heading_tfs(make(z), v_mps)
        e = [log_response_error(*tfs[n], n, w) for n in names]
        e = np.concatenate(e)
        return np.concatenate([e.real, e.imag])

    sol = scipy.optimize.least_squares(res, np.log(np.abs(x0)), x_scale=1.0, diff_step=1e-4)
    fitted = make(sol.x)
    return fitted, float(np.sqrt(np.mean(sol.fun ** 2)))


def describe_match(params: VehicleParams = DEFAULT, v_mps: float = 50.0) -> str:
    """Text table of our heading TFs beside the thesis' (gain, real zero, yaw-sideslip pair)."""
    tfs = heading_tfs(params, v_mps)
    lines = [f"heading transfer functions at {v_mps} m/s: ours vs section 3.1"]
    for name in INPUTS:
        ours = zpk_summary(*tfs[name])
        th = zpk_summary(*thesis_tf(name))
        rz = [z for z in ours["zeros"] if abs(z.imag) < 1e-9]
        w = np.logspace(-1, 1, 25)
        e = log_response_error(*tfs[name], name, w)
        lines.append(
            f"  {name:8s} gain {ours['gain']:+.4g} (thesis {th['gain']:+.4g})  zeros "
            + ", ".join(f"{z:.4g}" for z in ours["zeros"])
            + f"  | gain ratio {np.exp(np.min(e.real)):.3f}..{np.exp(np.max(e.real)):.3f},"
            f" max phase err {math.degrees(np.max(np.abs(e.imag))):.1f} deg"
            + (f", real zero {rz[0].real:+.4f}" if rz else ""))
    poles = zpk_summary(*tfs["steering"])["poles"]
    lines.append("  poles " + ", ".join(f"{p:.4g}" for p in poles))
    lines.append("  thesis poles 0, " + ", ".join(
        f"{p:.4g}" for f in THESIS_DEN[1:] for p in np.roots(f)))
    return "\n".join(lines)


def main() -> None:  # pragma: no cover - manual tool
    """Print the match of the current parameters (``--calibrate`` to refit first)."""
    import sys
    prm = DEFAULT
    if "--calibrate" in sys.argv:
        prm, rms = calibrate(prm)
        print(f"fitted (rms log error {rms:.3f}):")
        for f in FIT_FIELDS:
            print(f"  {f} = {getattr(prm, f):.5g}")
    print(describe_match(prm))


if __name__ == "__main__":  # pragma: no cover
    main()
