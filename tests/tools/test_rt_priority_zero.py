"""``hil run --mode realtime --rt-priority 0``: normal priority, asked for explicitly now that
SCHED_FIFO 50 is the default where permitted (``tools/run_cmd.py`` ``DEFAULT_RT_PRIORITY``;
the default itself: ``test_review15b_realtime_default_priority.py``)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _fsw_policies(marker: str) -> set[int]:
    seen = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            cmd = (Path("/proc") / entry / "cmdline").read_bytes().split(b"\0")
            if b"fsw.main" in cmd and any(marker.encode() in part for part in cmd):
                seen.add(os.sched_getscheduler(int(entry)))
        except OSError:
            pass
    return seen


def test_rt_priority_zero_runs_at_normal_priority(tmp_path):
    if not hasattr(os, "sched_getscheduler"):
        pytest.skip("no scheduling policies here")
    out = tmp_path / "rt0"
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                            "--rt-priority", "0", "--duration", "1", "--mavlink", "none", "--no-plots", "--out",
                            str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = set()
    try:
        while run.poll() is None:
            seen |= _fsw_policies(str(out))
            time.sleep(0.05)
        said = run.communicate(timeout=60)[0]
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert seen, "setup: the run's fsw process was never seen"
    assert seen == {os.SCHED_OTHER}, (sorted(seen), said[-300:])
    assert "SCHED_FIFO not permitted" not in said  # 0 asks for nothing: no notice
