"""``hil run --mode realtime`` at SCHED_FIFO pins the fsw and the plant to different CPUs
(README "Benchmarks", realtime; tools/run_cmd.py ``_realtime_args``: the fsw on the first CPU
this process may use, the plant on the second; interfaces/can/pacing.py ``enter_realtime``).

Checked on the two live processes of a short realtime run, as the kernel sees them
(``os.sched_getaffinity`` and ``os.sched_getscheduler`` of each pid, found by their command
line among the run's children): each on one CPU, not the same one, both SCHED_FIFO.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _children(pid: int) -> dict[str, int]:
    """{'fsw': pid, 'plant': pid} of the processes whose parent is ``pid`` (from /proc)."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) != pid:
            continue
        if b"fsw.main" in cmd:
            out["fsw"] = int(entry.name)
        elif b"plant_sim.main" in cmd:
            out["plant"] = int(entry.name)
    return out


def test_the_fsw_and_the_plant_run_pinned_to_different_cpus(tmp_path):
    from interfaces.can.pacing import fifo_permitted

    if not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2 or fifo_permitted(50) is not None:
        pytest.skip("needs two CPUs and SCHED_FIFO (without it neither side is pinned)")
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                            "--duration", "3", "--mavlink", "none", "--no-plots", "--out", str(tmp_path / "run")],
                           cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen = None
    try:
        until = time.monotonic() + 60
        while run.poll() is None and time.monotonic() < until:
            procs = _children(run.pid)
            try:
                now = {side: (os.sched_getaffinity(pid), os.sched_getscheduler(pid)) for side, pid in procs.items()}
            except OSError:   # one just ended
                now = {}
            # both in their loops: each pinned to one CPU at SCHED_FIFO (enter_realtime sets the
            # two one after the other: before it, every CPU at normal priority)
            if len(now) == 2:
                seen = now
                if all(len(cpus) == 1 and policy == os.SCHED_FIFO for cpus, policy in now.values()):
                    break
            time.sleep(0.05)
    finally:
        run.terminate()
        run.wait(30)
    assert seen is not None, "the run's two processes were never seen"
    assert all(len(cpus) == 1 and policy == os.SCHED_FIFO for cpus, policy in seen.values()), (
        f"never both pinned to one CPU at SCHED_FIFO; last seen {seen}")
    assert seen["fsw"][0] != seen["plant"][0], seen
