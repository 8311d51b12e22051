"""Design analysis of the seed 003 dynamic-inversion controller and its aero model.

What the document and the design notes claim, computed: geometry and mass; the neutral point
and Cm_alpha over alpha for the CG at 68 / 69 / 70 % ("neutrally stable at zero angle of attack
[at 69 %] and becomes unstable as the angle of attack increases", section 8); the worst trim
deflections; the determinant and conditioning of the control matrix N = g_a diag(g_a)^-1 over
the envelope; the per-field interpolation error of the tables; and the loop margins of the two
time-scale design at qbar 1000 / 4000 / 11000 psf with 20 and 10 Hz actuators.

Loops (per axis, after the inversion cancels the vehicle; python-control, delays by Pade):

* inner (fast, body rates, (4-9..4-12)): ``L_i = k A(s) e^{-s T_i} / s`` with ``k = kp = kq = kr``,
  A the Table 7-1 servo ``wn^2 / (s^2 + 2 zeta wn s + wn^2)`` and T_i the fast loop's effective
  delay (half the 5 ms hold plus one 5 ms frame);
* outer (slow: phi, alpha, beta, (4-39/4-40)): the second-order desired dynamics
  ``K(s) = wn^2 / (s + 2 zeta wn)`` (3-17) around the inner closed loop and the kinematic
  integrator, ``L_o = K(s) T_i(s) e^{-s T_o} / s``, T_i = L_i / (1 + L_i), T_o half the 10 ms hold;
  wn scheduled on qbar by (7-1), reading A: ``wn = W sqrt(qbar / 1e4)`` clipped to
  ``[W / sqrt(10), W]`` with W = 3 sqrt(10) (3 rad/s below 1000 psf, 9.49 above 10,000).

Units: angles in deg in the outputs (named ``_deg``), per rad for derivatives, psf, rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from plant_sim.mrv.aero import AeroModel, cm_alpha, neutral_point_frac
from plant_sim.mrv.params import ACTUATOR, GEOMETRY, MASS, pitot_cp_max
from plant_sim.mrv.settings import MrvSettings
from plant_sim.mrv.trim import deflections, trim
from tools.mrv import tables


@dataclass(frozen=True)
class LoopDesign:
    """Gains and delays of the two loops [C] (design notes sections 1 and 3)."""

    k_rate: float = 30.0  # kp = kq = kr, rad/s (illegible; notes: 57 deg PM at 20 Hz)
    fast_delay_s: float = 0.0075  # 200 Hz fast loop: half the 5 ms hold + one 5 ms frame
    slow_delay_s: float = 0.005  # 100 Hz slow loop: half the 10 ms hold
    wn_max: float = 3.0 * math.sqrt(10.0)  # (7-1) reading A: 3 sqrt(10) above 10,000 psf
    zeta: float = 1.0  # section 7: "the damping constant is set to one"
    pade_order: int = 6


DESIGN = LoopDesign()
DEG = math.pi / 180.0


def desired_wn(qbar_psf: float, w_max: float = DESIGN.wn_max, q_lo: float = 1000.0,
               q_hi: float = 10_000.0) -> float:
    """Long-period natural frequency of (7-1), reading A: W sqrt(qbar / Q_hi) clipped to
    [W sqrt(Q_lo / Q_hi), W], rad/s (3 below 1000 psf, 3 sqrt(qbar / 1000) between, 9.487
    above 10,000 psf for W = 3 sqrt(10) and the break points Q_lo, Q_hi = 1000, 10,000 psf)."""
    return min(max(w_max * math.sqrt(max(qbar_psf, 0.0) / q_hi), w_max / math.sqrt(q_hi / q_lo)), w_max)


def servo_tf(wn_hz: float, zeta: float) -> control.TransferFunction:
    """Table 7-1 servo, small signal: wn^2 / (s^2 + 2 zeta wn s + wn^2)."""
    wn = 2.0 * math.pi * wn_hz
    return control.tf([wn * wn], [1.0, 2.0 * zeta * wn, wn * wn])


def _delay(t_s: float, order: int) -> control.TransferFunction:
    num, den = control.pade(t_s, order)
    return control.tf(num, den)


def inner_loop(actuator_hz: float, zeta: float = ACTUATOR.zeta,
               design: LoopDesign = DESIGN) -> control.TransferFunction:
    """Open inner (body-rate) loop L_i = k A(s) e^{-s T} / s."""
    s = control.tf("s")
    return design.k_rate * servo_tf(actuator_hz, zeta) * _delay(design.fast_delay_s, design.pade_order) / s


def outer_loop(wn: float, actuator_hz: float | None, zeta: float = ACTUATOR.zeta,
               design: LoopDesign = DESIGN) -> control.TransferFunction:
    """Open outer loop K(s) T_i(s) e^{-s T_o} / s; ``actuator_hz=None``: ideal inner loop
    (T_i = 1, no delay), the design's own L = wn^2 / (s (s + 2 zeta wn))."""
    s = control.tf("s")
    k = wn * wn / (s + 2.0 * design.zeta * wn)
    if actuator_hz is None:
        return k / s
    li = inner_loop(actuator_hz, zeta, design)
    ti = control.feedback(li, 1)
    return control.minreal(k * ti * _delay(design.slow_delay_s, design.pade_order) / s, verbose=False)


