"""A ``--bus`` row's ``hil run`` dies with the worker that started it (review 11c hole 4).

tools/campaign/execute.py starts ``hil run`` with ``HIL_PARENT_PID`` (interfaces/lifecycle.py):
``hil run`` then asks the kernel for SIGTERM when its parent dies and stops its fsw and plant,
instead of flying the row on beside Dask's retry of it. Here a stand-in worker (a Python process)
starts a 30 s ``hil run`` as execute.py does and is SIGKILLed once the run flies: the ``hil run``
and its two nodes must be gone within 10 s (they stop in well under a second on SIGTERM; the
run itself had 30 s to go).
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

ROOT = Path(__file__).resolve().parents[3]
WORKER = """
import os, subprocess, sys, time
from interfaces.lifecycle import parent_env
out = sys.argv[1]
subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--set", "run.duration_s=30",
                  "--out", out, "--mavlink", "none", "--no-plots"], env=dict(os.environ, **parent_env()),
                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(600)
"""


@pytest.mark.slow
def test_hil_run_and_its_nodes_die_with_the_worker(tmp_path):
    worker = subprocess.Popen([sys.executable, "-c", WORKER, str(tmp_path / "run")], cwd=ROOT)
    try:
        t0 = time.monotonic()
        while len(family := psutil.Process(worker.pid).children(recursive=True)) < 3:  # hil run, fsw, plant
            assert time.monotonic() - t0 < 60, "hil run did not start its nodes"
            time.sleep(0.1)
        time.sleep(0.5)
        os.kill(worker.pid, signal.SIGKILL)
        worker.wait()
        gone, alive = psutil.wait_procs(family, timeout=10)
        assert not alive, f"left flying after their worker died: {[p.cmdline()[:4] for p in alive]}"
    finally:
        if worker.poll() is None:
            worker.kill()
