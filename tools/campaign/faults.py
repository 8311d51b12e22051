"""The flight software's reaction to an injected fault, read from the mode changes the fsw reports.

The fsw records every change of its mode as an event, at the tick it happened (``(tick, text)``,
``text`` starting with the mode's name: :mod:`fsw.events`; ``fsw_stats.json``'s ``app.events``
over two processes, ``app.events`` in process). The reaction is read from those events, so a
safe mode held for a single step is seen wherever it falls. The plant's truth log samples the
mode the fsw sent with its command frame (``mode`` or ``fsw_mode`` of ``timeseries.csv``): every
tick, but every 10 ms for mrv, whose mode logic runs every 5 ms, so a one-step FAILSAFE can fall
between two rows there; the truth log is read only where the events cannot say: before a
restarted fsw's first tick (its events are its own; the plant holds the old fsw's last mode over
the down ticks, as the log shows), for a fault that began before an fsw restart, and when the
event list was cut at :data:`fsw.events.KEPT`.

For a run whose ``fault.kind`` is set with ``fault.from_s >= 0`` (window [from, from + for)), or
else whose frame silence is set (window [silence_from, silence_from + silence_for)), or else
whose fsw is restarted (window [fsw_restart_s, + fsw_down_s): the down time):

* ``fault_detected``: a safe mode of the app (:data:`SAFE_MODES`) is in effect at or after the onset;
* ``fault_detect_ms``: from the onset to the first such tick (None when none: a missing value,
  null in results.parquet, left out of a population statistic and counted, never a latency);
* ``fault_recovered``: whether the run was back in that mode by its end (``fault_recover_ms``
  not missing): the key a criterion for a latched safe state names (``fault_recovered = false``);
  None, a missing value that fails such a criterion, when the run was not back and ended less
  than :data:`SETTLE_MS` after the fault's window (a fault still on at the end, or just over,
  shows no latch: the run did not go on long enough to tell);
* ``fault_safe_state``: that mode's name ('' when none);
* ``fault_detected_by``: what detected it, in the fsw's words: the reason of the event that
  entered that mode (rv_roll: "roll rate stale, thrusters off" for a silence, "roll rate
  corrupt or invalid, thrusters off" for a value it refused); '' when none, or when the
  events do not have it (not given, or cut at :data:`fsw.events.KEPT` before it): read from
  the events only (:func:`detected_by`), the other keys by :func:`reaction`;
* ``fault_safe_ms``: time spent in safe modes from the onset to the end of the run;
* ``fault_recover_ms``: from the end of the window to the tick from which the mode stays, to the
  end of the run, the one the run was in just before the onset (0 when it never left it or was
  back before the window ended; None, a missing value, when it is not back by the end of the run). With the onset
  at the run's first tick there is no mode before it: the mode to come back to is then the
  nominal one, the first of the app's :data:`NOMINAL_MODES` (its fsw's flying modes that are
  not safe modes) in effect from the onset on (rv_roll and spin: ACTIVE, entered at tick 0;
  mrv: COAST, its mode 0); None when there is none.

Times in ms of simulated time (to the tick from the events, to the log's row from the truth
log). These keys are added to every campaign row's summary (:func:`tools.campaign.execute.fly`)
so a campaign can require them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fsw.events import KEPT

#: app -> names of its safe modes (the documented reaction to a stale or corrupt input)
SAFE_MODES = {"rv_roll": ("FAILSAFE",), "spin": ("FAILSAFE",), "mrv": ("FAILSAFE",),
              "rollout": ("DEGRADED", "SAFE")}
#: app -> its nominal modes, to come back to after a fault from the first tick: its fsw's
#: FLYING_MODES less its safe modes (fsw/apps/*/app.py)
NOMINAL_MODES = {"rv_roll": ("ACTIVE",), "spin": ("ACTIVE",), "mrv": ("COAST", "INNER", "GUIDE"),
                 "rollout": ("ACTIVE",)}
#: the reaction keys and their kind of value (bool, number or text)
KINDS = {"fault_detected": "bool", "fault_detect_ms": "number", "fault_safe_state": "text",
         "fault_detected_by": "text", "fault_safe_ms": "number", "fault_recover_ms": "number",
         "fault_recovered": "bool"}
KEYS = tuple(KINDS)
#: ms a run must go on after its fault's window for ``fault_recovered = false`` (a latch) to be
#: known ([C] chosen: the slowest recovery a shipped fault campaign requires is 15 ms, mrv's
#: delay; 50 ms is over three times that and under the 100 ms that the shipped latch rows, the
#: roll-out's steering hard-over and runaway, run on after their windows)
SETTLE_MS = 50.0
#: the reaction keys that are times (ms): never negative, missing when there is none
LATENCIES = ("fault_detect_ms", "fault_safe_ms", "fault_recover_ms")


def _mode_column(ts: dict) -> np.ndarray | None:
    for name in ("fsw_mode", "mode"):
        if name in ts:
            return np.asarray(ts[name]).astype(int)
    return None


def fsw_events(run_dir: Path) -> list[tuple[int, str]] | None:
    """The events of the fsw that ran last in ``hil run``'s ``run_dir`` (its ``fsw_stats.json``;
    None when there is none)."""
    try:
        stats = json.loads((Path(run_dir) / "fsw_stats.json").read_text())
        return [(int(e["tick"]), str(e["text"])) for e in stats["app"]["events"]]
    except (OSError, ValueError, KeyError, TypeError):
        return None


#: which settings open and close each window: (name, onset key, length key), in order of precedence
_WINDOWS = (("kind", "fault.from_s", "fault.for_s"), ("silence", "fault.silence_from_s", "fault.silence_for_s"),
            ("restart", "fault.fsw_restart_s", "fault.fsw_down_s"))


def _which(settings: dict) -> tuple[str, str, str] | None:
    """The entry of :data:`_WINDOWS` of the run's fault (module docstring), None without one."""
    for entry in _WINDOWS:
        if entry[0] == "kind" and settings.get("fault.kind", "none") == "none":
            continue
        if settings.get(entry[1], -1.0) >= 0:
            return entry
    return None


