"""Review 11c: over two processes the fault reaction keys come from an event list cut at 200.

tools/campaign/faults.py reads the mode changes from the fsw's events: ``app.events`` in
process (the first ``fsw.events.KEPT`` = 1000), ``fsw_stats.json``'s ``app.events`` over two
processes. But ``EventLog.stats`` writes only the first 200 events (``stats(first=200)``) and
``faults._timeline`` falls back to the truth log only when the list has ``KEPT`` events: a
two-process run with 200..999 events is read as if its fsw had stopped changing mode at its
200th event. A 1.2 s jitter of 8 ticks on rv_roll's rate frame gives 359 events (FAILSAFE on a
stale sample, ACTIVE again, over and over); on 398f724, with the same timeseries.csv bytes
(sha a07da108172f...), in process: fault_safe_ms 679, fault_recover_ms 3; ``--bus`` (and so
``hil campaign refly``): fault_safe_ms 1116, fault_recover_ms -1 (never recovered). The truth log
(rv_roll logs the fsw's mode every 1 ms tick, so it is exact here) agrees with in process.
"""

from __future__ import annotations

import io
import json

import pytest

from plant_sim.main import BASE_PERIOD_S
from tools import apps, scenario
from tools.campaign import execute, faults
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries

SETTINGS = {"run.duration_s": 1.5, "fault.from_s": 0.1, "fault.for_s": 1.2, "fault.kind": "jitter",
            "fault.ticks": 8, "fault.seed": 1}


def _fsw_and_log(tmp_path):
    sc = scenario.load("rv_roll_const_q", {k: str(v) for k, v in SETTINGS.items()})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    modes = apps.get("rv_roll").fsw.MODES
    truth = faults.reaction(ts, sc.plant, "rv_roll", modes, None, run.ticks, BASE_PERIOD_S)  # 1 ms log rows
    assert 200 < len(run.app.events) < 1000 and truth["fault_recover_ms"] >= 0  # the premise
    # what the fsw process writes at its end (fsw/main.py: "app": app.stats())
    (tmp_path / "fsw_stats.json").write_text(json.dumps({"app": run.app.stats()}))
    return sc, ts, run, modes, truth


def test_keys_from_fsw_stats_json_equal_the_truth_log(tmp_path):
    sc, ts, run, modes, truth = _fsw_and_log(tmp_path)
    from_stats = faults.reaction(ts, sc.plant, "rv_roll", modes, faults.fsw_events(tmp_path), run.ticks, BASE_PERIOD_S)
    assert from_stats == truth


@pytest.mark.slow
def test_a_bus_row_has_the_fault_keys_of_its_in_process_twin():
    task = {"run_id": "jitter", "scenario": "rv_roll_const_q", "settings": SETTINGS}
    inproc = execute.fly(task, "inprocess", {}, None)
    bus = execute.fly(task, "bus", {}, None)
    assert bus["timeseries_sha256"] == inproc["timeseries_sha256"]      # the same run, bit for bit
    keys = {k: v for k, v in inproc["summary"].items() if k in faults.KEYS}
    assert {k: bus["summary"].get(k) for k in keys} == keys
