"""Figures of merit of a seed 000 roll-control run, from its truth log.

Definitions (document units):

* ``total_impulse_lbf_s``: the integral of 2 |f| (both nozzles of the firing pair, eq 14).
* ``impulse_min_lbf_s``: eq 23 over this run's own q' history,
  CN_th S y0 |alpha_t| / rm * integral(q' dt): the impulse if the control torque matched the
  aerodynamic torque at every instant.
* ``spun_up``: the roll rate rose more than ``SPIN_MARGIN_RAD_S`` above pd (or, uncontrolled,
  above p0 + that margin); ``roll_reversal``: it went through zero to the other sign.
* ``in_band``: the roll rate stayed within [``band_low_bound_rad_s``, ``band_high_bound_rad_s``]:
  the opposing pair's switch-on level (pd for spin-up, pa for roll reversal) plus the rise
  past it, and its switch-off level (pc, pb) less the fall past it, the initial rate p0
  included (a run starting outside the band may begin there). The excursions are the
  analytic ones of :mod:`tools.rv_roll.sim` and :mod:`tools.rv_roll.analysis` for this
  run's own parameters, with the aerodynamic torque A (eq 12) of this run's q' while a
  thruster is commanded on:

  - rise = ``lag_rise`` (thrust lag, at the largest A) + eq 29 (A T_D / Ix, T_D the switching
    plus the valve dead time, plus the gyro delay) + one tick's travel (A + lock-in) dt / Ix;
  - fall = eq 53 ``overshoot_momentum(L_u, A, tau) / Ix`` (at the smallest A: the fall shrinks
    as A grows) + eq 30 (L_u - A) T_D / Ix + one tick's travel (L_u + lock-in) dt / Ix;
  - both + lsb/2 (gyro rounding) + 2r, r the lock-in ripple bound
    (``sim.lockin_ripple_bound``) at this run's peak q', where the lock-in torque (it scales
    with q') is largest, over the range of p these bounds allow (the band, its excursions and
    2r, solved by a few passes); the band and its excursions lie below the roll resonances there.
    At low q' the roll rate can cross p = psi' (the resonance of Figures 7-11), where no
    finite ripple bound exists: the bound is not a proof there, only a check of the cycles.
  False for uncontrolled runs (F0 = 0) and where no finite bound exists (L_u <= A).
* ``lockin_momentum_share``: the roll rate change the steady torques do not explain, as a share
  of eq 12's: ``(Ix (p_end - p0) - integral(A_s + 2 rm f) dt) / integral(|A_s| dt)``, the
  lock-in term ``c N_th y0 theta sin(phi)`` of eq 6 integrated (0 with
  ``vehicle.pitch_coupling`` 0; the property tests require it below 5 %).
* ``theta_growth``: the largest |theta| over |alpha_t|: how far the angle of attack grew from
  the trim angle (Figures 7-11: wherever p meets the coning rate psi').
* ``wrong_way``: a thruster pair fired in the direction of the aerodynamic torque (aiding it),
  the signature of the undesirable limit cycles of eqs 31-32 and 53-55.
"""

from __future__ import annotations

import math

import numpy as np

from fsw.apps.rv_roll.switching import RATE_Q
from plant_sim.rv_roll.io import plant_params
from tools.rv_roll.analysis import dead_time_drop, dead_time_rise, impulse_min, overshoot_momentum
from tools.rv_roll.sim import lag_rise, lockin_ripple_bound, lockin_torque_bound

SPIN_MARGIN_RAD_S = 10.0
#: passes of the lock-in ripple bound over the range it widens (converged to 1e-3 rad/s)
RIPPLE_PASSES = 4


