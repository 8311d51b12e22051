"""Review 11c: a worker killed in a ``--bus`` campaign leaves its run's temporary directory (and hil run) behind.

Issue 11: "killing the campaign, or a worker, loses no finished run and repeats none", and run
artifacts "only for failed or selected runs (keep disk bounded)". In ``--bus`` mode the worker
flies a row as a ``hil run`` subprocess in a ``hilcampaign-RUN_ID-*`` temporary directory, which
the worker removes when the run returns (``tools/campaign/execute.py``). ``hil run``'s
supervisor does not die with its parent (only its fsw and plant die with it:
``interfaces/lifecycle.py``), so when the worker is SIGKILLed the orphaned ``hil run`` flies
on beside Dask's retry of the same row (the row flown twice at once on the same cores; 0.5 s
after the kill it was still alive in 2 of 3 tries here, the third died at once, presumably on
writing to its closed stderr pipe: not asserted, it is racy), and its temporary directory is
never removed (asserted: every try). Reproduced on 398f724 (1 worker,
3 runs of 3 s, worker killed 1 s into a run): the campaign ended rc 0 with every row once,
and ``hilcampaign-7357063ed718be2e-*`` stayed in $TMPDIR, the killed run's. The existing test
(tests/tools/campaign/test_campaign_run.py) kills a worker of an in-process campaign only.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from tools.campaign import results

ROOT = Path(__file__).resolve().parents[3]
CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 3.0 }
collect = ["roll_rate_max_rad_s"]
"""


def _hil_runs(pid: int) -> list[psutil.Process]:
    out = []
    for p in psutil.Process(pid).children(recursive=True):
        try:
            cmd = p.cmdline()
        except psutil.Error:
            continue
        if "tools.cli" in cmd and "run" in cmd:
            out.append(p)
    return out


@pytest.mark.slow
def test_a_killed_bus_worker_leaves_no_temporary_directory(tmp_path):
    path = tmp_path / "bus.toml"
    path.write_text(CAMPAIGN)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tools.cli", "campaign", str(path), "--workers", "1", "--bus",
                             "--out", str(out)], cwd=ROOT, env=dict(os.environ, TMPDIR=str(tmp)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while not (runs := _hil_runs(proc.pid)):
            assert proc.poll() is None and time.monotonic() - t0 < 90, proc.communicate()
            time.sleep(0.05)
        victim_run = runs[0]
        worker = victim_run.parent()
        time.sleep(0.3)
        worker.send_signal(signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert len(results.read(out)) == 1                      # the row once (Dask retried it)
    left = sorted(p.name for p in tmp.glob("hilcampaign-*"))
    assert not left, f"temporary run directories left behind: {left}"
