"""What every app's run summary shares: the truth log loader, the criteria check, the wire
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
