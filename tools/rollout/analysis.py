"""Design checks of seed 001's control loops: pressure loop (ch 2), heading axes (ch 3), ground
path (sec 4.2), and the Figure 2.13 step comparison. Init-time float code (python-control).

Everything about the brake is built FROM the nonlinear model :mod:`plant_sim.rollout.brake`:
the equilibrium of sec 2.3.1, the flow gains K_v/K_c of sec 2.3.2 (the model's own partial
derivatives), G_p, G_x and the servo-valve G_v. That G_v G_p is compared root by root with the
printed one, and checked once more against a numerical Jacobian of the model's right-hand side.

Units: pressure Pa, spool m, torque N m, frequency rad/s, angles deg in reports.

Choices where the document is garbled or silent (each also in :data:`NOTES`):

* Ground path: ``C_y = 172 (s+0.68)/(s+3)`` with ``G = 34/(s(s+0.68))`` gives a loop
  ``5848/(s(s+3))``, crossover near 76 rad/s and ~2 deg of phase margin, not the printed
  67.7 deg at 1.23 rad/s. A crossover at 1.23 rad/s with 67.7 deg needs the pole at 3 (it is) and
  loop gain 1.23 * |1.23j + 3| = 3.99: the gain is 2/17 (34 * 2/17 = 4, the desired loop
  4/(s(s+3)), w_n = 2 rad/s, zeta = 0.75). "172" is the OCR of the stacked fraction 2 over 17.
* Rudder actuator: not printed; sec 3.1 says the old actuators were "a first order with
  bandwidth 25 rad/s" and sec 3.4 that the rudder actuator "is the same": H_r = 25/(s+25).
  It reproduces the printed 49.5 deg at 4.15 rad/s.
* Rudder sign: Psi/delta_r has gain -0.28 (positive rudder yaws the nose left) while C_rudder
  is positive; the loop is closed on -Psi/delta_r (the rudder command sign convention).
* Plant-to-axis assignment: each heading controller's denominator is the numerator of the plant
  it inverts: steering <-> Psi/delta_c (1.23 ...), brake <-> Psi/delta_s (3.76e-5 ...).
* Heading controllers are improper (5 zeros over 4 poles). Digitized they get a roll-off pole at
  200 Hz (the pressure controller's own roll-off), Tustin at 1 kHz, and the loop is closed on
  the ZOH-sampled plant and actuator; the margin cost is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np
from scipy.optimize import brentq

from tools.rollout.design import HEADING_ROLLOFF_HZ as FLYING_HEADING_ROLLOFF_HZ
from tools.design.tustin import ContinuousZpk, DiscreteZpk, continuous_from_text, tustin
from plant_sim.rollout.brake import BrakeParams, HydraulicBrake

G0 = 9.81
FS_HZ = 1000.0                      # Table 4.1: pressure and heading loops at 1 kHz
ROLLOFF_HZ = 200.0                  # sec 2.3.3: roll-off 1256.6 rad/s
SENSOR_LSB_PA = 0.05e5              # sec 2.3.3: 12-bit, (Ps - Pr)/2^12 = 0.05 bar
SENSOR_COUNTS = 4096
XV_LSB_M = 0.02e-6                  # interfaces/can/rollout.dbc XV_LEFT: 0.02 um

# sec 2.3.1 equilibrium of the roll-out
MASS_KG = 4536.0                    # Table 1.1
DECEL_M_S2 = 3.0                    # sec 2.3.1
MAIN_GEAR_SHARE = 0.85              # sec 2.3.1
ROLLING_RADIUS_M = 0.275            # Rr, sec 4.1.2

PRINTED_GVGP = ("2.5075e19*(s^2+5000*s+1.582e8)",
                "(s+137.9)*(s^2+527.8*s+1.421e5)*(s^2+5082*s+2.524e8)")
PRINTED_PRESSURE_C = ("3e-15*(s+250)*(s+100)", "s")
PRINTED_PRESSURE_CD = (2.7349e-12, (0.7778, 0.9048), (1.0, 0.2283))
PRINTED_H_BRAKE = ("47260*(s+250)*(s+100)", "(s+157)*(s+46.8)*(s^2+462.754*s+160801)")

_DEN_PSI = "s*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)"
PLANTS = {  # sec 3.1, printed Psi / delta
    "rudder": ("-0.28*(s+0.6907)*(s^2+0.6491*s+5.316)", _DEN_PSI),
    "brake": ("3.76e-5*(s+0.7349)*(s^2+0.6413*s+5.155)", _DEN_PSI),
    "steering": ("1.23*(s+0.7821)*(s^2+0.6682*s+5.265)", _DEN_PSI),
}
_NUM_C = "(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)"
CONTROLLERS = {  # sec 3.2-3.4
    "steering": (f"2.9238*{_NUM_C}", "s*(s+0.7821)*(s^2+0.6682*s+5.265)"),
    "brake": (f"95725*{_NUM_C}", "s*(s+0.7349)*(s^2+0.6413*s+5.155)"),
    "rudder": (f"12.74*{_NUM_C}", "s*(s+0.6907)*(s^2+0.6491*s+5.316)"),
}
ACTUATORS = {
    "steering": ("2700", "(s+20)*(s+135)"),          # sec 3.1
    "brake": PRINTED_H_BRAKE,                         # sec 3.3 (OCR-garbled, DC gain 1)
    "rudder": ("25", "s+25"),                         # not printed: sec 3.1 "first order, 25 rad/s"
}
LOOP_SIGN = {"steering": 1.0, "brake": 1.0, "rudder": -1.0}
DOC_HEADING = {"steering": (45.4, 4.12), "brake": (55.2, 4.18), "rudder": (49.5, 4.15)}
GROUND_PLANT = ("34", "s*(s+0.68)")                 # sec 4.2, y / Psi_i
GROUND_C_PRINTED = ("172*(s+0.68)", "s+3")
GROUND_C = ("0.11764705882352941*(s+0.68)", "s+3")   # 2/17, see the module docstring

NOTES = (
    "Ps = 210 bar (Table 4.3 prints 21 bar): sec 2.3.3's (Ps-Pr)/2^12 = 0.05 bar and the 4000 N m "
    "maximum torque both need ~210 bar; 21 bar is the Figure 2.13 step.",
    "Cp = 0.13 kcal/(kg K) = 544 J/(kg K) (printed J/(kg K)).",
    "k = Ksa + Kd/Np (printed Ksa + Kd Np); Kc uses sqrt(Pa - Pr) (printed sqrt(Pr - Pa)).",
    "ground path gain 2/17 (printed 172), rudder actuator 25/(s+25), loop closed on -Psi/delta_r.",
    f"heading controllers digitized with a roll-off pole, Tustin 1 kHz, ZOH plant: the flight software "
    f"flies {FLYING_HEADING_ROLLOFF_HZ:g} Hz ('as flown' rows; a parameter, HDG_ROLLOFF).",
)


# --------------------------------------------------------------------------------------------
# transfer functions


def tf_from_text(num: str, den: str) -> control.TransferFunction:
    """Factored text (``tools.design.tustin`` syntax) -> python-control TF."""
    return tf_from_zpk(continuous_from_text(num, den))


def tf_from_zpk(c: ContinuousZpk) -> control.TransferFunction:
    num = np.real(np.poly(c.zeros)) * c.k if c.zeros else np.array([c.k])
    den = np.real(np.poly(c.poles)) if c.poles else np.array([1.0])
    return control.tf(num, den)


def design_torque_nm() -> float:
    """Sec 2.3.1: braking torque of one main wheel at -3 m/s^2, mains carrying 85 %, N m.

    mu = a / (0.85 g) = 0.36; F_a = mu 0.85 m g / Nr; T = F_a R_e.
    """
    nr = BrakeParams().n_braking_wheels
    mu = DECEL_M_S2 / (MAIN_GEAR_SHARE * G0)
    return mu * MAIN_GEAR_SHARE * MASS_KG * G0 / nr * ROLLING_RADIUS_M


@dataclass(frozen=True)
class PressurePlant:
    """Linearized brake at an equilibrium (sec 2.3.2): gains and TFs (Pa and m)."""

    brake: HydraulicBrake
    torque_nm: float
    xv_eq_m: float
    pa_eq_pa: float
    xa_eq_m: float
    kv: float
    kc: float
    volume_m3: float
    gp: control.TransferFunction        # P_a / x_v
    gx: control.TransferFunction        # x_a / x_v
    gv: control.TransferFunction        # x_v / x_cmd (servo-valve)

    @property
    def gvgp(self) -> control.TransferFunction:
        return self.gv * self.gp


def linearize(torque_nm: float | None = None, params: BrakeParams | None = None) -> PressurePlant:
    """Sec 2.3.2 from the nonlinear model at the equilibrium holding ``torque_nm``.

    Delta(s) = -[V mp/beta s^3 + (Kc mp + V C/beta) s^2 + (Np Ap^2 + Kc C + V k/beta) s + k Kc]
    with V = Np Ap (x_a,eq + x_dead) and k = Ksa + Kd/Np; G_p = -K_v (mp s^2 + C s + k)/Delta,
    G_x = -K_v A_p / Delta.
    """
    p = params or BrakeParams()
    b = HydraulicBrake(p)
    t = design_torque_nm() if torque_nm is None else torque_nm
    eq = b.equilibrium(t)
    kv, kc = b.flow_gains(eq.xv_m, eq.pa_pa)
    ap, npap = p.a_piston_m2, p.n_pistons * p.a_piston_m2
    v = npap * (eq.xa_m + p.x_dead_m)
    mp, c, beta = p.m_piston_kg, p.c_damp_n_s_m, p.beta_pa
    k = p.k_spring_n_m + p.kd_n_m / p.n_pistons
    delta = [v * mp / beta, kc * mp + v * c / beta, npap * ap + kc * c + v * k / beta, k * kc]
    gp = control.tf([kv * mp, kv * c, kv * k], delta)
    gx = control.tf([kv * ap], delta)
    wv, zv = p.omega_v_rad_s, p.zeta_v
    gv = control.tf([wv * wv], [1.0, 2 * zv * wv, wv * wv])
    return PressurePlant(b, t, eq.xv_m, eq.pa_pa, eq.xa_m, kv, kc, v, gp, gx, gv)


def jacobian_gvgp(plant: PressurePlant) -> control.StateSpace:
    """x_cmd -> P_a of the model's ``rhs`` linearized by central differences (cross-check).

    Perturbations: 1e-3 of a typical excursion of each state (1 um, 1 mm/s, 1 bar, 10 um, 1 mm/s);
    the contact kink is 18 um away from x_a,eq, so the differences never straddle it.
    """
    b = plant.brake
    x0 = np.array([plant.xv_eq_m, 0.0, plant.pa_eq_pa, plant.xa_eq_m, 0.0])
    scale = np.array([1e-6, 1e-3, 1e5, 1e-5, 1e-3]) * 1e-3
    u0 = plant.xv_eq_m

    def f(x, u):
        return np.array(b.rhs(x[0], x[1], x[2], x[3], x[4], u))

    a = np.zeros((5, 5))
    for j in range(5):
        d = np.zeros(5)
        d[j] = scale[j]
        a[:, j] = (f(x0 + d, u0) - f(x0 - d, u0)) / (2 * d[j])
    du = 1e-9
    bb = ((f(x0, u0 + du) - f(x0, u0 - du)) / (2 * du)).reshape(5, 1)
    cc = np.array([[0.0, 0.0, 1.0, 0.0, 0.0]])
    return control.ss(a, bb, cc, np.zeros((1, 1)))


def tf_roots(sys: control.TransferFunction) -> tuple[np.ndarray, np.ndarray, float]:
    """(zeros, poles, high-frequency gain num[0]/den[0]) of a SISO TF."""
    num = np.atleast_1d(np.squeeze(sys.num[0][0]))
    den = np.atleast_1d(np.squeeze(sys.den[0][0]))
    return np.roots(num), np.roots(den), float(num[0] / den[0])


def match_roots(model: np.ndarray, printed: np.ndarray) -> list[tuple[complex, complex, float]]:
    """Pair each printed root with the nearest model root: (printed, model, |d|/|printed|)."""
    left = list(model)
    out = []
    for r in sorted(printed, key=lambda z: (abs(z), z.imag)):
        i = int(np.argmin([abs(m - r) for m in left]))
        m = left.pop(i)
        out.append((complex(r), complex(m), abs(m - r) / abs(r)))
    return out


# --------------------------------------------------------------------------------------------
# margins


@dataclass(frozen=True)
class Margins:
    """Phase margin (deg) at crossover (rad/s), gain margin (dB, inf if none) at its frequency."""

    pm_deg: float
    wc_rad_s: float
    gm_db: float
    wg_rad_s: float


def margins(loop: control.LTI) -> Margins:
    """python-control ``stability_margins`` of a loop, GM in dB."""
    gm, pm, _, wg, wc, _ = control.stability_margins(loop)
    gm_db = math.inf if (gm is None or not np.isfinite(gm)) else 20 * math.log10(gm)
    return Margins(float(pm), float(wc), gm_db, float(wg) if np.isfinite(wg) else math.nan)


def margins_from_response(resp, w_lo: float = 1e-2, w_hi: float = 3000.0) -> Margins:
    """Margins of a loop given as a frequency-response function ``resp(w) -> complex array``.

    Used for the digitized loops, whose controllers are kept factored (an expanded polynomial in
    z with six roots near z = 1 loses its value to cancellation at low frequency).
    """
    w = np.logspace(math.log10(w_lo), math.log10(w_hi), 4000)
    h = resp(w)
    mag = np.abs(h)
    ph = np.unwrap(np.angle(h))
    pm, wc = math.nan, math.nan
    idx = np.nonzero((mag[:-1] >= 1) & (mag[1:] < 1))[0]
    if idx.size:
        i = idx[0]
        wc = brentq(lambda x: abs(resp(np.array([x]))[0]) - 1.0, w[i], w[i + 1])
        phc = np.interp(math.log(wc), np.log(w[i:i + 2]), ph[i:i + 2])
        pm = math.degrees(phc) + 180.0
        pm = (pm + 180.0) % 360.0 - 180.0
    gm_db, wg = math.inf, math.nan
    rel = np.angle(-h)                 # 0 where the loop phase is an odd multiple of -180 deg
    idx = np.nonzero((np.sign(rel[:-1]) != np.sign(rel[1:])) & (np.abs(rel[:-1]) < 1.0)
                     & (np.abs(rel[1:]) < 1.0))[0]
    if idx.size:
        i = idx[0]
        wg = brentq(lambda x: float(np.angle(-resp(np.array([x]))[0])), w[i], w[i + 1])
        gm_db = -20 * math.log10(abs(resp(np.array([wg]))[0]))
    return Margins(pm, wc, gm_db, wg)


def bandwidth_phase45(closed: control.LTI, w_lo: float = 1.0, w_hi: float = 1e4) -> float:
    """Thesis footnote 1: frequency where the closed-loop phase reaches -45 deg, rad/s."""
    w = np.logspace(math.log10(w_lo), math.log10(w_hi), 3000)
    ph = np.degrees(np.unwrap(np.angle(closed(1j * w))))
    i = int(np.nonzero(ph <= -45.0)[0][0])
    return float(brentq(lambda x: math.degrees(np.angle(closed(1j * x))) + 45.0, w[i - 1], w[i]))


def bandwidth_3db(closed: control.LTI) -> float:
    """Classical -3 dB bandwidth of a closed loop, rad/s."""
    return float(control.bandwidth(closed))


# --------------------------------------------------------------------------------------------
# pressure loop


def pressure_controller_zpk(rolloff: bool = True) -> ContinuousZpk:
    c = continuous_from_text(*PRINTED_PRESSURE_C)
    if rolloff:
        wr = 2 * math.pi * ROLLOFF_HZ
        c = ContinuousZpk(c.zeros, c.poles + (complex(-wr),), c.k * wr)
    return c


def pressure_controller_digital() -> DiscreteZpk:
    """Tustin at 1 kHz of C with the 200 Hz roll-off (sec 2.3.3), via ``tools.design.tustin``."""
    return tustin(continuous_from_text(*PRINTED_PRESSURE_C), FS_HZ, rolloff_hz=ROLLOFF_HZ)


def _ss_response(sys: control.LTI, w: np.ndarray) -> np.ndarray:
    """Frequency response of a (possibly discrete) state-space system at w rad/s."""
    sys = control.ss(sys) if not isinstance(sys, control.StateSpace) else sys
    if sys.dt:
        x = np.exp(1j * w * sys.dt)
    else:
        x = 1j * w
    a, b, c, d = sys.A, sys.B, sys.C, sys.D
    n = a.shape[0]
    out = np.empty(len(w), dtype=complex)
    eye = np.eye(n)
    for i, xi in enumerate(x):
        out[i] = (c @ np.linalg.solve(xi * eye - a, b))[0, 0] + d[0, 0]
    return out


@dataclass
class PressureLoopReport:
    plant: PressurePlant
    root_table: list[tuple[str, complex, complex, float]]
    gain_model: float
    gain_printed: float
    jacobian_err: float
    margins_no_rolloff: Margins
    margins_rolloff: Margins
    margins_digital: Margins
    bw45_no_rolloff: float
    bw45_rolloff: float
    bw3db_rolloff: float
    closed_poles: np.ndarray            # C (with roll-off) G_v G_p closed loop
    closed_poles_no_rolloff: np.ndarray
    digital: DiscreteZpk


def pressure_loop(params: BrakeParams | None = None) -> PressureLoopReport:
    """Sec 2.3.3: G_v G_p vs the printed one, margins and bandwidth with C (and its roll-off)."""
    plant = linearize(params=params)
    gvgp = control.minreal(plant.gvgp, verbose=False)
    printed = tf_from_text(*PRINTED_GVGP)
    zm, pm_, km = tf_roots(gvgp)
    zp, pp, kp = tf_roots(printed)
    table = [("zero", *r) for r in match_roots(zm, zp)] + [("pole", *r) for r in match_roots(pm_, pp)]
    # DC-relevant gain: the printed 2.5075e19 is num[0]/den[0] of the factored form
    jac = jacobian_gvgp(plant)
    w = np.logspace(0, 4.5, 60)
    h_a = gvgp(1j * w)
    h_j = _ss_response(jac, w)
    jerr = float(np.max(np.abs(h_j - h_a) / np.abs(h_a)))
    c0 = tf_from_zpk(pressure_controller_zpk(False))
    c1 = tf_from_zpk(pressure_controller_zpk(True))
    l0, l1 = c0 * gvgp, c1 * gvgp
    cl1 = control.feedback(l1, 1)
    cl0 = control.feedback(l0, 1)
    dig = pressure_controller_digital()
    plant_d = control.c2d(control.ss(gvgp), 1.0 / FS_HZ, "zoh")
    md = margins_from_response(lambda x: dig.response(x) * _ss_response(plant_d, x), 1.0, 3000.0)
    return PressureLoopReport(plant, table, km, kp, jerr, margins(l0), margins(l1), md,
                              bandwidth_phase45(cl0), bandwidth_phase45(cl1), bandwidth_3db(cl1),
                              np.sort_complex(control.poles(cl1)),
                              np.sort_complex(control.poles(cl0)), dig)


# --------------------------------------------------------------------------------------------
# heading and ground path


@dataclass(frozen=True)
class AxisReport:
    name: str
    continuous: Margins
    digital: Margins
    doc_pm_deg: float
    doc_wc_rad_s: float


def _bench_plant_tf(name: str):
    """Psi / input of the bench plant (plant_sim.rollout.linearize at 50 m/s, dry runway)."""
    from plant_sim.rollout.linearize import heading_tfs
    num, den = heading_tfs()[name]
    return control.tf(num, den)


def heading_axes(rolloff_hz: float = FLYING_HEADING_ROLLOFF_HZ, plant: str = "printed") -> list[AxisReport]:
    """C * G * H margins per axis, continuous and digitized (Tustin 1 kHz + roll-off, ZOH plant).

    ``plant``: "printed" for the section 3.1 TFs the controllers invert, "bench" for the
    linearization of our own roll-out plant (what the flight software really flies)."""
    out = []
    for name in ("steering", "brake", "rudder"):
        cz = continuous_from_text(*CONTROLLERS[name])
        g = (tf_from_text(*PLANTS[name]) if plant == "printed" else _bench_plant_tf(name)) * LOOP_SIGN[name]
        h = tf_from_text(*ACTUATORS[name])
        gh = control.minreal(g * h, verbose=False)
        loop = control.minreal(tf_from_zpk(cz) * gh, verbose=False)
        cont = margins(loop)
        cd = tustin(cz, FS_HZ, rolloff_hz=rolloff_hz)
        ghd = control.c2d(control.ss(gh), 1.0 / FS_HZ, "zoh")
        dig = margins_from_response(lambda x, cd=cd, ghd=ghd: cd.response(x) * _ss_response(ghd, x),
                                    0.05, 3000.0)
        pm, wc = DOC_HEADING[name]
        out.append(AxisReport(name, cont, dig, pm, wc))
    return out


def ground_path_as_flown() -> Margins:
    """The ground-path loop as the flight software flies it: C_y at 100 Hz, ZOH, then the
    heading-command lag of ``fsw.apps.rollout.heading_estimate.CommandLag`` (its default tau)."""
    from fsw.apps.rollout.chain import ChainConfig
    tau = ChainConfig().psi_cmd_tau_s
    g = tf_from_text(*GROUND_PLANT)
    lag = control.tf([1.0], [tau, 1.0]) if tau > 0 else control.tf([1.0], [1.0])
    cd = tustin(continuous_from_text(*GROUND_C), 100.0)
    gd = control.c2d(control.ss(control.minreal(lag * g, verbose=False)), 0.01, "zoh")
    return margins_from_response(lambda x: cd.response(x) * _ss_response(gd, x), 0.05, 300.0)


def ground_path() -> tuple[Margins, Margins, Margins]:
    """(reconstructed 2/17 gain continuous, same digitized at 100 Hz ZOH, printed 172 gain)."""
    g = tf_from_text(*GROUND_PLANT)
    c = tf_from_text(*GROUND_C)
    cont = margins(control.minreal(c * g, verbose=False))
    cd = tustin(continuous_from_text(*GROUND_C), 100.0)
    gd = control.c2d(control.ss(g), 0.01, "zoh")
    dig = margins_from_response(lambda x: cd.response(x) * _ss_response(gd, x), 0.05, 300.0)
    lit = margins(control.minreal(tf_from_text(*GROUND_C_PRINTED) * g, verbose=False))
    return cont, dig, lit


# --------------------------------------------------------------------------------------------
# Figure 2.13


@dataclass
class StepResult:
    """Perturbation step of the pressure demand (Pa) about the 2.3.1 equilibrium."""

    t_s: np.ndarray
    demand_pa: np.ndarray
    linear_pa: np.ndarray
    nonlinear_cont_pa: np.ndarray
    nonlinear_disc_pa: np.ndarray
    pa_eq_pa: float
    step_pa: float
    brake: HydraulicBrake = field(repr=False)

    @property
    def err_cont_pa(self) -> float:
        return float(np.max(np.abs(self.nonlinear_cont_pa - self.linear_pa)))

    @property
    def err_disc_pa(self) -> float:
        return float(np.max(np.abs(self.nonlinear_disc_pa - self.linear_pa)))

    def torque(self, pa: np.ndarray) -> np.ndarray:
        """Static torque of a pressure trace (the figure's axis), N m."""
        return np.array([self.brake.pressure_to_torque(x) for x in pa])


def _controller_ss_discrete(c: ContinuousZpk, h: float) -> tuple[np.ndarray, ...]:
    """First-order-hold discretization of a proper continuous controller at step ``h``.

    (A, B, C, D) with x+ = A x + B e, u = C x + D e; at h = 1e-5 s, 80 times faster than the
    roll-off pole, it is the continuous controller for the purpose of Figure 2.13.
    """
    d = control.c2d(control.ss(tf_from_zpk(c)), h, "foh")
    return np.asarray(d.A), np.asarray(d.B)[:, 0], np.asarray(d.C)[0], float(d.D[0, 0])


def digital_pressure_controller():
    """The fsw kernel chain: tustin -> pair_sections (inside quantize) -> quantize -> SosCascade.

    Input: pressure error in sensor counts as Q31 of full scale (count << 19); design gain scaled
    so the output is the spool command as a fraction of xv_max. Returns (cascade, out_frac).
    """
    from tools.design.quantize import quantize_cascade
    from fsw.filters import SosCascade

    d = pressure_controller_digital()
    p = BrakeParams()
    scale = SENSOR_LSB_PA * SENSOR_COUNTS / p.xv_max_m
    dn = DiscreteZpk(d.zeros, d.poles, d.k * scale, d.fs, d.marginal_poles, d.warnings)
    # the integrator reaches the full spool travel after ~330 full-scale samples (K_i T = 3.1e-3
    # of xv_max per full-scale sample): 10 headroom bits (3x margin) instead of the default 16
    # keep 6 more bits of output resolution (7.6e-9 m -> 1.2e-10 m of spool, 1e-3 bar)
    table = quantize_cascade(dn, in_frac=31, in_range=1.0, marginal_headroom_bits=10)
    return SosCascade(table), table.out_frac


def step_responses(step_pa: float = 21e5, t_end_s: float = 0.15,
                   params: BrakeParams | None = None, torque_nm: float | None = None) -> StepResult:
    """Figure 2.13: linear closed loop, nonlinear + continuous C, nonlinear + fixed-point C.

    (a) python-control step of C G_v G_p / (1 + C G_v G_p) (C with its roll-off).
    (b) the nonlinear brake at h = 1e-5 s (one implicit sub-step per call) with C integrated by
        its first-order-hold discretization at the same step: continuous to 1e-5 s.
    (c) the brake ticked at 1 ms; the 12-bit sensor (0.05 bar, rounded, clipped to 0..4095)
        sampled each tick, the error in counts through the fixed-point kernel, the output rounded
        to the DBC's 0.02 um and held (ZOH) over the tick.
    All in perturbation form: spool command = x_v,eq + controller output, controller state 0.
    ``torque_nm`` is the equilibrium (default: sec 2.3.1's 1871 N m; Figure 2.13's axis suggests
    the thesis stepped from about 2200 N m, which changes K_v, K_c by < 1 %).
    """
    p = params or BrakeParams()
    plant = linearize(torque_nm, params=p)
    n = int(round(t_end_s * FS_HZ))
    t = np.arange(n + 1) / FS_HZ
    c1 = pressure_controller_zpk(True)
    cl = control.feedback(tf_from_zpk(c1) * plant.gvgp, 1)
    _, y = control.step_response(cl, t)
    linear = plant.pa_eq_pa + step_pa * np.asarray(y)
    eq = plant.brake.equilibrium(plant.torque_nm)
    ref = eq.pa_pa + step_pa

    # (b) continuous controller
    h = 1e-5
    ad, bd, cd, dd = _controller_ss_discrete(c1, h)
    b = HydraulicBrake(p)
    b.set_state(eq.xv_m, eq.pa_pa, eq.xa_m)
    xc = np.zeros(ad.shape[0])
    per = int(round(1.0 / (FS_HZ * h)))
    cont = [b.pressure_pa]
    for _k in range(n):
        for _j in range(per):
            e = ref - b.pressure_pa
            u = float(cd @ xc) + dd * e
            xc = ad @ xc + bd * e
            b.step(h, eq.xv_m + u)
        cont.append(b.pressure_pa)

    # (c) fixed-point digital controller at 1 kHz
    cas, out_frac = digital_pressure_controller()
    b2 = HydraulicBrake(p)
    b2.set_state(eq.xv_m, eq.pa_pa, eq.xa_m)
    ref_counts = _counts(ref)
    disc = [b2.pressure_pa]
    out_scale = p.xv_max_m * 2.0 ** -out_frac
    for _k in range(n):
        err = ref_counts - _counts(b2.pressure_pa)
        y_int = cas.step(err << 19)
        u = round(y_int * out_scale / XV_LSB_M) * XV_LSB_M
        b2.step(1.0 / FS_HZ, eq.xv_m + u)
        disc.append(b2.pressure_pa)
    demand = np.full_like(t, ref)     # the demand steps at t = 0
    return StepResult(t, demand, linear, np.array(cont), np.array(disc), eq.pa_pa, step_pa, b)


def _counts(pa: float) -> int:
    c = int(round(pa / SENSOR_LSB_PA))
    return 0 if c < 0 else (SENSOR_COUNTS - 1 if c >= SENSOR_COUNTS else c)


def plot_step(res: StepResult, path: str) -> None:
    """Write Figure 2.13 (torque of the three responses and the demand) to ``path`` (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.step(res.t_s, res.torque(res.demand_pa), "k:", where="post", label="Demand")
    ax.plot(res.t_s, res.torque(res.linear_pa), label="Linear")
    ax.plot(res.t_s, res.torque(res.nonlinear_cont_pa), "--", label="Non linear continuous time")
    ax.plot(res.t_s, res.torque(res.nonlinear_disc_pa), "-.",
            label="Non linear discrete time (fixed point, 12-bit sensor)")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Torque [N m]")
    ax.set_title(f"Fig 2.13: {res.step_pa / 1e5:g} bar step about P_eq = {res.pa_eq_pa / 1e5:.1f} bar;"
                 f" max err {res.err_cont_pa / 1e5:.2f} / {res.err_disc_pa / 1e5:.2f} bar", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# the report


@dataclass(frozen=True)
class Check:
    """One row: a quantity, its value, the document's value, a requirement and pass/fail."""

    key: str
    value: float
    unit: str
    doc: float | None = None
    requirement: str = ""
    passed: bool | None = None
    note: str = ""


def _hbrake_modes(poles: np.ndarray) -> tuple[float, float, float, float]:
    """(slow real, fast real, w_n, zeta) of the four closed-loop poles below 1000 rad/s."""
    slow = [p for p in poles if abs(p) < 1000]
    reals = sorted(-p.real for p in slow if abs(p.imag) < 1e-9)
    pair = [p for p in slow if p.imag > 1e-9]
    wn = abs(pair[0])
    return reals[0], reals[1], wn, -pair[0].real / wn


def _req(value: float, op: str, limit: float) -> bool:
    return bool(value > limit) if op == ">" else bool(value >= limit)


def analyze(with_step: bool = True) -> tuple[list[Check], PressureLoopReport, StepResult | None]:
    """Every check of the ``hil analyze rollout`` table (and the Fig 2.13 run when asked)."""
    rep = pressure_loop()
    pl = rep.plant
    rows: list[Check] = [
        Check("torque_eq_nm", pl.torque_nm, "N m", None, "", None, "sec 2.3.1, per braking wheel"),
        Check("pa_eq_bar", pl.pa_eq_pa / 1e5, "bar"),
        Check("xa_eq_mm", pl.xa_eq_m * 1e3, "mm"),
        Check("xv_eq_um", pl.xv_eq_m * 1e6, "um"),
        Check("Kv_m2_s", pl.kv, "m^2/s"),
        Check("Kc_m3_s_Pa", pl.kc, "m^3/(s Pa)"),
        Check("GvGp_gain", rep.gain_model, "Pa/m s^-3", rep.gain_printed, "within 3 %",
              abs(rep.gain_model / rep.gain_printed - 1) < 0.03),
    ]
    for kind, printed, model, rel in rep.root_table:
        if printed.imag < 0:      # one row per conjugate pair
            continue
        key = f"GvGp_{kind}_{abs(printed):.0f}" + ("_pair" if printed.imag > 0 else "")
        rows.append(Check(key, abs(model), "rad/s", abs(printed), "within 3 %", bool(rel < 0.03),
                          f"model {model:.5g}, printed {printed:.5g} (|root|, rel err {rel:.2%})"))
    rows.append(Check("jacobian_vs_analytic", rep.jacobian_err, "rel", None, "< 1e-3",
                      rep.jacobian_err < 1e-3, "numerical Jacobian of rhs vs eq 2.13 TFs"))
    m0, m1, md = rep.margins_no_rolloff, rep.margins_rolloff, rep.margins_digital
    rows += [
        Check("pressure_pm_deg", m0.pm_deg, "deg", 98.6, "> 60", _req(m0.pm_deg, ">", 60),
              "C without roll-off"),
        Check("pressure_wc_rad_s", m0.wc_rad_s, "rad/s", 67.6),
        Check("pressure_gm_db", m0.gm_db, "dB", math.inf),
        Check("pressure_bw45_rad_s", rep.bw45_no_rolloff, "rad/s", 86.0, "> 80",
              _req(rep.bw45_no_rolloff, ">", 80), "closed-loop phase -45 deg (footnote 1)"),
        Check("pressure_pm_rolloff_deg", m1.pm_deg, "deg", None, "> 60", _req(m1.pm_deg, ">", 60),
              "with the 200 Hz roll-off"),
        Check("pressure_gm_rolloff_db", m1.gm_db, "dB"),
        Check("pressure_bw45_rolloff_rad_s", rep.bw45_rolloff, "rad/s", None, "> 80",
              _req(rep.bw45_rolloff, ">", 80)),
        Check("pressure_bw3db_rolloff_rad_s", rep.bw3db_rolloff, "rad/s", None, "", None,
              "-3 dB, for reference"),
        Check("pressure_pm_digital_deg", md.pm_deg, "deg", None, "> 60", _req(md.pm_deg, ">", 60),
              "Tustin 1 kHz, ZOH plant"),
        Check("pressure_gm_digital_db", md.gm_db, "dB"),
    ]
    # H_brake of sec 3.3 is this closed loop: (s+157)(s+46.8)(s^2 + 2 0.577 401 s + 401^2)
    hb = _hbrake_modes(rep.closed_poles_no_rolloff)
    for key, val, doc in (("hbrake_pole_real_slow", hb[0], 46.8), ("hbrake_pole_real_fast", hb[1], 157.0),
                          ("hbrake_wn", hb[2], 401.0), ("hbrake_zeta", hb[3], 0.577)):
        rows.append(Check(key, val, "rad/s" if key != "hbrake_zeta" else "", doc, "within 3 %",
                          abs(val / doc - 1) < 0.03, "closed pressure loop (no roll-off) vs printed H_brake"))
    dz = rep.digital
    kd, zz, pp = PRINTED_PRESSURE_CD
    rows.append(Check("tustin_gain", dz.k, "", kd, "4 digits", abs(dz.k / kd - 1) < 5e-5 / 2.7349))
    for i, (zv, pv) in enumerate(zip(sorted(z.real for z in dz.zeros), zz)):
        rows.append(Check(f"tustin_zero_{i}", zv, "", pv, "4 digits", abs(zv - pv) < 6e-5))
    poles = sorted((p.real for p in dz.poles), reverse=True)
    for i, (zv, pv) in enumerate(zip(poles, pp)):
        rows.append(Check(f"tustin_pole_{i}", zv, "", pv, "4 digits", abs(zv - pv) < 6e-5))
    flying = FLYING_HEADING_ROLLOFF_HZ
    for ax in heading_axes(flying):
        rows.append(Check(f"{ax.name}_pm_deg", ax.continuous.pm_deg, "deg", ax.doc_pm_deg, ">= 45",
                          ax.continuous.pm_deg >= 45.0 - 0.05, "continuous C G H"))
        rows.append(Check(f"{ax.name}_wc_rad_s", ax.continuous.wc_rad_s, "rad/s", ax.doc_wc_rad_s))
        rows.append(Check(f"{ax.name}_gm_db", ax.continuous.gm_db, "dB"))
        rows.append(Check(f"{ax.name}_pm_flying_deg", ax.digital.pm_deg, "deg", None, ">= 45",
                          ax.digital.pm_deg >= 45.0 - 0.05,
                          f"as flown: {flying:g} Hz roll-off (fsw HDG_ROLLOFF), Tustin 1 kHz, ZOH, printed "
                          f"plant; cost {ax.continuous.pm_deg - ax.digital.pm_deg:.2f} deg"))
    for ax in heading_axes(flying, plant="bench"):
        rows.append(Check(f"{ax.name}_pm_bench_deg", ax.digital.pm_deg, "deg", None, ">= 45",
                          ax.digital.pm_deg >= 45.0 - 0.05,
                          f"as flown on the bench plant (linearized at 50 m/s), crossover "
                          f"{ax.digital.wc_rad_s:.3g} rad/s"))
    gc, gd, gl = ground_path()
    gf = ground_path_as_flown()
    rows += [
        Check("ground_pm_deg", gc.pm_deg, "deg", 67.7, "> 60", _req(gc.pm_deg, ">", 60),
              "C_y gain 2/17 (printed 172)"),
        Check("ground_wc_rad_s", gc.wc_rad_s, "rad/s", 1.23, "< 3", gc.wc_rad_s < 3.0),
        Check("ground_pm_digital_deg", gd.pm_deg, "deg", None, "> 60", _req(gd.pm_deg, ">", 60),
              "Tustin 100 Hz, ZOH"),
        Check("ground_pm_flying_deg", gf.pm_deg, "deg", None, "> 60", _req(gf.pm_deg, ">", 60),
              "as flown: 100 Hz, ZOH, heading-command lag (fsw GP_CMD_TAU)"),
        Check("ground_pm_gain172_deg", gl.pm_deg, "deg", None, "", None,
              f"literal 172: crossover {gl.wc_rad_s:.3g} rad/s, so the gain must be 2/17"),
    ]
    res = None
    if with_step:
        res = step_responses()
        rows += [
            # tolerances as in tests/tools/test_rollout_analysis.py (reasoning there)
            Check("fig213_err_cont_bar", res.err_cont_pa / 1e5, "bar", None, "< 0.1", res.err_cont_pa < 0.1e5,
                  "nonlinear continuous vs linear, 21 bar step"),
            Check("fig213_err_disc_bar", res.err_disc_pa / 1e5, "bar", 0.4, "< 0.6", res.err_disc_pa < 0.6e5,
                  "nonlinear fixed-point 1 kHz, 12-bit sensor vs linear"),
        ]
    return rows, rep, res
