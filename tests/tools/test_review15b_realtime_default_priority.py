"""Review 15b (issue 15, "Real time that holds"): real-time priority is never taken by default.

The issue: pace with ... "and real-time priority (`os.sched_setscheduler` SCHED_FIFO) when the
user has the right, with a one-line notice when not. `hil run --mode realtime --rt-priority N`
makes the choice explicit." So SCHED_FIFO is part of the realtime mode whenever it is permitted,
and the option names the priority. ``tools/run_cmd.py`` ``_realtime_args`` asks for SCHED_FIFO
only when ``--rt-priority`` is given: `hil run --mode realtime` by a user who has the right (root
here) runs both processes at normal priority, which the README's own figures call "no real-time
mode at all" (60 s on a nearly quiet machine: 4.9 % deadline misses at normal priority against
0.44 % at SCHED_FIFO 50; Not done yet, issue 15).

Observed from outside: the fsw process of a `hil run --mode realtime` run, polled with
``os.sched_getscheduler`` while it runs, never shows SCHED_FIFO. (Skipped where SCHED_FIFO is
not permitted: then normal priority and a one-line notice are right.)
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from interfaces.can.pacing import fifo_permitted

ROOT = Path(__file__).resolve().parents[2]


def _pids_with(marker: str) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            cmd = (Path("/proc") / entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"fsw.main" in cmd and any(marker.encode() in part for part in cmd):
            out.append(int(entry))
    return out


def test_realtime_mode_takes_sched_fifo_when_permitted(tmp_path):
    if not hasattr(os, "sched_getscheduler") or fifo_permitted(1) is not None:
        pytest.skip("SCHED_FIFO not permitted here: normal priority with a notice is right")
    out = tmp_path / "rt"
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                            "--duration", "2", "--mavlink", "none", "--no-plots", "--out", str(out)],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = set()
    try:
        while run.poll() is None:
            for pid in _pids_with(str(out)):
                try:
                    seen.add(os.sched_getscheduler(pid))
                except OSError:
                    pass
            time.sleep(0.05)
        said = run.communicate(timeout=60)[0]
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert seen, "setup: the run's fsw process was never seen"
    assert os.SCHED_FIFO in seen, (f"the realtime fsw ran only at policies {sorted(seen)} (SCHED_OTHER = "
                                   f"{os.SCHED_OTHER}) though SCHED_FIFO was permitted; {said[-300:]}")