def window(settings: dict) -> tuple[float, float] | None:
    """The fault's window [onset, end) in s (module docstring), None for a run without one."""
    entry = _which(settings)
    if entry is None:
        return None
    return settings[entry[1]], settings[entry[1]] + settings[entry[2]]


def outside_the_run(settings: dict) -> str | None:
    """Why a run's fault cannot happen (a window of zero length, or one that opens at or after
    the end of a run of set length), None when it can or the run has no fault. An fsw restart
    with no down time still happens (the restart is the fault)."""
    entry = _which(settings)
    if entry is None:
        return None
    start, end = window(settings)
    if end <= start and entry[0] != "restart":
        return f"the fault window [{start:g}, {end:g}) s is empty ({entry[2]} = 0): nothing would be injected"
    duration = settings.get("run.duration_s", 0.0)  # 0: to the scenario's own end, not known here
    if duration > 0 and start >= duration:
        return (f"the fault starts at {start:g} s ({entry[1]}), at or after the run's end (run.duration_s = "
                f"{duration:g}): nothing would be injected")
    return None


def nothing_injected(summary: dict) -> bool:
    """Whether a run's plant injected nothing (every count of ``faults_injected`` 0), or did not
    say what it injected."""
    injected = summary.get("faults_injected")
    return not isinstance(injected, dict) or not any(injected.values())


def _changes(events, modes: tuple[str, ...]) -> list[tuple[int, int]]:
    """(tick, mode number) of each change of mode among the events (texts 'MODE: ...'; other
    events, and a new reason for the same mode, are not changes)."""
    out: list[tuple[int, int]] = []
    for tick, text in events:
        name = text.split(":", 1)[0]
        if name in modes and (not out or out[-1][1] != modes.index(name)):
            out.append((int(tick), modes.index(name)))
    return out