def phase_margin_deg(loop: control.TransferFunction) -> float:
    """Phase margin (deg) of an open loop, python-control's stability_margins."""
    _, pm, _, _, _, _ = control.stability_margins(loop)
    return float(pm)


def geometry_and_mass() -> dict:
    """Reference geometry, mass properties and the zero-alpha aero figures of the model."""
    g, m = GEOMETRY, MASS
    model = AeroModel(m.cg_frac_nominal, damping=True)
    h = 1e-6
    cn_alpha = -(model.static(h, 0.0)[2] - model.static(-h, 0.0)[2]) / (2 * h)
    return {
        "cone_length_ft": g.cone_length_ft, "cone_half_angle_deg": math.degrees(g.cone_half_angle_rad),
        "base_radius_ft": g.base_radius_ft, "s_ref_ft2": g.s_ref_ft2, "l_ref_ft": g.l_ref_ft,
        "strake_area_ft2": g.strake_area_ft2, "elevon_area_ft2": g.elevon_area_ft2,
        "elevon_centroid_ft": list(g.elevon_centroid), "cone_cp_station_ft": g.cone_cp_station_ft,
        "cg_station_ft": {f"{c:.2f}": c * g.length_ft for c in (0.68, 0.69, 0.70)},
        "mass_slug": m.mass_slug, "weight_lbm": m.mass_slug * 32.174049,
        "inertia_slug_ft2": [m.ixx_slug_ft2, m.iyy_slug_ft2, m.izz_slug_ft2],
        "cp_max": pitot_cp_max(8.0), "cn_alpha_per_rad": cn_alpha,
        "cm_q_cone": model.cone_cm_q, "cm_q_plates": model.plate_cm_q,
    }


def neutral_points(cg_frac: float = 0.69, alphas_deg=(0, 2.5, 5, 8, 10, 12, 15, 17.5, 20, 22.5),
                   phis_deg=(0.0, 22.5, 45.0)) -> list[dict]:
    """Neutral point / length over alpha_t at the given aero roll angles."""
    model = AeroModel(cg_frac)
    return [{"alpha_deg": a, "phia_deg": p, "value": neutral_point_frac(model, a * DEG, p * DEG)}
            for p in phis_deg for a in alphas_deg]


def cm_alpha_curves(cgs=(0.68, 0.69, 0.70), alphas_deg=tuple(range(0, 23)),
                    phi_a_deg: float = 0.0) -> dict[str, list[float]]:
    """Wind-plane Cm_alpha (per rad) over alpha_t for each CG (key: CG as '0.69')."""
    return {f"{c:.2f}": [cm_alpha(AeroModel(c), a * DEG, phi_a_deg * DEG) for a in alphas_deg]
            for c in cgs}


