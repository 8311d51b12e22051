"""Figures of merit of a landing roll-out run (seed 001), from its truth log.

Definitions (SI):

* ``max_nose_wheel_deviation_m`` / ``max_cg_deviation_m``: largest |lateral offset| from the
  runway centre line of the nose wheel / the CG over the run. MIL-HDBK-1797 (chapter 5):
  ``within_desired`` when the nose wheel stays within 10 ft (3.048 m), ``within_adequate``
  within 25 ft (7.62 m).
* ``final_heading_deg``: heading from the centre line at the last sample.
* ``stopped``: the ground speed fell below ``run.v_stop_mps`` (chapter 5: 1 m/s), as far as the
  truth log's 5 decimals tell (a speed logged as exactly ``v_stop`` may be just below it, and the
  plant ends the run only below it: ``V_LOG_HALF_LSB_MPS``);
  ``stop_distance_m`` / ``stop_time_s``: distance along the runway and time from touchdown
  to that instant (None when the run did not stop).
* Slip ratios of the main wheels count from brake-on (``control.brake_on_s``, chapter 5:
  2 s) while the aircraft is faster than ``LOCK_MIN_SPEED_MPS``, each wheel on its own:
  before brake-on the wheels spin up from rest (slip 1 at touchdown by definition, not the
  antiskid's work); from brake-on a wheel still sliding (one that never spun up included)
  is a wheel the brakes hold, and counts. ``max_slip_ratio`` is the largest slip of either
  wheel in that window; ``wheel_lock_events`` counts the episodes (per wheel) in which a
  main wheel's slip rose above ``LOCK_SLIP`` in it (a wheel already above it at brake-on is
  one episode). ``plant_wheel_lock_events`` is the plant's own count of wheels that stuck
  (stopped while the brake held them) over the whole run, touchdown and low speed included.
* ``max_brake_pressure_bar``: largest chamber pressure of either brake.
* ``steer_axis_lost_at_s``: first time the flight software's STEER_CMD stops reporting the
  steering axis active after having reported it (a detected or commanded steering failure,
  or the INS-loss fallback); None when it never does.
* ``steer_failure_detected_at_s``: time of the flight software's steering-failure event (its
  steering monitor declared the axis failed, ``STEER_FAILED_EVENT`` in ``fsw_stats.json``'s
  events), counted only when the failure is still latched at the end of the run
  (``app.axes.steering.failed``); None otherwise, or when the fsw stats are not given.
* ``failures_declared``: how many failures the flight software declared (its steering-failure
  and nose-wheel-failure events, ``FAILURE_EVENTS``); ``nose_failure_declared_at_s`` the time of
  the nose-wheel one. A run with no injected failure must show 0: a monitor that trips on a
  healthy sensor is a false alarm (and leaves the app DEGRADED). None without the fsw stats.
* ``fsw_safe_ticks`` / ``fsw_degraded_ticks``: ticks the flight software reported SAFE /
  DEGRADED (VALVE_CMD.MODE, the ``fsw_mode`` column).
"""

from __future__ import annotations

import numpy as np

DESIRED_M = 10 * 0.3048
ADEQUATE_M = 25 * 0.3048
LOCK_SLIP = 0.95
LOCK_MIN_SPEED_MPS = 2.0
WHEEL_RADIUS_M = 0.275  # unloaded rolling radius R_r (Table 4.4)
V_LOG_HALF_LSB_MPS = 0.5e-5  #: half the last digit of v_mps in the truth log (plant_sim/rollout/io.py: %.5f)
#: the event text the rollout fsw logs when its steering monitor declares the axis failed
STEER_FAILED_EVENT = "steering axis FAILED"
#: the event text the rollout fsw logs when it declares the nose-wheel speed sensor failed
NOSE_FAILED_EVENT = "nose-wheel speed FAILED"
FAILURE_EVENTS = (STEER_FAILED_EVENT, NOSE_FAILED_EVENT)


def _episodes(flag: np.ndarray) -> int:
    """Number of runs of True in ``flag``."""
    f = flag.astype(np.int8)
    return int(np.count_nonzero(np.diff(f) == 1) + (1 if len(f) and f[0] else 0))


def _steer_failure_s(fsw_stats: dict | None, dt: float) -> float | None:
    """Time [s] of the fsw's steering-failure event, if the failure is latched at the end."""
    app = (fsw_stats or {}).get("app") or {}
    if not app.get("axes", {}).get("steering", {}).get("failed"):
        return None
    ticks = [e["tick"] for e in app.get("events", []) if e["text"].startswith(STEER_FAILED_EVENT)]
    return round(ticks[0] * dt, 3) if ticks else None


def _failure_ticks(fsw_stats: dict | None, prefix: str | tuple[str, ...]) -> list[int] | None:
    """Ticks of the fsw's events starting with ``prefix`` (or one of them); None without the
    fsw stats."""
    app = (fsw_stats or {}).get("app")
    if app is None:
        return None
    return [e["tick"] for e in app.get("events", []) if e["text"].startswith(prefix)]


