"""Review 15b (issue 15, the realtime aim called blocked by the machine): what
`bench/wakeup_latency.py`'s "spin" pass measures at SCHED_FIFO.

The script's docstring: "spin: a busy loop that reads the clock and nothing else
(hwlatdetect-style); a gap between two reads is time the CPU ran something else, or the virtual
CPU did not run at all. At SCHED_FIFO on a CPU of its own, gaps of milliseconds are the
hypervisor's." But a SCHED_FIFO task that never sleeps is stopped by the kernel's real-time
throttling (``/proc/sys/kernel/sched_rt_runtime_us`` 950000 of ``sched_rt_period_us`` 1000000
here: 50 ms of every second given back to normal tasks). hwlatdetect avoids exactly this by
sampling in windows shorter than the throttle budget. Measured on this VM (a 3 s SCHED_FIFO
clock-read spin on CPU 1): gaps over 20 ms at 0.953 s (47.0 ms), 1.953 s (46.9 ms), 2.949 s
(51.0 ms), one a second; `python bench/wakeup_latency.py --seconds 4`: SCHED_FIFO spin "longest
49699 us, 382.3 ms lost in all", of which about 200 ms is the throttle. With the default 30 s
the pass reports ~30 such gaps, ~1.5 s "lost", as the hypervisor's.

Oracle: the kernel's throttle settings (a spin longer than the RT runtime budget at SCHED_FIFO
must lose ``period - runtime`` once a period) against the script's figure: a 1.3 s pass at
SCHED_FIFO must not report a gap of 40 ms or more (the throttle's ~50 ms; the hypervisor's stalls
seen on this VM in 20 min of probing were at most 29 ms).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

_PROBE = """
import os, sys
sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[1] + "/bench")
from wakeup_latency import spin_gaps_us
os.sched_setaffinity(0, {os.cpu_count() - 1})
os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
reads, gaps = spin_gaps_us(1.3)
print(max(gaps) if gaps else 0.0)
"""


def _rt_throttle_us() -> tuple[int, int] | None:
    try:
        runtime = int(Path("/proc/sys/kernel/sched_rt_runtime_us").read_text())
        period = int(Path("/proc/sys/kernel/sched_rt_period_us").read_text())
    except (OSError, ValueError):
        return None
    return (runtime, period) if 0 <= runtime < period else None


def test_spin_pass_at_sched_fifo_does_not_report_the_kernels_rt_throttle_as_a_stall():
    throttle = _rt_throttle_us()
    if throttle is None:
        pytest.skip("no real-time throttling on this kernel")
    if not hasattr(os, "sched_setscheduler"):
        pytest.skip("no SCHED_FIFO here")
    runtime_us, _ = throttle
    assert runtime_us < 1.3e6  # the probe spins longer than the budget: the throttle must strike
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(ROOT)], capture_output=True, text=True, timeout=60)
    if proc.returncode != 0 and "PermissionError" in proc.stderr:
        pytest.skip("SCHED_FIFO not permitted")
    assert proc.returncode == 0, proc.stderr[-600:]
    longest_us = float(proc.stdout.split()[-1])
    assert longest_us < 40_000, (f"the SCHED_FIFO spin pass reports a {longest_us:.0f} us gap: the kernel's RT "
                                 f"throttle ({throttle[1] - throttle[0]} us of every {throttle[1]} us), not the "
                                 f"hypervisor")
