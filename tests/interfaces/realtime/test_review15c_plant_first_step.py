"""Review 15c (issue 15, "Real time that holds": "no plant ACK miss"): the roll-out plant's first
model step in realtime mode takes 9-87 ms, inside the paced loop, so every realtime roll-out run
begins with tens of late plant ticks and the ACK misses they cause.

The README ("Benchmarks", "Not done yet") puts the remaining ACK misses on the machine (a side
late by half a period in the stalls of a shared VM). The cycle trace of the plant
(``HIL_CYCLE_TRACE``, ``interfaces/can/cycle_trace.py``: ``advance`` is the model step) shows a
cause of the bench's own: the roll-out plant's first ``advance`` (its compiled kernels' first call,
``plant_sim/rollout/jit.py``) runs in cycle 0 of the realtime loop, after ``enter_realtime``.
Reproduced (SCHED_FIFO 50 permitted here, load 2.5-3):

    HIL_CYCLE_TRACE=T hil run rollout_normal --mode realtime --duration 0.5 --mavlink none --no-plots
      plant advance, us: cycle 0: 13,299 / 9,337 (two runs; then 582 / 61,770 / 10,327);
      cycle 1: 99 / 94; median 53 / 51
      plant lateness, us: cycles 1, 2: 13,028, 12,272 / 9,110, 8,351
      plant_stats.json: ack_misses 14 / 12
    (a 5 s run: cycle 0 took 86,860 us; 101 of its 181 ACK misses were "plant late" in the one
     episode that began there, bench/cycle_explain.py; in another 5 s run the fsw, starved of
     frames, went SAFE for 5 ticks and the run failed its criteria)

rv_roll, spin and mrv plants take 69-155 us in cycle 0. Acceptable: the plant's first step in
the realtime loop costs no more than a few periods' worth (the model warmed before the loop's
clock starts), here at most 5 ms (5 periods; [C] chosen: 100x the median step, far below the
9-87 ms seen, and above the VM's p99.9 stall of ~3-5 ms only in a rare cycle).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
MAX_FIRST_STEP_US = 5000


def _first_step_us(tmp_path, n: int) -> tuple[int, int]:
    """(cycle 0's model step, the median step) of a 0.3 s realtime roll-out run, in us."""
    trace = tmp_path / f"trace{n}"
    trace.mkdir()
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rollout_normal", "--mode", "realtime",
                           "--duration", "0.3", "--mavlink", "none", "--no-plots", "--out", str(tmp_path / f"run{n}")],
                          cwd=ROOT, env={**os.environ, "HIL_CYCLE_TRACE": str(trace)}, capture_output=True,
                          text=True, timeout=120)
    cycles = trace / "plant_cycles.json"
    assert cycles.is_file(), (proc.stdout[-600:], proc.stderr[-600:])
    advance = json.loads(cycles.read_text())["columns"]["advance"]   # us per cycle
    return advance[0], sorted(advance)[len(advance) // 2]


def test_the_rollout_plants_first_realtime_step_is_not_a_stall(tmp_path):
    from interfaces.can.pacing import fifo_permitted

    if not hasattr(os, "sched_setaffinity") or fifo_permitted(50) is not None:
        pytest.skip("needs SCHED_FIFO (without it a loaded machine's scheduling delay dominates)")
    # two runs: the first step was under 5 ms in two of eight runs here (9-88 ms in the other six)
    for n in range(2):
        first, median = _first_step_us(tmp_path, n)
        assert first <= MAX_FIRST_STEP_US, (
            f"the plant's first realtime model step took {first} us (median {median} us): "
            f"about {first // 1000} late ticks at the start of every realtime roll-out run")
