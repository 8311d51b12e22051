"""Figures of merit of a seed 003 run (entry or level-flight manoeuvres), from its truth log
(``timeseries.csv`` of :mod:`plant_sim.mrv.io`, every 10 ms) and the fsw counters.

Definitions (ft, s, deg, psf):

* ``diverged``: the run ended early on the plant's loss-of-control limits (``run.h_floor_ft``,
  ``run.alpha_t_max_deg``) or exceeded them (the Figure 7-16 "not as robust" case);
  ``completed`` is the bench's (both processes ran to the plant's end without failure).
* ``h_min_ft``: lowest altitude after the outer loop came on (first sample at or below
  ``MODE_OUTER_H`` = 125 kft; the whole run for a level start); ``t_level_s``: the time from
  which |h - h_cmd| stays below 600 ft up to the first manoeuvre (None if never);
  ``alt_err_max_ft``: largest |h - h_cmd| after ``t_level_s`` outside the sideslip steps (the
  notes' "after levelling, outside sideslip steps"). In an entry that figure is the band edge
  itself (the first sample from which the error stays under 600 ft is 599.x ft away): what it
  can catch is a later excursion past 600 ft; ``alt_err_manoeuvre_max_ft``, the same from the
  first manoeuvre step on (None without steps), is what the manoeuvres cost;
  ``alt_err_final_ft``: at the end.
* ``qbar_max_psf``, ``alpha_max_deg`` (|alpha| after the outer loop is on),
  ``alpha_t_max_deg``.
* ``roll_steps`` / ``beta_steps``: per commanded step of the manoeuvre sequence (times from
  ``manoeuvre.*``), each over the window to the next manoeuvre step (the last roll step of
  kind 3 to the first sideslip; the last sideslip to its release; the last step of a kind 1
  run to the end of the run): ``t_s``, ``to_deg``, ``window_s`` (that window's length),
  ``t90_s`` (time to 90 % of the step; None if not reached in the window), ``t90_model_s``
  (the model's, :func:`tools.mrv.sim.model_t90_s` at the mean over the step of the wn the
  fsw recorded: 3.8897 / wn for the second order with zeta = 1, ln(10) 2 zeta / wn for
  ``control.outer_order`` = 1), ``overshoot_deg`` (past the command) and the other axis'
  excursion.
* Tracking, each against the ideal model (the desired dynamics of ``control.outer_order``:
  second order, or the first order of Figure 7-15) driven by the command and wn the fsw
  recorded at each guidance tick (``fsw_stats.json`` ``app.command_log`` of
  :mod:`fsw.apps.mrv.recorder`; the truth log has only plant state), held between samples,
  zeta ``control.zeta``, from the measured angle at the window's start; None without that
  record (a fsw that did not report) or without the window:
  ``alpha_track_rms_deg`` / ``alpha_track_max_deg``: rms / max |alpha - model| over the
  GUIDE window (from the first truth-log sample in GUIDE to the end);
  ``phi_track_max_deg``: max |phi - model| from the first roll step (the slow roll: from the
  GUIDE start) to the end, phi and phi_c unwrapped; ``beta_track_rms_deg``: rms |beta - model|
  over the commanded sideslip window (the +10 and -15 deg commands, until released).
  The steps' ``t90_model_s`` take the recorded wn too (the schedule of the truth qbar without
  a record).
* flat per-kind figures for the criteria: ``roll_t90_ratio_min`` / ``_max`` (t90 over the
  model's; a step that did not reach 90 % in a window longer than 1.3 x its model t90, the
  notes' band top, counts with its lower bound ``window_s / t90_model_s`` > 1.3, so the
  ``_max`` criterion fails; one whose window is shorter is unknown: left out of both and
  counted in ``roll_t90_unknown_count``, and with no step known both figures are None, which
  fails any criterion on them), ``roll_overshoot_max_deg``, ``roll_cross_max_deg`` (beta
  excursion in the roll steps), and the same ``beta_*`` for the sideslip steps (``beta_cross_max_deg``: phi);
  None without steps.
* ``elevon_max_abs_deg``: largest |deflection|; ``elevon_sat_fraction``: fraction of samples
  with the fsw's SAT flag or a servo at the plant's position limit (``actuator.limit_deg``);
  ``elevon_sat_longest_s``: longest such episode.
* ``inv_refusals`` (N and B inversions refused by the conditioning guard, per matrix) and
  their sum ``inv_refusal_count``, ``table_clamp_count`` (total alpha beyond the tables),
  ``inv_det_min`` / ``inv_det_max`` (the smallest / largest det of N = g_a D^-1 the fast
  loop inverted, notes: [1.000, 1.008] over the envelope; the minimum is 1 at aero roll 0,
  which every flight passes, the maximum tells how far into the off-diagonal coupling of
  aero roll 45 deg the flight went) from ``fsw_stats.json``; ``sensor_clamp_count``: sensor samples the plant clamped at their DBC
  full scale (a rate past +-8 rad/s: :mod:`plant_sim.mrv.io`), to the last truth-log row.
"""

