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
        "fault_safe_ms": 13.0, "fault_recover_ms": 5.0, "fault_recovered": True}


def test_no_reaction_recovery_within_the_window_and_never_back():
    quiet = reaction(log([1] * 35), WINDOW, "rv_roll", MODES)
    assert (quiet["fault_detected"], quiet["fault_detect_ms"], quiet["fault_recover_ms"]) == (False, None, 0.0)
    early = reaction(log([1] * 12 + [2] * 3 + [1] * 20), WINDOW, "rv_roll", MODES)
    assert early["fault_recover_ms"] == 0.0 and early["fault_safe_ms"] == 3.0  # back before the end
    # FAILSAFE from 12 ms to the end: a latch once the run goes on SETTLE_MS = 50 ms past the
    # window's end at 20 ms (70 rows); 15 ms past it (35 rows) it cannot tell: a missing value
    stuck = reaction(log([1] * 12 + [2] * 58), WINDOW, "rv_roll", MODES)
    assert stuck["fault_recover_ms"] is None and stuck["fault_recovered"] is False  # latched to the end
    short = reaction(log([1] * 12 + [2] * 23), WINDOW, "rv_roll", MODES)
    assert short["fault_recover_ms"] is None and short["fault_recovered"] is None
    assert reaction(log([1] * 12 + [2] * 57), WINDOW, "rv_roll", MODES)["fault_recovered"] is None  # 49 ms
    assert reaction(log([1] * 35), {"fault.kind": "none", "fault.from_s": 0.01}, "rv_roll", MODES) == {}


def test_a_fault_from_the_first_row_of_the_log_recovers_to_the_nominal_mode():
    # no row before a 50 ms window from 0: INIT at row 0, ACTIVE (rv_roll's nominal mode) 1..4 ms,
    # FAILSAFE 5..49 ms, ACTIVE from 50 ms = the window's end: back 0 ms after it (module docstring)
    ts = log([0] + [1] * 4 + [2] * 45 + [1] * 50)
    keys = reaction(ts, {"fault.kind": "delay", "fault.from_s": 0.0, "fault.for_s": 0.05}, "rv_roll", MODES)
    assert keys == {"fault_detected": True, "fault_detect_ms": 5.0, "fault_safe_state": "FAILSAFE",
                    "fault_safe_ms": 45.0, "fault_recover_ms": 0.0, "fault_recovered": True}
    never = reaction(log([0] + [2] * 99), {"fault.kind": "delay", "fault.from_s": 0.0, "fault.for_s": 0.05},
                     "rv_roll", MODES)
    assert never["fault_recover_ms"] is None and never["fault_recovered"] is False  # never nominal


def test_a_fault_row_passes_only_with_the_reaction_its_set_requires():
    # seed 000, a 20-tick delay from 0.1 s: FAILSAFE 5 ms later (HLTH_RATE_TMO = 5 ms)
    row = {"run_id": "t", "scenario": "rv_roll_const_q",
           "settings": {"run.duration_s": 0.3, "fault.kind": "delay", "fault.ticks": 20, "fault.from_s": 0.1,
                        "fault.for_s": 0.1}}
    ok = execute.fly(row, "inprocess", {"fault_detect_ms": [5.0, 5.0]}, None, scenario_criteria=False)
    assert ok["passed"] and ok["how"] == "inprocess"
    assert ok["summary"]["fault_safe_state"] == "FAILSAFE" and ok["summary"]["injected_delayed"] == 100
    late = execute.fly(row, "inprocess", {"fault_detect_ms": [0.0, 4.0]}, None, scenario_criteria=False)
    # and hil run's automatic wire_clean (tools/run_cmd.py): the delayed frames are all the wire saw;
    # fault_injected: the fault happened (100 frames delayed), so the reaction was put to the test
    assert not late["passed"] and late["criteria"] == {"fault_detect_ms": False, "wire_clean": True,
                                                        "fault_injected": True}


# --- the reaction read from the fsw's own mode changes (its events), not from the truth log ---

MRV_MODES = ("COAST", "INNER", "GUIDE", "FAILSAFE")  # fsw/apps/mrv/modes.py


