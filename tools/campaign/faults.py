"""The flight software's reaction to an injected fault, read from a run's truth log.

The plant logs the mode the flight software sent with its command frame at every logged tick
(``mode`` or ``fsw_mode`` of ``timeseries.csv``: every tick, every 10 ms for mrv). For a run
whose ``fault.kind`` is set with ``fault.from_s >= 0`` (window [from, from + for)), or else
whose frame silence is set (window [silence_from, silence_from + silence_for)), or else whose
fsw is restarted (window [fsw_restart_s, + fsw_down_s): the down time):

* ``fault_detected``: a safe mode of the app (:data:`SAFE_MODES`) appears at or after the onset;
* ``fault_detect_ms``: from the onset to the first such row (-1 when none);
* ``fault_safe_state``: that mode's name ('' when none);
* ``fault_safe_ms``: time spent in safe modes from the onset to the end of the log;
* ``fault_recover_ms``: from the end of the window to the row from which the mode stays, to the
  end of the log, the one the run was in just before the onset (0 when it never left it or was
  back before the window ended; -1 when it is not back by the end of the log).

Times in ms of simulated time, at the log's resolution. These keys are added to every
campaign row's summary (:func:`tools.campaign.execute.fly`) so a campaign can require them.
"""

from __future__ import annotations

import numpy as np

#: app -> names of its safe modes (the documented reaction to a stale or corrupt input)
SAFE_MODES = {"rv_roll": ("FAILSAFE",), "spin": ("FAILSAFE",), "mrv": ("FAILSAFE",),
              "rollout": ("DEGRADED", "SAFE")}
KEYS = ("fault_detected", "fault_detect_ms", "fault_safe_state", "fault_safe_ms", "fault_recover_ms")


def _mode_column(ts: dict) -> np.ndarray | None:
    for name in ("fsw_mode", "mode"):
        if name in ts:
            return np.asarray(ts[name]).astype(int)
    return None


def reaction(ts: dict, settings: dict, app: str, modes: tuple[str, ...]) -> dict:
    """The ``fault_*`` keys of one run (empty when it has no timed fault or no mode column).
    ``ts``: the truth log's columns; ``settings``: the run's resolved plant settings;
    ``modes``: the app's mode names by number."""
    if settings.get("fault.kind", "none") != "none" and settings.get("fault.from_s", -1.0) >= 0:
        t_on, t_off = settings["fault.from_s"], settings["fault.from_s"] + settings["fault.for_s"]
    elif settings.get("fault.silence_from_s", -1.0) >= 0:
        t_on = settings["fault.silence_from_s"]
        t_off = t_on + settings["fault.silence_for_s"]
    elif settings.get("fault.fsw_restart_s", -1.0) >= 0:
        t_on = settings["fault.fsw_restart_s"]
        t_off = t_on + settings["fault.fsw_down_s"]
    else:
        return {}
    mode = _mode_column(ts)
    if mode is None or len(mode) == 0:
        return {}
    t = np.asarray(ts["t_s"], dtype=float)
    safe_ids = [i for i, name in enumerate(modes) if name in SAFE_MODES.get(app, ())]
    after = t >= t_on - 1e-9
    safe = np.isin(mode, safe_ids) & after
    out = {"fault_detected": bool(safe.any()), "fault_detect_ms": -1.0, "fault_safe_state": "",
           "fault_safe_ms": 0.0, "fault_recover_ms": -1.0}
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    if safe.any():
        first = int(np.argmax(safe))
        out["fault_detect_ms"] = round((t[first] - t_on) * 1e3, 3)
        out["fault_safe_state"] = modes[mode[first]]
        out["fault_safe_ms"] = round(float(safe.sum()) * dt * 1e3, 3)
    before = np.nonzero(~after)[0]
    if len(before):
        off_nominal = np.nonzero(after & (mode != mode[before[-1]]))[0]
        if not len(off_nominal):
            out["fault_recover_ms"] = 0.0
        elif off_nominal[-1] + 1 < len(t) and t[-1] >= t_off - 1e-9:
            out["fault_recover_ms"] = round(max(0.0, t[off_nominal[-1] + 1] - t_off) * 1e3, 3)
    return out


def _ms(value) -> str:
    return "-" if value is None or value < 0 else f"{value:g}"


def _count(value) -> str:
    return "-" if value is None else f"{value:g}"


def report_table(c, rows: list[dict]) -> list[str]:
    """The report's fault x outcome table (markdown lines; none when no row has a fault):
    one line per run, in run order, with its fault set's required reaction."""
    rows = [r for r in rows if r.get("fault_detected") is not None]
    if not rows:
        return []
    required = {s.name: s.run_criteria for s in c.sweeps}
    lines = ["## Faults: outcome per run", "",
             "Detected = a safe mode of the app (" + ", ".join(f"{a}: {'/'.join(m)}" for a, m in SAFE_MODES.items())
             + ") after the onset; times in ms of simulated time from the onset (detected), "
             "spent in safe modes (safe) and from the end of the fault to the mode it left (recovered). "
             "E2E = integrity errors (CRC, malformed, unknown id), dup = duplicates dropped.", "",
             "| fault set | point | detected (ms) | safe state | safe (ms) | recovered (ms) | E2E | dup | required | passed |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        point = ", ".join(f"{k[4:]}={r[k]:g}" if isinstance(r[k], float) else f"{k[4:]}={r[k]}"
                          for k in r if k.startswith("set.") and r[k] is not None)
        want = ", ".join(f"{k} {v}" for k, v in required.get(r.get("sweep"), {}).items())
        detected = _ms(r.get("fault_detect_ms")) if r["fault_detected"] else "no"
        lines.append(f"| {r.get('sweep') or '-'} | {point} | {detected} | {r.get('fault_safe_state') or '-'} | "
                     f"{_ms(r.get('fault_safe_ms'))} | {_ms(r.get('fault_recover_ms'))} | "
                     f"{_count(r.get('integrity_errors'))} | {_count(r.get('duplicates'))} | {want} | "
                     f"{'yes' if r['passed'] else '**no**: ' + str(r.get('failed_criteria'))} |")
    return lines + [""]