from __future__ import annotations

import math

import numpy as np

from fsw.apps.mrv.modes import GUIDE
from fsw.apps.mrv.sequence import BOTH, ROLL_STEPS_DEG, ROLLS, SIDESLIP_STEPS_DEG, SIDESLIPS, SLOW_ROLL
from tools.mrv.analysis import desired_wn
from tools.mrv.sim import T90_MODEL, ideal_model, model_t90_s  # noqa: F401 (T90_MODEL: tests)

LEVEL_BAND_FT = 600.0    #: notes section 4: altitude error <= 600 ft after levelling
SAT_TOL_DEG = math.degrees(2.0**-16)   #: ELEVON_A/B LSB (interfaces/can/mrv.dbc), deg
T90_RATIO_TOP = 1.3      #: notes section 4: "t90 within 0.8-1.3 x model"


def _longest(flag: np.ndarray, dt: float) -> float:
    best = run = 0
    for f in flag:
        run = run + 1 if f else 0
        best = max(best, run)
    return best * dt


def _steps(settings: dict) -> tuple[list, list]:
    """(roll steps, sideslip steps) as (t_s, to_deg) from the manoeuvre settings."""
    kind = int(settings.get("manoeuvre.kind", 0))
    t0, dt = settings.get("manoeuvre.t0_s", 0.0), settings.get("manoeuvre.dt_s", 1.0)
    rolls = [(t0 + i * dt, v) for i, v in enumerate(ROLL_STEPS_DEG)] if kind in (ROLLS, BOTH) else []
    ts0 = t0 + (3 * dt if kind == BOTH else 0.0)
    slips = [(ts0 + i * dt, v) for i, v in enumerate(SIDESLIP_STEPS_DEG)] if kind in (SIDESLIPS, BOTH) else []
    return rolls, slips


def _wn(qbar: np.ndarray, settings: dict) -> np.ndarray:
    if int(settings.get("control.wn_mode", 0)) == 1:
        return np.full_like(qbar, settings.get("control.wn_const", 3.0))
    w, lo, hi = (settings.get(k, d) for k, d in (("control.wn_max", 3.0 * math.sqrt(10.0)),
                                                 ("control.wn_qbar_lo_psf", 1000.0),
                                                 ("control.wn_qbar_hi_psf", 10_000.0)))
    return np.array([desired_wn(q, w, lo, hi) for q in qbar])


def _step_metrics(t, x, other, steps, wn, end_t, zeta=1.0, order=2) -> list[dict]:
    out = []
    ends = [s[0] for s in steps[1:]] + [end_t]
    for (ts, to), te in zip(steps, ends):
        k = (t >= ts - 1e-9) & (t <= te + 1e-9)
        if not k.any():
            continue
        xs = x[k]
        start = xs[0]
        span = to - start
        if abs(span) < 1e-6:
            continue
        frac = (xs - start) / span
        reach = np.flatnonzero(frac >= 0.9)
        w = float(np.mean(wn[k]))
        out.append({"t_s": float(ts), "to_deg": float(to), "window_s": round(float(te - ts), 4),
                    "t90_s": round(float(t[k][reach[0]] - ts), 4) if reach.size else None,
                    "t90_model_s": round(model_t90_s(w, zeta, order), 4),
                    "overshoot_deg": round(float(max(0.0, np.max((xs - to) * math.copysign(1.0, span)))), 4),
                    "cross_excursion_deg": round(float(np.max(np.abs(other[k] - other[k][0]))), 4)})
    return out


def _recorded(t, log, key) -> np.ndarray:
    """The fsw's recorded ``key`` (``command_log``) at the times ``t``, held between its
    samples (sample ``i`` is of time ``i * period_s``)."""
    i = np.minimum((t / log["period_s"] + 1e-9).astype(int), len(log[key]) - 1)
    return np.asarray(log[key], float)[i]


def command_model(t, x, k, log, key, zeta, unwrap=False, order=2):
    """(measured x, recorded command ``key``, ideal model) in deg over the samples ``k``: the
    model (:func:`tools.mrv.sim.ideal_model` of ``order``, ``control.outer_order``) driven by
    the fsw's recorded command and wn, from the measured x at the window's start; None without
    the record or with fewer than two samples.
    ``unwrap``: angles that may wrap at +-180 deg (roll), command and measurement unwrapped
    alike."""
    if not log or not log.get(key) or k.size < 2:
        return None
    xs, cmd = x[k], _recorded(t[k], log, key)
    if unwrap:
        xs = np.degrees(np.unwrap(np.radians(xs)))
        cmd = np.degrees(np.unwrap(np.radians(cmd)))
        cmd += 360.0 * np.round((xs[0] - cmd[0]) / 360.0)
    model = ideal_model(t[k], cmd[:, None], _recorded(t[k], log, "wn_rad_s"), np.array([xs[0]]),
                        zeta, order)[:, 0]
    return xs, cmd, model


