"""Cycle traces (interfaces/can/cycle_trace.py) and their tables (bench/cycle_explain.py).

A trace is made here through CycleTrace's own calls, as a realtime loop makes them, with
known times (1 kHz cycles, t0 = 100 s); the tables must name the cause put in: an episode of
late cycles begun by a telemetry group that ran past the next deadline, one begun by a wake-up
600 us late, and a plant ACK miss whose TICK left after the fsw's cycle had begun.
"""

from __future__ import annotations

import sys
from pathlib import Path

from interfaces.can.cycle_trace import CycleTrace, load

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "bench"))
import cycle_explain  # noqa: E402

P = 1e-3
T0 = 100.0


def _fsw_trace() -> CycleTrace:
    tr = CycleTrace("fsw", ("g_control", "g_telemetry", "tx", "service"), P)
    tr.t0 = T0
    for k in range(20):
        target = T0 + k * P
        start = target + 10e-6
        work = 40e-6
        tele = 0.0
        if k == 4:  # a telemetry group of 1.2 ms: cycle 5 begins 260 us late, cycle 6 on time
            tele = 1.2e-3
        if k == 5:
            start = T0 + 4 * P + 10e-6 + 1.2e-3 + 50e-6
        if k == 12:  # woke 600 us after the timeout asked for: cycles 12 and 13 late
            tr.waited(400e-6, target - 500e-6, target + 500e-6)
            start = target + 600e-6
        if k == 13:
            start = target + 300e-6
        end = start + work + tele
        tr.cycle(target, start, end, (5e-6, tele, work - 5e-6, 0.0))
    return tr


def test_late_episodes_are_named_by_the_cause_of_their_first_cycle(tmp_path):
    path = _fsw_trace().write(tmp_path)
    trace = load(path)
    # cycle 4 ended 250 us after cycle 5's deadline, which began 10 us after that (us, truncated)
    assert trace["columns"]["prev_over"][5] in (249, 250) and trace["columns"]["late"][5] in (259, 260)
    episodes, cycles = cycle_explain.late_causes(trace, late_us=200)
    assert episodes == {"previous cycle's work: g_telemetry": 1, "woke late from the wait": 1}
    assert cycles == {"previous cycle's work: g_telemetry": 1, "woke late from the wait": 2}
    rows = {label: (share_all, hit) for label, share_all, _, hit in cycle_explain.periodic_work(trace, 200)}
    assert rows["g_telemetry"] == (2 / 20, 1)  # in cycle 4 (and "the one before" of cycle 5)


def test_an_ack_miss_is_put_on_the_side_that_was_late(tmp_path):
    fsw = CycleTrace("fsw", ("g_control", "tx", "service"), P)
    fsw.t0 = T0 + 0.5 * P  # the fsw cycles half a period after the plant's ticks
    plant = CycleTrace("plant", ("begin", "advance", "progress", "ack_miss"), P)
    plant.t0 = T0
    for k in range(6):
        target = T0 + k * P
        late = 700e-6 if k == 2 else 5e-6  # tick 2's TICK leaves after the fsw's cycle 2 began
        plant.cycle(target, target + late, target + late + 60e-6, (30e-6, 20e-6, 0.0, 1 if k == 3 else 0))
        f_target = fsw.t0 + k * P
        fsw.cycle(f_target, f_target + 5e-6, f_target + 50e-6, (5e-6, 40e-6, 0.0))
    fsw.write(tmp_path)
    plant.write(tmp_path)
    misses = cycle_explain.ack_miss_causes(load(tmp_path / "fsw_cycles.json"), load(tmp_path / "plant_cycles.json"))
    assert misses == {"plant late: TICK sent after the fsw's cycle began": 1}
    assert any("plant ACK misses: 1" in line for line in cycle_explain.report(tmp_path))
