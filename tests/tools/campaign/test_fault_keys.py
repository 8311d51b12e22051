"""tools.campaign.faults: the reaction keys read from a truth log, and a fault row flown by
``execute.fly`` judged by its fault set's required reaction."""

from __future__ import annotations

import numpy as np

from tools.campaign import execute
from tools.campaign.faults import reaction

MODES = ("INIT", "ACTIVE", "FAILSAFE")  # seed 000's modes (fsw/apps/rv_roll/app.py)
WINDOW = {"fault.kind": "delay", "fault.from_s": 0.010, "fault.for_s": 0.010}


def log(modes: list[int]) -> dict:
    """A 1 ms truth log with the given mode per row."""
    return {"t_s": np.arange(len(modes)) * 1e-3, "mode": np.array(modes)}


def test_detection_safe_time_and_recovery_from_the_mode_column():
    # ACTIVE to 12 ms, FAILSAFE 12..24 ms, ACTIVE from 25 ms: detected 2 ms after the 10 ms onset,
    # 13 ms in FAILSAFE, back 5 ms after the window's end at 20 ms
    ts = log([1] * 12 + [2] * 13 + [1] * 10)
    assert reaction(ts, WINDOW, "rv_roll", MODES) == {
        "fault_detected": True, "fault_detect_ms": 2.0, "fault_safe_state": "FAILSAFE",
        "fault_safe_ms": 13.0, "fault_recover_ms": 5.0}


def test_no_reaction_recovery_within_the_window_and_never_back():
    quiet = reaction(log([1] * 35), WINDOW, "rv_roll", MODES)
    assert (quiet["fault_detected"], quiet["fault_detect_ms"], quiet["fault_recover_ms"]) == (False, -1.0, 0.0)
    early = reaction(log([1] * 12 + [2] * 3 + [1] * 20), WINDOW, "rv_roll", MODES)
    assert early["fault_recover_ms"] == 0.0 and early["fault_safe_ms"] == 3.0  # back before the end
    stuck = reaction(log([1] * 12 + [2] * 23), WINDOW, "rv_roll", MODES)
    assert stuck["fault_recover_ms"] == -1.0                                   # latched to the end
    assert reaction(log([1] * 35), {"fault.kind": "none", "fault.from_s": 0.01}, "rv_roll", MODES) == {}


def test_a_fault_row_passes_only_with_the_reaction_its_set_requires():
    # seed 000, a 20-tick delay from 0.1 s: FAILSAFE 5 ms later (HLTH_RATE_TMO = 5 ms)
    row = {"run_id": "t", "scenario": "rv_roll_const_q",
           "settings": {"run.duration_s": 0.3, "fault.kind": "delay", "fault.ticks": 20, "fault.from_s": 0.1,
                        "fault.for_s": 0.1}}
    ok = execute.fly(row, "inprocess", {"fault_detect_ms": [5.0, 5.0]}, None, scenario_criteria=False)
    assert ok["passed"] and ok["how"] == "inprocess"
    assert ok["summary"]["fault_safe_state"] == "FAILSAFE" and ok["summary"]["injected_delayed"] == 100
    late = execute.fly(row, "inprocess", {"fault_detect_ms": [0.0, 4.0]}, None, scenario_criteria=False)
    assert not late["passed"] and late["criteria"] == {"fault_detect_ms": False}
