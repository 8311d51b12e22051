"""Review 15 (issue 15, `hil export --mcap`: "stamped in simulated time from the run's start"):
in a realtime run the MAVLink channels are stamped by the tlog's wall clock less its *first
packet's* stamp, so the fsw's first cycle lands at 0 s. But a realtime fsw starts cycling only
after it has timed 10 TICK arrivals and frozen its GC (fsw/node.py ``PHASE_PROBE_TICKS``): its
first cycle is at plant tick ``ticks_before_first_ack`` - 1 or later (16-265 ticks per run in
the README; 24-105 in the runs of this review). In Foxglove every MAVLink message then sits that many ms before the
plant's /timeseries and /can frames of the same moment. Reproduction: `hil run
rv_roll_const_q --mode realtime --duration 0.3 --out R; hil export R --mcap R.mcap`: the
first /mavlink/ message at 0 ns, the plant's ``ticks_before_first_ack`` 24.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_realtime_mavlink_is_stamped_on_the_plants_clock(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                           "--duration", "0.3", "--no-plots", "--mavlink", f"udpout:127.0.0.1:{_free_udp_port()}",
                           "--out", str(run)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr
    start = json.loads((run / "plant_stats.json").read_text())["ticks_before_first_ack"]
    assert start >= 10   # premise: the fsw times 10 TICKs before its first cycle
    out = tmp_path / "run.mcap"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "export", str(run), "--mcap", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out, "rb") as fh:
        first = min(m.log_time for _, c, m in make_reader(fh).iter_messages() if c.topic.startswith("/mavlink/"))
    # the fsw's first cycle (its first packet) came after plant tick start - 2 at the earliest (1 ms a tick)
    assert first >= (start - 2) * 1_000_000, f"first MAVLink message at {first} ns; the fsw began near tick {start}"