def trim_worst(cgs=(0.68, 0.69, 0.70), max_alpha_deg: float = 15.0) -> dict[str, float]:
    """Largest trim |d_i| (deg, over the four elevons) for alpha_t <= max_alpha_deg, on the
    table grid's rows and a quarter turn of aero roll at 2.8125 deg (the rest by symmetry)."""
    out = {}
    alphas = [a for a in tables.alpha_t_nodes_rad() if a <= max_alpha_deg * DEG + 1e-12]
    alphas.append(max_alpha_deg * DEG)
    for c in cgs:
        model = AeroModel(c)
        worst = 0.0
        for a in alphas:
            for p in np.arange(0.0, 90.01, 2.8125):
                worst = max(worst, max(abs(d) for d in deflections(*trim(model, a, p * DEG))))
        out[f"{c:.2f}"] = math.degrees(worst)
    return out


def conditioning(ts: tables.TableSet, max_alpha_deg: float = 16.0) -> dict:
    """det N, max |N - I| and the 2-norm condition number of g_a over the table nodes with
    alpha_t <= max_alpha_deg (float values before quantisation)."""
    dets, offs, conds = [], [], []
    for i, a in enumerate(tables.alpha_t_nodes_rad()):
        if a > max_alpha_deg * DEG + 1e-12:
            continue
        for j in range(tables.N_PHI_A):
            f = {k: ts.values[k][i, j] for k in tables.FIELDS}
            n = tables.n_matrix(f)
            dets.append(float(np.linalg.det(n)))
            offs.append(float(np.max(np.abs(n - np.eye(3)))))
            conds.append(float(np.linalg.cond(np.array(tables.control_matrix(f)))))
    return {"det_N_min": min(dets), "det_N_max": max(dets), "max_abs_N_minus_I": max(offs),
            "cond_g_max": max(conds)}


def margins(qbars_psf=(1000.0, 4000.0, 11000.0), actuators_hz=(20.0, 10.0),
            zeta: float = ACTUATOR.zeta, design: LoopDesign = DESIGN) -> list[dict]:
    """Inner and outer phase margins (deg) at each qbar and actuator bandwidth."""
    rows = []
    for hz in actuators_hz:
        pm_i = phase_margin_deg(inner_loop(hz, zeta, design))
        for q in qbars_psf:
            wn = desired_wn(q, design.wn_max)
            rows.append({"qbar_psf": q, "actuator_hz": hz, "wn_rad_s": wn, "inner_pm_deg": pm_i,
                         "outer_pm_deg": phase_margin_deg(outer_loop(wn, hz, zeta, design))})
    return rows


def analyze(settings: MrvSettings | None = None) -> dict:
    """Everything above as one JSON-able dict. The controller's tables are at 69 %; the
    settings add their CG and actuator to the document's cases (68 / 69 / 70 %, 20 / 10 Hz)."""
    s = settings or MrvSettings.from_overrides()
    cgs = tuple(sorted({0.68, 0.69, 0.70, round(s.vehicle_cg_frac, 4)}))
    hz = tuple(sorted({20.0, 10.0, s.actuator_wn_hz}, reverse=True))
    ts = tables.build(MASS.cg_frac_nominal)
    cond = conditioning(ts)
    errs = tables.interpolation_errors(ts, max_alpha_t_deg=16.0)
    return {
        "settings": s.as_dict(),
        "geometry": geometry_and_mass(),
        "neutral_point_frac": neutral_points(MASS.cg_frac_nominal),
        "cm_alpha_alpha_deg": list(range(0, 23)),
        "cm_alpha_per_rad": cm_alpha_curves(cgs),
        "trim_max_abs_deg": trim_worst(cgs),
        "det_N_min": cond["det_N_min"], "det_N_max": cond["det_N_max"],
        "max_abs_N_minus_I": cond["max_abs_N_minus_I"], "cond_g_max": cond["cond_g_max"],
        "interp_error_max": {f: e.max_abs for f, e in errs.items()},
        "interp_error_max_lsb": {f: e.max_lsb for f, e in errs.items()},
        "margins": margins(actuators_hz=hz, zeta=s.actuator_zeta),
        "outer_pm_ideal_deg": phase_margin_deg(outer_loop(1.0, None)),
    }