def band_bounds(ts: dict[str, np.ndarray], settings: dict) -> tuple[float, float] | None:
    """(lowest, highest) roll rate [rad/s] the analytic excursions allow (module docstring,
    ``in_band``); None for an uncontrolled run, one that never fires, or one whose bound is
    infinite (L_u <= A: no bound holds p, the vehicle spins up)."""
    dt = float(ts["t_s"][1] - ts["t_s"][0])
    prm = plant_params(settings, dt)
    if prm.F0_lbf <= 0:
        return None
    n_y0 = prm.CN_theta_per_rad * prm.S_ft2 * prm.y0_ft
    firing = ts["u_cmd"] != 0
    if not firing.any() or prm.alpha_t_rad * prm.y0_ft == 0:
        return None
    a_fire = np.abs(n_y0 * prm.alpha_t_rad) * ts["q_psf"][firing]
    a_hi, a_lo = float(a_fire.max()), float(a_fire.min())
    l0, ix, tau = 2.0 * prm.rm_ft * prm.F0_lbf, prm.Ix_slugft2, prm.tau_s
    td = (settings["control.switch_dead_time_s"] + settings["thruster.dead_time_s"]
          + settings["sensor.delay_s"])
    pa, pb, pc, pd = (settings[f"control.{k}"] for k in ("pa", "pb", "pc", "pd"))
    q_pk = float(ts["q_psf"].max())
    rise0 = lag_rise(l0, a_hi, tau, ix) + dead_time_rise(a_hi, td, ix) + RATE_Q.lsb / 2.0
    fall0 = ((overshoot_momentum(l0, a_lo, tau) / ix if tau > 0 else 0.0)
             + dead_time_drop(l0, a_lo, td, ix) + RATE_Q.lsb / 2.0)
    spin_up = prm.alpha_t_rad * prm.y0_ft < 0   # on at pd, off at pc; else on at pa, off at pb
    p0 = prm.p0_rad_s

    def limits(rise: float, fall: float) -> tuple[float, float]:
        if spin_up:
            return min(p0, pc - fall), max(p0, pd + rise)
        return min(p0, pa - rise), max(p0, pb + fall)

    r = lock = 0.0
    for _ in range(RIPPLE_PASSES):    # the ripple over the range p visits, ripple included
        lo, hi = limits(rise0 + 2.0 * r, fall0 + 2.0 * r)
        if not (prm.pitch_coupling and math.isfinite(lo) and math.isfinite(hi)):
            break
        lock = lockin_torque_bound(prm, q_pk, max(abs(lo), abs(hi)))
        r = lockin_ripple_bound(prm, q_pk, lo, hi)
    rise = rise0 + (a_hi + lock) * dt / ix + 2.0 * r
    fall = fall0 + (l0 + lock) * dt / ix + 2.0 * r
    if not (math.isfinite(rise) and math.isfinite(fall)):
        return None                            # L_u <= A (spin-up) or the ripple at resonance
    return limits(rise, fall)


def metrics(ts: dict[str, np.ndarray], settings: dict, fsw_stats: dict | None = None) -> dict:
    """Figures of merit of one run (see the module docstring); ``fsw_stats`` (the content of
    ``fsw_stats.json``) is not used by this app."""
    t, p, u = ts["t_s"], ts["p_rad_s"], ts["u_cmd"].astype(int)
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
    pd = settings["control.pd"]
    top = (pd if controlled else max(p0, pd)) + SPIN_MARGIN_RAD_S
    bounds = band_bounds(ts, settings) if len(t) > 1 else None
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    steady = float(np.sum(ts["aero_torque_lbft"] + 2.0 * settings["thruster.rm_ft"] * ts["thrust_lbf"]) * dt)
    a_abs = float(np.sum(np.abs(ts["aero_torque_lbft"])) * dt)
    p_end = float(p[-1])
    share = (settings["vehicle.Ix_slugft2"] * (p_end - p0) - steady) / a_abs if a_abs > 0 else None
    alpha = abs(settings["vehicle.alpha_t_rad"])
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
        "in_band": bool(bounds is not None and bounds[0] <= p.min() and p.max() <= bounds[1]),
        "band_low_bound_rad_s": round(bounds[0], 4) if bounds else None,
        "band_high_bound_rad_s": round(bounds[1], 4) if bounds else None,
        "lockin_momentum_share": round(share, 5) if share is not None else None,
        "theta_growth": round(float(np.abs(ts["theta_rad"]).max()) / alpha, 3) if alpha > 0 else None,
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
