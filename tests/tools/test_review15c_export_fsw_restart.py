"""Review 15c (issue 15, "hil export RUN_DIR --mcap OUT.mcap: the timeseries, the CAN frames ...
and the MAVLink stream in one MCAP file"): a run with a planned fsw restart loses the new fsw's
MAVLink stream in the export.

``hil run`` gives the restarted fsw its own tlog, ``telemetry-restart1.tlog`` (``tools/run_cmd.py``
``_restarted_cmd``: "the first process's log is kept"); ``tools/export_cmd.py`` reads
``telemetry.tlog`` alone. Reproduced (rv_roll_const_q, 1.2 s, restart at 0.6 s, a PARAM_SET at
0.9 s acknowledged by the new fsw):

    hil export R --mcap R.mcap  ->  "wrote R.mcap: 6337 messages on 11 channels (timeseries.csv
                                     1200, can.log 4922, telemetry.tlog 215)"

while ``telemetry-restart1.tlog`` (7,361 bytes, the run's second half: its HEARTBEATs, ATTITUDE,
the PARAM_VALUE of the change) is not in the file: in Foxglove the telemetry stops at the restart
while /timeseries and /can go on. Here: 0.6 s, restart at 0.3 s; the MAVLink messages of the
export must reach past the restart (the telemetry group sends ATTITUDE at 50 Hz: every 20 ms).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RESTART_S, DURATION_S = 0.3, 0.6


def test_export_of_a_run_with_a_planned_fsw_restart_holds_the_new_fsws_telemetry(tmp_path):
    from mcap.reader import make_reader

    run = tmp_path / "run"
    # udpout to a port nobody reads: the fsw still writes every packet it sends to its tlog
    flown = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration",
                            str(DURATION_S), "--mavlink", "udpout:127.0.0.1:9", "--no-plots", "--out", str(run),
                            "--set", f"fault.fsw_restart_s={RESTART_S}"], cwd=ROOT, capture_output=True,
                           text=True, timeout=120)
    assert (run / "telemetry-restart1.tlog").is_file(), (flown.stdout[-600:], flown.stderr[-600:])
    out = tmp_path / "run.mcap"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "export", str(run), "--mcap", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-600:]
    with open(out, "rb") as fh:
        stamps = [m.log_time for _, c, m in make_reader(fh).iter_messages() if c.topic.startswith("/mavlink/")]
    assert stamps, "setup: no MAVLink message exported at all"
    # the last ATTITUDE of the run comes within 20 ms of its end; allow 100 ms
    assert max(stamps) * 1e-9 > DURATION_S - 0.1, (
        f"the export's MAVLink stream ends at {max(stamps) * 1e-9:.3f} s; the fsw restarted at {RESTART_S} s "
        f"and the run went on to {DURATION_S} s")