def _timeline(ts: dict, mode: np.ndarray, settings: dict, modes, events, k_on: int,
              period_s: float) -> list[tuple[int, int]] | None:
    """The run's mode as change points (tick, mode) from the first tick it is known on, or None
    when the events do not cover the window from its onset (module docstring)."""
    if events is None or len(events) >= KEPT:
        return None
    changes = _changes(events, modes)
    restart_s = settings.get("fault.fsw_restart_s", -1.0)
    if restart_s < 0:
        return [(0, 0)] + changes  # every app starts in its mode 0 (INIT; mrv COAST)
    k_restart = round(restart_s / period_s)
    if k_on < k_restart:
        return None  # the old fsw's events are gone with it
    t = np.asarray(ts["t_s"], dtype=float)
    held = np.nonzero(t < k_restart * period_s - 1e-9)[0]
    if not len(held):
        return None
    k_rejoin = k_restart + round(settings["fault.fsw_down_s"] / period_s)
    # the old fsw's last mode (the last row before the restart), held to the new one's first tick
    return [(k_restart - 1, int(mode[held[-1]])), (k_rejoin, 0)] + changes


def _from_timeline(line, k_on: int, k_off: int, n: int, period_s: float, safe_ids, modes, nominal_ids) -> dict:
    """The reaction keys from change points ``line`` over ticks [k_on, n) (``nominal_ids``: the
    modes to come back to when no tick precedes the onset, module docstring)."""
    pre = None
    for k, m in line:
        if k <= k_on - 1:
            pre = m
    segs = []  # (first tick, end tick, mode) from the onset on
    for i, (k, m) in enumerate(line):
        lo, hi = max(k, k_on), min(line[i + 1][0] if i + 1 < len(line) else n, n)
        if hi > lo:
            segs.append((lo, hi, m))
    if k_on <= 0:
        pre = next((m for _, _, m in segs if m in nominal_ids), None)
    ms = period_s * 1e3
    out = {"fault_detected": False, "fault_detect_ms": None, "fault_safe_state": "",
           "fault_safe_ms": 0.0, "fault_recover_ms": None}
    safe = [s for s in segs if s[2] in safe_ids]
    if safe:
        out.update(fault_detected=True, fault_detect_ms=round((safe[0][0] - k_on) * ms, 3),
                   fault_safe_state=modes[safe[0][2]], fault_safe_ms=round(sum(hi - lo for lo, hi, _ in safe) * ms, 3))
    if pre is not None:
        off = [s for s in segs if s[2] != pre]
        if not off:
            out["fault_recover_ms"] = 0.0
        elif off[-1][1] < n and n - 1 >= k_off:
            out["fault_recover_ms"] = round(max(0, off[-1][1] - k_off) * ms, 3)
    return out


def reaction(ts: dict, settings: dict, app: str, modes: tuple[str, ...], events=None,
             ticks: int | None = None, period_s: float = 1e-3) -> dict:
    """The ``fault_*`` keys of one run (empty when it has no timed fault or no mode column).
    ``ts``: the truth log's columns; ``settings``: the run's resolved plant settings;
    ``modes``: the app's mode names by number; ``events``: the (tick, text) events of the fsw
    that ran last (None: read the truth log only); ``ticks``: ticks the run ran;
    ``period_s``: the tick (s)."""
    span = window(settings)
    if span is None:
        return {}
    t_on, t_off = span
    mode = _mode_column(ts)
    if mode is None or len(mode) == 0:
        return {}
    safe_ids = [i for i, name in enumerate(modes) if name in SAFE_MODES.get(app, ())]
    nominal_ids = [i for i, name in enumerate(modes) if name in NOMINAL_MODES.get(app, ())]
    k_on, k_off = round(t_on / period_s), round(t_off / period_s)
    line = _timeline(ts, mode, settings, modes, events, k_on, period_s) if ticks else None
    if line is not None:
        out = _from_timeline(line, k_on, k_off, int(ticks), period_s, safe_ids, modes, nominal_ids)
    else:
        out = _from_log(ts, mode, t_on, t_off, safe_ids, modes, nominal_ids)
    out["fault_recovered"] = _recovered(out["fault_recover_ms"], ts, t_off, ticks, period_s)
    return out