def test_a_safe_mode_between_two_log_rows_is_read_from_the_events():
    # an mrv-like 10 ms log that shows GUIDE throughout, and events of a FAILSAFE over ticks
    # 805..809 only (one 5 ms step of its mode logic): onset 803 ms, window 10 ms
    ts = {"t_s": np.arange(0, 1.0, 0.01), "fsw_mode": np.full(100, 2)}
    events = [(0, "GUIDE: outer loop and guidance on"), (805, "FAILSAFE: IMU stale or corrupt, elevons to trim"),
              (810, "GUIDE: outer loop and guidance on")]
    window = {"fault.kind": "bitflip", "fault.from_s": 0.803, "fault.for_s": 0.010}
    assert reaction(ts, window, "mrv", MRV_MODES)["fault_detected"] is False  # the log alone misses it
    assert reaction(ts, window, "mrv", MRV_MODES, events, 1000) == {
        "fault_detected": True, "fault_detect_ms": 2.0, "fault_safe_state": "FAILSAFE",
        "fault_safe_ms": 5.0, "fault_recover_ms": 0.0, "fault_recovered": True}
    # a new reason for the same mode is no change; an event list cut at KEPT falls back to the log
    events.insert(2, (807, "FAILSAFE: again"))
    assert reaction(ts, window, "mrv", MRV_MODES, events, 1000)["fault_safe_ms"] == 5.0
    assert reaction(ts, window, "mrv", MRV_MODES, events * 400, 1000)["fault_detected"] is False


def _mrv_one_corrupt_imu_frame() -> tuple[dict, int]:
    """An mrv row whose window holds exactly one IMU frame, flipped on the wire (E2E catches
    it), placed between two 10 ms log rows; and the IMU's period in ticks (its DBC cycle time)."""
    from plant_sim import main as plant_main
    from tools import scenario

    settings = {"run.duration_s": 0.3, "fault.silence_from_s": -1.0, "fault.sensor_frame": "IMU",
                "fault.kind": "bitflip", "fault.bits": 2, "fault.every": 1, "fault.from_s": 0.203, "fault.for_s": 0.005}
    sc = scenario.load("mrv_imu_loss", {k: execute.setting_text(v) for k, v in settings.items()})
    _, codec = plant_main.build("mrv", sc.plant, None)
    return {"run_id": "mrv1", "scenario": "mrv_imu_loss", "settings": settings}, round(codec.cycle_time_s("IMU") / 1e-3)


def test_mrv_one_step_failsafe_off_the_log_rows_is_detected_in_process_and_over_two_processes():
    # fsw/apps/mrv/app.py: FAILSAFE while the IMU is corrupt, GUIDE again on the next good frame.
    # The one frame of [203, 208) ms is the IMU's at 205 ms (every 5 ms: DBC cycle time): FAILSAFE
    # at 205, 2 ms after the onset, for one IMU period, GUIDE at 210, 2 ms after the window. The
    # 10 ms truth log has rows at 200 and 210 only: read from it, nothing was detected (before).
    row, imu_every = _mrv_one_corrupt_imu_frame()
    first = -(-203 // imu_every) * imu_every
    want = {"fault_detected": True, "fault_detect_ms": float(first - 203), "fault_safe_state": "FAILSAFE",
            "fault_safe_ms": float(imu_every), "fault_recover_ms": float(first + imu_every - 208)}
    for how in ("inprocess", "bus"):
        got = execute.fly(row, how, {}, None, scenario_criteria=False)["summary"]
        assert {k: got[k] for k in want} == want, how
        assert (got["injected_corrupted"], got["integrity_errors"]) == (1, 1), how


def test_on_a_1_ms_log_the_events_and_the_truth_log_give_the_same_reaction():
    # seed 000 logs every tick: both reads must agree, row for row (two independent paths)
    import io

    from tools import apps, scenario
    from tools.summary import load_timeseries

    for extra in ({"fault.kind": "delay", "fault.ticks": "20", "fault.from_s": "0.1", "fault.for_s": "0.1"},
                  {"fault.kind": "bitflip", "fault.every": "10", "fault.from_s": "0.1", "fault.for_s": "0.1"},
                  {"fault.fsw_restart_s": "0.1", "fault.silence_from_s": "0.1", "fault.silence_for_s": "0.1"}):
        sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.3", **extra})
        buf = io.StringIO()
        s = execute.in_process_summary(sc, buf)
        ts = load_timeseries(io.StringIO(buf.getvalue()))
        from_events = reaction(ts, sc.plant, "rv_roll", MODES, s["fsw_events"], s["ticks"])
        assert from_events == reaction(ts, sc.plant, "rv_roll", MODES) and from_events["fault_detected"], extra