def metrics(ts: dict[str, np.ndarray], settings: dict, fsw_stats: dict | None = None) -> dict:
    """Figures of merit of one run (see the module docstring); ``fsw_stats`` is the content of
    ``fsw_stats.json`` (for the steering-failure detection)."""
    t, v = ts["t_s"], ts["v_mps"]
    dt = t[1] - t[0]
    sl, sr = ts["slip_left"], ts["slip_right"]
    window = (t >= settings.get("control.brake_on_s", 0.0) - 0.5 * dt) & (v > LOCK_MIN_SPEED_MPS)
    locks = _episodes(window & (sl > LOCK_SLIP)) + _episodes(window & (sr > LOCK_SLIP))
    v_stop = settings["run.v_stop_mps"]
    below = np.flatnonzero(v < v_stop + V_LOG_HALF_LSB_MPS)
    stopped = bool(len(below))
    i_stop = below[0] if stopped else len(t) - 1
    nose = float(np.abs(ts["nose_y_m"]).max())
    steer_on = (ts["fsw_axes"].astype(int) & 1) == 1
    first_on = np.flatnonzero(steer_on)
    lost = np.flatnonzero(~steer_on[first_on[0]:]) + first_on[0] if len(first_on) else np.array([], int)
    failures = _failure_ticks(fsw_stats, FAILURE_EVENTS)
    nose_failed = _failure_ticks(fsw_stats, NOSE_FAILED_EVENT)
    return {
        "sim_time_s": float(t[-1] + dt),
        "max_nose_wheel_deviation_m": round(nose, 4),
        "max_cg_deviation_m": round(float(np.abs(ts["y_m"]).max()), 4),
        "within_desired": nose <= DESIRED_M,
        "within_adequate": nose <= ADEQUATE_M,
        "final_heading_deg": round(float(ts["psi_deg"][-1]), 4),
        "max_heading_deg": round(float(np.abs(ts["psi_deg"]).max()), 4),
        "stopped": stopped,
        "stop_distance_m": round(float(ts["x_m"][i_stop] - ts["x_m"][0]), 3) if stopped else None,
        "stop_time_s": round(float(t[i_stop]), 3) if stopped else None,
        "final_speed_mps": round(float(v[-1]), 4),
        "max_slip_ratio": round(float(np.maximum(sl, sr)[window].max()), 4) if window.any() else None,
        "wheel_lock_events": locks,
        "plant_wheel_lock_events": int(ts["plant_wheel_locks"][-1]),
        "max_brake_pressure_bar": round(float(np.maximum(ts["p_brake_left_bar"], ts["p_brake_right_bar"]).max()), 3),
        "max_brake_torque_nm": round(float(np.maximum(ts["torque_left_nm"], ts["torque_right_nm"]).max()), 1),
        "max_brake_temp_c": round(float(np.maximum(ts["brake_temp_left_c"], ts["brake_temp_right_c"]).max()), 1),
        "max_delta_s_deg": round(float(np.abs(ts["delta_s_deg"]).max()), 3),
        "max_delta_r_deg": round(float(np.abs(ts["delta_r_deg"]).max()), 3),
        "max_gust_mps": round(float(np.abs(ts["gust_mps"]).max()), 3),
        "steer_axis_lost_at_s": round(float(t[lost[0]]), 3) if len(lost) else None,
        "steer_failure_detected_at_s": _steer_failure_s(fsw_stats, dt),
        "failures_declared": None if failures is None else len(failures),
        "nose_failure_declared_at_s": round(nose_failed[0] * dt, 3) if nose_failed else None,
        "fsw_safe_ticks": int(np.count_nonzero(ts["fsw_mode"] == 3)),
        "fsw_degraded_ticks": int(np.count_nonzero(ts["fsw_mode"] == 2)),
    }


def headline(s: dict) -> list[str]:
    """The lines ``hil run`` prints for a roll-out run."""
    doc = s.get("document", {})
    doc_dev = f" (document {doc['max_cg_deviation_m']:g} m)" if "max_cg_deviation_m" in doc else ""
    doc_psi = f" (document {doc['final_heading_deg']:g})" if "final_heading_deg" in doc else ""
    stop = (f"stopped after {s['stop_distance_m']:.1f} m in {s['stop_time_s']:.2f} s" if s["stopped"]
            else f"NOT stopped: {s['final_speed_mps']:.2f} m/s at the end")
    return [f"nose wheel within {s['max_nose_wheel_deviation_m']:.3f} m of the centre line "
            f"(desired 3.05 m: {s['within_desired']}, adequate 7.62 m: {s['within_adequate']}); "
            f"CG within {s['max_cg_deviation_m']:.3f} m{doc_dev}",
            f"{stop}; final heading {s['final_heading_deg']:+.3f} deg{doc_psi}",
            f"max slip {s['max_slip_ratio']}, wheel lock events {s['wheel_lock_events']}, "
            f"max brake pressure {s['max_brake_pressure_bar']:.1f} bar, max torque {s['max_brake_torque_nm']:.0f} N m"]
