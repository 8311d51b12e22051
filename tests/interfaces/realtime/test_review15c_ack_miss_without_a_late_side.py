"""Review 15c (issue 15, "Real time that holds": "no plant ACK miss"; the team means to call that
aim blocked by the VM): plant ACK misses in ticks where neither side's cycle began late.

The README ("Benchmarks"): "The fsw's cycles now start half a period after the plant's tick grid
... so a miss needs one side late by half a period", and the remaining misses come from "the
stalls of a shared VM". The cycle traces (``HIL_CYCLE_TRACE``, ``bench/cycle_explain.py``) of
0.5-3 s realtime spin_2hz runs at SCHED_FIFO 50 (load 3-3.5) say otherwise:

    HIL_CYCLE_TRACE=T hil run spin_2hz --mode realtime --duration 0.5 --mavlink none --no-plots
      fsw cycles begin 0.73 ms after the plant's tick (the plant's own work before its TICK is
      sent: 148 us at the median); 28 ACK misses, 25 "fsw late: its ACK sent after the plant's
      deadline", 21 of them in ticks where neither side's cycle began more than 300 us late
      (most 3-4 us): the fsw's work after a 0.73 ms start (its frame sends 280-340 us in those
      cycles) runs past the plant's next tick
    the same, 3 s: the fsw's cycles begin 0.33 ms after the plant's tick (not the same phase from
      run to run: 0.33, 0.56, 0.61, 0.73 in four runs of three apps); 34 misses, 28 "plant late:
      TICK sent after the fsw's cycle began", 8 with no side more than 300 us late

So ACK misses come from where the fsw's cycle sits against the plant's tick, not only from the
VM's millisecond stalls: the no-ACK-miss aim is not shown to be blocked by the machine.
Acceptable: no ACK miss in a tick where both sides' cycles (the plant's tick before and after
the check, the fsw's cycle that answers, and the one before it) began less than 300 us late
([C] chosen: well under the half period the README's design promises, well over the 3-4 us
lateness of the misses seen).

After the fix (the fsw locks its cycles to RT_PHASE = 0.45 of a period after the plant's tick
grid, fsw/node.py) the phase is the same in every run, and what is left are a few misses a second
with no side 300 us late (the plant's own sends before its TICK, or the fsw's work, running over:
fix 15c measured 10 in 5 x 2 s runs against 63 before, `bench/ack_phase.py`), so the test holds the
phase to 0.35-0.60 of a period (main's runs: 0.29-0.97) and such misses to at most 1 % of the
ticks (main at phase 0.73: 21 of 500; at 0.97: 1,464 misses in 2 s); the aim of none is left open
(README, Not done yet).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
ON_TIME_US = 300
#: on-time ACK misses allowed, a fraction of the ticks ([C]: ~5x what fix 15c measured)
ON_TIME_MISS_FRACTION = 0.01


def test_the_fsw_keeps_its_phase_and_few_ack_misses_come_with_neither_side_late(tmp_path):
    from interfaces.can.pacing import fifo_permitted

    if not hasattr(os, "sched_setaffinity") or fifo_permitted(50) is not None:
        pytest.skip("needs SCHED_FIFO (without it a loaded machine's scheduling delay dominates)")
    trace = tmp_path / "trace"
    trace.mkdir()
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "spin_2hz", "--mode", "realtime", "--duration",
                           "1", "--mavlink", "none", "--no-plots", "--out", str(tmp_path / "run")],
                          cwd=ROOT, env={**os.environ, "HIL_CYCLE_TRACE": str(trace)}, capture_output=True,
                          text=True, timeout=120)
    assert (trace / "plant_cycles.json").is_file(), (proc.stdout[-600:], proc.stderr[-600:])
    fsw = json.loads((trace / "fsw_cycles.json").read_text())
    plant = json.loads((trace / "plant_cycles.json").read_text())
    period = plant["period_s"]
    offset = (fsw["t0"] - plant["t0"]) / period          # fsw cycle j begins at plant tick j + offset
    p_late, f_late = plant["columns"]["late"], fsw["columns"]["late"]   # us, each cycle's start
    on_time = []
    for k, missed in enumerate(plant["columns"]["ack_miss"]):
        if not missed or k == 0:
            continue
        # checked at the start of plant tick k: ACK(k-1), answered by the first fsw cycle after TICK k-1
        j = math.ceil(k - 1 - offset)
        sides = [p_late[k - 1], p_late[k]] + [f_late[i] for i in (j - 1, j) if 0 <= i < len(f_late)]
        if max(sides) < ON_TIME_US:
            on_time.append((k, max(sides)))
    assert 0.35 <= offset % 1 <= 0.60, f"fsw phase {offset % 1:.2f} of a period after the plant's tick"
    ticks = len(plant["columns"]["ack_miss"])
    assert len(on_time) <= ON_TIME_MISS_FRACTION * ticks, (
        f"{len(on_time)} plant ACK misses in {ticks} ticks where no side began {ON_TIME_US} us late "
        f"(fsw phase {offset % 1:.2f} of a period after the plant's tick): {on_time[:10]}")