def _model_error(t, x, k, log, key, zeta, unwrap=False, order=2) -> np.ndarray | None:
    """|x - ideal model| (deg) over the samples ``k`` (:func:`command_model`)."""
    got = command_model(t, x, k, log, key, zeta, unwrap, order)
    return None if got is None else np.abs(got[0] - got[2])


def _rms(e) -> float | None:
    return None if e is None else round(float(np.sqrt(np.mean(e * e))), 4)


def _max(e) -> float | None:
    return None if e is None else round(float(np.max(e)), 4)


def _alpha_track(t, alpha, mode, log, zeta, order=2) -> tuple[float | None, float | None]:
    """(rms, max) of |alpha - ideal model| in GUIDE (module docstring), deg."""
    guide = np.flatnonzero(mode == GUIDE)
    if guide.size < 2:
        return None, None
    e = _model_error(t, alpha, np.arange(guide[0], len(t)), log, "alpha_c_deg", zeta, order=order)
    return _rms(e), _max(e)


def _window(t, t0, t1) -> np.ndarray:
    return np.flatnonzero((t >= t0 - 1e-9) & (t <= t1 + 1e-9))


def _t90_ratio(st: dict) -> float | None:
    """t90 over the model's; for a step short of 90 % the lower bound window / model t90 when
    that is past ``T90_RATIO_TOP`` (the step fails the band whatever its true t90), else None
    (unknown: the window ended before the step was late)."""
    if st["t90_s"] is not None:
        return st["t90_s"] / st["t90_model_s"]
    bound = st["window_s"] / st["t90_model_s"]
    return bound if bound > T90_RATIO_TOP else None


def _flat(prefix: str, steps: list[dict]) -> dict:
    got = [_t90_ratio(st) for st in steps]
    ratios = [r for r in got if r is not None]
    return {f"{prefix}_t90_ratio_min": round(min(ratios), 4) if ratios else None,
            f"{prefix}_t90_ratio_max": round(max(ratios), 4) if ratios else None,
            f"{prefix}_t90_unknown_count": len(got) - len(ratios),
            f"{prefix}_overshoot_max_deg": max((st["overshoot_deg"] for st in steps), default=None),
            f"{prefix}_cross_max_deg": max((st["cross_excursion_deg"] for st in steps), default=None)}


