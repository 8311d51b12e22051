"""Figures of merit of a seed 000 roll-control run, from its truth log.

Definitions (document units):

* ``total_impulse_lbf_s``: the integral of 2 |f| (both nozzles of the firing pair, eq 14).
* ``impulse_min_lbf_s``: eq 23 over this run's own q' history,
  CN_th S y0 |alpha_t| / rm * integral(q' dt): the impulse if the control torque matched the
  aerodynamic torque at every instant.
* ``spun_up``: the roll rate rose more than ``SPIN_MARGIN_RAD_S`` above pd (or, uncontrolled,
  above p0 + that margin); ``roll_reversal``: it went through zero to the other sign.
* ``in_band``: the roll rate stayed within [pa - margin, pd + margin], with the margin
  ``BAND_MARGIN_RAD_S`` for the overshoot that the thrust lag allows.
* ``wrong_way``: a thruster pair fired in the direction of the aerodynamic torque (aiding it),
  the signature of the undesirable limit cycles of eqs 31-32 and 53-55.
"""

from __future__ import annotations

import numpy as np

from tools.rv_roll.analysis import impulse_min

SPIN_MARGIN_RAD_S = 10.0
BAND_MARGIN_RAD_S = 5.0


def metrics(ts: dict[str, np.ndarray], settings: dict) -> dict:
    """Figures of merit of one run (see the module docstring)."""
    t, p, u = ts["t_s"], ts["p_rad_s"], ts["u_cmd"].astype(int)
    pa, pd = settings["control.pa"], settings["control.pd"]
    p0 = settings["vehicle.p0_rad_s"]
    q_int = float(np.trapezoid(ts["q_psf"], t)) if len(t) > 1 else 0.0
    i_min = impulse_min(settings["vehicle.CN_theta_per_rad"], settings["vehicle.S_ft2"],
                        abs(settings["vehicle.y0_ft"]), settings["vehicle.alpha_t_rad"],
                        settings["thruster.rm_ft"], q_int)
    total = float(ts["impulse_lbf_s"][-1])
    aero_sign = np.sign(-settings["vehicle.alpha_t_rad"] * settings["vehicle.y0_ft"])
    onsets = np.flatnonzero((u[1:] != 0) & (u[1:] != u[:-1])) + 1
    wrong = int(np.sum(u[onsets] == aero_sign)) if aero_sign else 0
    controlled = settings["thruster.F0_lbf"] > 0
    top = (pd if controlled else max(p0, pd)) + SPIN_MARGIN_RAD_S
    return {
        "sim_time_s": float(t[-1] + (t[1] - t[0] if len(t) > 1 else 0.0)),
        "total_impulse_lbf_s": round(total, 4),
        "impulse_min_lbf_s": round(i_min, 4),
        "impulse_ratio": round(total / i_min, 4) if i_min > 0 else None,
        "q_integral_lbf_s_ft2": round(q_int, 1),
        "q_peak_psf": round(float(ts["q_psf"].max()), 1),
        "roll_rate_min_rad_s": round(float(p.min()), 4),
        "roll_rate_max_rad_s": round(float(p.max()), 4),
        "roll_rate_final_rad_s": round(float(p[-1]), 4),
        "theta_max_deg": round(float(np.degrees(np.abs(ts["theta_rad"]).max())), 3),
        "valve_switches": int(np.count_nonzero(u[1:] != u[:-1])),
        "valve_on_time_s": round(float(np.count_nonzero(u) * (t[1] - t[0])) if len(t) > 1 else 0.0, 4),
        "wrong_way_firings": wrong,
        "wrong_way": wrong > 0,
        "spun_up": bool(p.max() > top),
        "roll_reversal": bool(np.any(np.sign(p) != np.sign(p0))) if p0 else False,
        "in_band": bool(p.min() >= pa - BAND_MARGIN_RAD_S and p.max() <= pd + BAND_MARGIN_RAD_S),
        "failsafe_ticks": int(np.count_nonzero(ts["mode"] == 2)),
    }


def headline(s: dict) -> list[str]:
    """The lines ``hil run`` prints for a roll-control run."""
    doc = s["document"]
    doc_i = f" (document {doc['impulse_lbf_s']:g})" if "impulse_lbf_s" in doc else ""
    doc_m = f" (document {doc['impulse_min_lbf_s']:g})" if "impulse_min_lbf_s" in doc else ""
    return [f"roll rate {s['roll_rate_min_rad_s']:.2f} .. {s['roll_rate_max_rad_s']:.2f} rad/s, "
            f"{s['valve_switches']} valve switches, spun up: {s['spun_up']}, roll reversal: {s['roll_reversal']}",
            f"total impulse {s['total_impulse_lbf_s']:.1f} lbf s{doc_i}; eq 23 minimum over this q' "
            f"{s['impulse_min_lbf_s']:.1f} lbf s{doc_m}"]
