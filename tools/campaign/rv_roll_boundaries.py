"""Seed 000's analytic stability boundaries, evaluated over a campaign map (``boundaries = "rv_roll"``).

At each point of a fine mesh over the map's two axes the point's settings are formed as the
campaign forms a row's (fixed, swept, derived; the scenario's defaults for the rest), and
four predicates of :mod:`tools.rv_roll.analysis` are evaluated; the map draws where each
changes value (a 0.5 contour of the boolean field):

* eq 28: ``A > L_u`` (``L_u = 2 rm F0``), the control torque cannot hold the roll rate: spin-up
  (``alpha_t < 0``) or reversal (``alpha_t > 0``);
* eq 32: ``(L_u - A) T_sd / Ix >= pc - pa``, dead-time instability without lag;
* eq 54: ``Ix (pc - pa) < sqrt(eps) - A tau [1 + ln(sqrt(eps) / (A tau))]`` (physics form, eq 55
  eps), the undesirable limit cycle with lag and no dead time;
* eq 61: ``Ix (pc - pa) - 2 rm F0 T_D < 2 rm F0 tau - A tau [1 + ln(2 rm F0 / A)]``, the same with
  dead time.

``A = |CN_theta S q' y0 alpha_t|`` (eq 12) at the constant ``env.q_psf``; the dead time of eqs 32
and 61 is the bench's total, ``control.switch_dead_time_s + thruster.dead_time_s + sensor.delay_s``.
"""

from __future__ import annotations

import numpy as np

from tools.rv_roll import analysis as an

LABELS = {"eq28": "eq 28: A = L_u (spin-up / reversal beyond)",
          "eq32": "eq 32: dead-time instability",
          "eq54": "eq 54: undesirable cycle (lag)",
          "eq61": "eq 61: undesirable cycle (lag + dead time)"}


def predicates(s: dict) -> dict[str, bool]:
    """The four boundary predicates at full settings ``s`` (see the module docstring)."""
    ix, pa, pc, pd = s["vehicle.Ix_slugft2"], s["control.pa"], s["control.pc"], s["control.pd"]
    tau, rm, f0 = s["thruster.tau_s"], s["thruster.rm_ft"], s["thruster.F0_lbf"]
    td = s["control.switch_dead_time_s"] + s["thruster.dead_time_s"] + s["sensor.delay_s"]
    a = an.aero_roll_torque(an.normal_force_slope(s["vehicle.CN_theta_per_rad"], s["vehicle.S_ft2"], s["env.q_psf"]),
                            s["vehicle.y0_ft"], s["vehicle.alpha_t_rad"])
    l0 = 2.0 * rm * f0
    out = {"eq28": a > l0, "eq32": td > 0 and an.dead_time_unstable(l0, a, td, ix, pa, pc)}
    if a > 0 and l0 > 0:
        eps = an.lag_epsilon(tau, l0, ix, pc, pd)
        out["eq54"] = an.undesirable_limit_cycle(an.limit_cycle_lhs(ix, pa, pc), an.limit_cycle_rhs(eps, a, tau))
        out["eq61"] = an.undesirable_limit_cycle(an.dead_time_limit_cycle_lhs(ix, pa, pc, l0, td),
                                                 an.dead_time_limit_cycle_rhs(l0, a, tau))
    else:
        out["eq54"] = out["eq61"] = False
    return out


def fields(base: dict, settings_at, xs: np.ndarray, ys: np.ndarray) -> dict[str, np.ndarray]:
    """Boolean fields (name -> array of shape (len(ys), len(xs))) of the predicates over the
    mesh, ``settings_at(x, y)`` giving the settings a point changes over ``base``."""
    out = {k: np.zeros((len(ys), len(xs))) for k in LABELS}
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            for k, v in predicates({**base, **settings_at(x, y)}).items():
                out[k][j, i] = float(v)
    return out