def _recovered(recover_ms, ts: dict, t_off: float, ticks: int | None, period_s: float) -> bool | None:
    """``fault_recovered``: True when the run was back (``recover_ms`` not missing); False when
    it was not and ran on at least :data:`SETTLE_MS` after the fault's window; None (a missing
    value) when it ended sooner: a latch cannot be told from a recovery the run did not reach."""
    if recover_ms is not None:
        return True
    end_s = int(ticks) * period_s if ticks else float(np.asarray(ts["t_s"], dtype=float)[-1]) + period_s
    return False if (end_s - t_off) * 1e3 >= SETTLE_MS - 1e-9 else None


def detected_by(keys: dict, settings: dict, events, period_s: float = 1e-3) -> str:
    """``fault_detected_by`` of a run whose :func:`reaction` is ``keys``: the reason text of the
    first event from the onset on that entered its safe state ('SAFE_STATE: reason'); '' when
    nothing was detected or the events do not have it."""
    span = window(settings)
    if not keys.get("fault_detected") or span is None:
        return ""
    k_on = round(span[0] / period_s)
    for tick, text in events or ():
        name, _, why = text.partition(":")
        if tick >= k_on and name == keys["fault_safe_state"]:
            return why.strip()
    return ""


def _from_log(ts: dict, mode: np.ndarray, t_on: float, t_off: float, safe_ids, modes, nominal_ids) -> dict:
    """The reaction keys from the truth log's mode column (at its rows' resolution;
    ``nominal_ids`` as for :func:`_from_timeline`)."""
    t = np.asarray(ts["t_s"], dtype=float)
    after = t >= t_on - 1e-9
    safe = np.isin(mode, safe_ids) & after
    out = {"fault_detected": bool(safe.any()), "fault_detect_ms": None, "fault_safe_state": "",
           "fault_safe_ms": 0.0, "fault_recover_ms": None}
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    if safe.any():
        first = int(np.argmax(safe))
        out["fault_detect_ms"] = round(float(t[first] - t_on) * 1e3, 3)
        out["fault_safe_state"] = modes[mode[first]]
        out["fault_safe_ms"] = round(float(safe.sum()) * dt * 1e3, 3)
    before = np.nonzero(~after)[0]
    nominal = np.nonzero(after & np.isin(mode, nominal_ids))[0]
    ref = mode[before[-1]] if len(before) else (mode[nominal[0]] if len(nominal) else None)
    if ref is not None:
        off_nominal = np.nonzero(after & (mode != ref))[0]
        if not len(off_nominal):
            out["fault_recover_ms"] = 0.0
        elif off_nominal[-1] + 1 < len(t) and t[-1] >= t_off - 1e-9:
            out["fault_recover_ms"] = round(max(0.0, float(t[off_nominal[-1] + 1] - t_off)) * 1e3, 3)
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
             + ") after the onset, by what the fsw said when it entered it (its event); times in ms of simulated time from the onset (detected), "
             "spent in safe modes (safe) and from the end of the fault to the mode it left (recovered). "
             "E2E = integrity errors (CRC, malformed, unknown id), dup = duplicates dropped.", "",
             "| fault set | point | detected (ms) | detected by | safe state | safe (ms) | recovered (ms) | E2E | dup | "
             "required | passed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        point = ", ".join(f"{k[4:]}={r[k]:g}" if isinstance(r[k], float) else f"{k[4:]}={r[k]}"
                          for k in r if k.startswith("set.") and r[k] is not None)
        want = ", ".join(f"{k} {v}" for k, v in required.get(r.get("sweep"), {}).items())
        detected = _ms(r.get("fault_detect_ms")) if r["fault_detected"] else "no"
        lines.append(f"| {r.get('sweep') or '-'} | {point} | {detected} | {r.get('fault_detected_by') or '-'} | "
                     f"{r.get('fault_safe_state') or '-'} | "
                     f"{_ms(r.get('fault_safe_ms'))} | {_ms(r.get('fault_recover_ms'))} | "
                     f"{_count(r.get('integrity_errors'))} | {_count(r.get('duplicates'))} | {want} | "
                     f"{'yes' if r['passed'] else '**no**: ' + str(r.get('failed_criteria'))} |")
    return lines + [""]