def metrics(ts: dict[str, np.ndarray], settings: dict, fsw_stats: dict | None = None) -> dict:
    """Figures of merit of one run (module docstring)."""
    t, h = ts["t_s"], ts["h_ft"]
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.01
    h_cmd = settings.get("guidance.h_cmd_ft", 80_000.0)
    duration = settings.get("run.duration_s", t[-1])
    diverged = bool(t[-1] + dt < duration - 1e-6) or bool(
        np.max(ts["alpha_t_deg"]) > settings.get("run.alpha_t_max_deg", 40.0))
    outer = np.flatnonzero(h <= 125_000.0)
    k0 = int(outer[0]) if outer.size else len(t) - 1
    after = np.arange(len(t)) >= k0
    rolls, slips = _steps(settings)
    first_man = min([s[0] for s in rolls + slips], default=float(t[-1]) + dt)
    err = np.abs(h - h_cmd)
    pre = after & (t < first_man)
    off = np.flatnonzero(pre & (err >= LEVEL_BAND_FT))
    if not pre.any():
        t_level = None
    elif off.size == 0:
        t_level = float(t[pre][0])
    else:
        nxt = off[-1] + 1
        t_level = float(t[nxt]) if nxt < len(t) and t[nxt] < first_man else None
    in_slip = np.zeros(len(t), bool)
    if slips:
        in_slip = (t >= slips[0][0]) & (t < slips[-1][0] + settings.get("manoeuvre.dt_s", 1.0))
    levelled = (t >= t_level) & ~in_slip if t_level is not None else np.zeros(len(t), bool)
    man = levelled & (t >= first_man - 1e-9)
    app = (fsw_stats or {}).get("app") or {}
    log = app.get("command_log")
    zeta = settings.get("control.zeta", 1.0)
    order = int(settings.get("control.outer_order", 2))
    wn = _recorded(t, log, "wn_rad_s") if log and log.get("wn_rad_s") else _wn(ts["qbar_psf"], settings)
    phi, beta, alpha = ts["phi_deg"], ts["beta_deg"], ts["alpha_deg"]
    guide = np.flatnonzero(ts["fsw_mode"] == GUIDE)
    phi_t0 = rolls[0][0] if rolls else (
        float(t[guide[0]]) if int(settings.get("manoeuvre.kind", 0)) == SLOW_ROLL and guide.size else None)
    phi_track = None if phi_t0 is None else _max(
        _model_error(t, phi, _window(t, phi_t0, float(t[-1])), log, "phi_c_deg", zeta, unwrap=True,
                     order=order))
    slip_end = slips[-1][0] + settings.get("manoeuvre.dt_s", 1.0) if slips else 0.0
    beta_track = _rms(_model_error(t, beta, _window(t, slips[0][0], slip_end), log, "beta_c_deg",
                                   zeta, order=order)) if slips else None
    elev = np.column_stack([ts[c] for c in ("d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg")])
    # saturated: the fsw clipped a command (its SAT flag) or a servo sits at the plant's
    # position limit, within one command LSB (the fsw's clip at CTRL_LIM reaches the servo
    # rounded to the ELEVON_A/B wire's 2^-16 rad)
    lim = settings.get("actuator.limit_deg", 20.0)
    sat = (ts["fsw_sat"] > 0.5) | (np.abs(elev) >= lim - SAT_TOL_DEG).any(axis=1)
    a_rms, a_max = _alpha_track(t, alpha, ts["fsw_mode"], log, zeta, order)
    # each step ends where the next manoeuvre step begins: the last roll step of kind 3 at
    # the first sideslip, not at the end of the run
    roll_steps = _step_metrics(t, phi, beta, rolls, wn, slips[0][0] if slips else float(t[-1]),
                               zeta, order)
    beta_steps = _step_metrics(t, beta, phi, slips, wn, slip_end if slips else float(t[-1]),
                               zeta, order)
    return {
        **_flat("roll", roll_steps), **_flat("beta", beta_steps),
        "diverged": diverged,
        "sim_time_s": float(t[-1] + dt),
        "t_outer_on_s": float(t[k0]) if outer.size else None,
        "h_min_ft": round(float(np.min(h[after])), 1),
        "t_level_s": t_level,
        "alt_err_max_ft": round(float(np.max(err[levelled])), 1) if levelled.any() else None,
        "alt_err_manoeuvre_max_ft": (round(float(np.max(err[man])), 1) if man.any() else None),
        "alt_err_final_ft": round(float(err[-1]), 1),
        "qbar_max_psf": round(float(np.max(ts["qbar_psf"])), 1),
        "alpha_max_deg": round(float(np.max(np.abs(alpha[after]))), 4),
        "alpha_t_max_deg": round(float(np.max(ts["alpha_t_deg"][after])), 4),
        "alpha_track_rms_deg": a_rms,
        "alpha_track_max_deg": a_max,
        "beta_track_rms_deg": beta_track,
        "phi_track_max_deg": phi_track,
        "roll_steps": roll_steps,
        "beta_steps": beta_steps,
        "elevon_max_abs_deg": round(float(np.max(np.abs(elev))), 4),
        "elevon_sat_fraction": round(float(np.mean(sat)), 5),
        "elevon_sat_longest_s": round(_longest(sat, dt), 3),
        "inv_det_min": app.get("inv_det_min"),
        "inv_det_max": app.get("inv_det_max"),
        "inv_refusals": app.get("inv_refusals"),
        "inv_refusal_count": (None if not app.get("inv_refusals")
                              else int(sum(app["inv_refusals"].values()))),
        "table_clamp_count": app.get("table_clamp_count"),
        "sensor_clamp_count": int(ts["sensor_clamps"][-1]) if "sensor_clamps" in ts else None,
        "fsw_failsafe_samples": int(np.count_nonzero(ts["fsw_mode"] == 3)),
        "final_mode": int(ts["fsw_mode"][-1]),
    }


def headline(s: dict) -> list[str]:
    """The lines ``hil run`` prints for an mrv run."""
    state = "DIVERGED (loss of control)" if s["diverged"] else "flown"
    lines = [f"{state}: h_min {s['h_min_ft']:.0f} ft, qbar_max {s['qbar_max_psf']:.0f} psf, "
             f"|alpha| max {s['alpha_max_deg']:.2f} deg, final altitude error {s['alt_err_final_ft']:.0f} ft"]
    for key, name in (("roll_steps", "roll"), ("beta_steps", "sideslip")):
        for st in s[key]:
            lines.append(f"{name} to {st['to_deg']:+.0f} deg at {st['t_s']:.1f} s: t90 {st['t90_s']} s "
                         f"(model {st['t90_model_s']} s), overshoot {st['overshoot_deg']:.2f} deg")
    lines.append(f"elevons max {s['elevon_max_abs_deg']:.2f} deg, saturated {100 * s['elevon_sat_fraction']:.2f} % "
                 f"(longest {s['elevon_sat_longest_s']:.3f} s)")
    return lines
