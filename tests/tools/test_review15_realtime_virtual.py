"""Review 15 (issue 15, "Real time that holds"): `hil run --mode realtime --can virtual` runs the
single-process path as fast as it can (1 s simulated in 0.25 s wall, "3.97x real time"), with no
pacing, no cycle lateness (``fsw_jitter_us`` null), no ACK-miss counting and no lockstep
``wire_clean`` criterion either, yet its summary says ``"mode": "realtime"`` and it PASSES; a
``max_deadline_miss_fraction`` criterion would be judged on a run that never ran in real time.
Either the combination is refused (exit 2, one line, nothing started) or the run is paced on
the wall clock. Reproduction: `hil run rv_roll_const_q --mode realtime --can virtual --duration 1
--no-plots --mavlink none --out R` -> "1.00 s simulated in 0.25 s wall (3.97x real time)".
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_realtime_over_the_virtual_bus_is_refused_or_paced(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                           "--can", "virtual", "--duration", "0.5", "--no-plots", "--mavlink", "none",
                           "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    if proc.returncode == 2:
        assert proc.stderr.count("\n") == 1 and not out.exists(), proc.stderr
        return
    s = json.loads((out / "summary.json").read_text())
    assert s["mode"] == "realtime"
    # paced at 1 kHz: 500 ticks take at least 0.5 s of wall time (the wall time includes start-up,
    # so this bound is generous), and the cycle lateness is recorded
    assert s["wall_time_s"] >= 0.5 and s["fsw_jitter_us"] is not None, \
        (s["wall_time_s"], s["fsw_jitter_us"], proc.stdout)
