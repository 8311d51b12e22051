"""What every app's run summary shares: the truth log loader, the criteria check (one code path
for ``hil run`` and campaign rows: :func:`scenario_criteria`), the deadline criterion, the wire
criterion of every lockstep run and the counter sums (null when a side did not report)."""

from __future__ import annotations

import numpy as np


def load_timeseries(path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}


def check_criteria(summary: dict, criteria: dict) -> dict[str, dict]:
    """Each criterion with its required and actual value and whether it holds."""
    out = {}
    for key, want in criteria.items():
        have = summary.get(key)
        if isinstance(want, bool):
            ok = have is want
        elif isinstance(want, list) and len(want) == 2:
            ok = have is not None and want[0] <= have <= want[1]
        else:
            ok = have == want
        out[key] = {"required": want, "actual": have, "ok": bool(ok)}
    return out


def scenario_criteria(summary: dict, criteria: dict) -> dict[str, dict]:
    """A scenario's ``[criteria]`` judged on a run's summary, as ``hil run`` and every campaign
    row judge them: ``max_deadline_miss_fraction`` by :func:`deadline_criterion` (in realtime
    runs only; elsewhere it holds, marked not judged), every other key
    by :func:`check_criteria`. Sets the summary's ``deadline_miss_fraction`` where it has none
    (an in-process summary: ``deadline_misses`` over its ``ticks``)."""
    wanted = dict(criteria)
    max_miss = wanted.pop("max_deadline_miss_fraction", None)
    if "deadline_miss_fraction" not in summary:
        summary["deadline_miss_fraction"] = miss_fraction(summary.get("deadline_misses"), summary.get("ticks"))
    out = check_criteria(summary, wanted)
    if max_miss is not None:
        out["max_deadline_miss_fraction"] = deadline_criterion(summary, max_miss)
    return out


def miss_fraction(misses, cycles):
    """Deadline misses per fsw cycle run, or None when either is unknown (or no cycle ran)."""
    return None if misses is None or not cycles else misses / cycles


#: why ``max_deadline_miss_fraction`` is not judged on a run that was not paced on the wall clock
NOT_JUDGED_LOCKSTEP = ("not judged: a lockstep run is not paced on the wall clock; its rate-group "
                       "overruns are the machine's load, not the flight's (judged in --mode realtime)")


def deadline_criterion(summary: dict, max_fraction) -> dict:
    """The scenario criterion ``max_deadline_miss_fraction``: in a realtime run (the summary's
    ``mode``), the fsw's deadline misses (rate groups over budget and cycles over their period)
    per cycle run at most ``max_fraction`` (or, given ``[lo, hi]``, from lo to hi); an
    unreported count fails. Any other run (lockstep, in process: a campaign row) is not paced on
    the wall clock, and two bit-identical flights would get different verdicts from the
    machine's load: the criterion holds there with ``judged`` False and ``note`` saying so."""
    have = summary.get("deadline_miss_fraction")
    lo, hi = max_fraction if isinstance(max_fraction, list) else (0.0, max_fraction)
    required = list(max_fraction) if isinstance(max_fraction, list) else f"<= {max_fraction:g}"
    if summary.get("mode") != "realtime":
        return {"required": required, "actual": have, "ok": True, "judged": False, "note": NOT_JUDGED_LOCKSTEP}
    return {"required": required, "actual": have, "ok": have is not None and float(lo) <= have <= float(hi),
            "judged": True}


def sum_counters(*values):
    """The sum of counters from the two sides, or None when any of them was not reported (a
    missing counter is unknown, never a clean 0)."""
    if any(v is None for v in values):
        return None
    return sum(values)


WIRE_KEYS = ("frames_lost", "integrity_errors", "duplicates", "out_of_order", "tick_gaps")


def wire_criterion(summary: dict) -> dict:
    """The automatic criterion ``wire_clean`` of every lockstep run.

    Without injected frame faults (the plant's ``faults_injected`` all 0) both sides must have
    seen no lost frame, integrity (E2E) error, duplicate or tick gap. With injected faults the
    run must show exactly the faults injected: integrity errors = frames corrupted, frames out
    of order at most the frames reordered (a late frame dropped by the E2E sequence window,
    interfaces/can/codec.py), lost frames at most the frames dropped or silenced plus the
    reordered ones not seen late (still held at the end of the run; the 4-bit alive counter
    cannot count a silence longer than 15 frames) and, for isolated drops
    (``fault.drop_every`` >= 2: each a gap of one frame), at least all of them but the last
    (which no later frame may reveal), duplicates = frames duplicated, and no tick gap. A
    counter that was not reported fails.
    """
    actual = {k: summary.get(k) for k in WIRE_KEYS}
    injected = summary.get("faults_injected")
    if not isinstance(injected, dict):
        required = {k: 0 for k in WIRE_KEYS}
        return {"required": required, "actual": actual, "ok": False}
    dropped = int(injected.get("dropped", 0))
    reordered = int(injected.get("reordered", 0))
    late = actual["out_of_order"]
    unseen = reordered - late if isinstance(late, int) and 0 <= late <= reordered else 0
    lost_max = dropped + int(injected.get("silenced", 0)) + unseen
    isolated = int((summary.get("settings") or {}).get("fault.drop_every", 0) or 0) >= 2
    lost_min = max(0, dropped - 1) if isolated else 0
    required = {"frames_lost": [lost_min, lost_max] if lost_max else 0,
                "integrity_errors": int(injected.get("corrupted", 0)),
                "duplicates": int(injected.get("duplicated", 0)),
                "out_of_order": [0, reordered] if reordered else 0, "tick_gaps": 0}
    ok = all(v is not None for v in actual.values())
    if ok:
        for key, want in required.items():
            have = actual[key]
            ok = ok and (want[0] <= have <= want[1] if isinstance(want, list) else have == want)
    return {"required": required, "actual": actual, "ok": bool(ok)}
