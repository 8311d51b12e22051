"""``hil replay`` of a run changed in flight and then restarted (issue 15, "hil replay ...
identical for the same build (bit-exact)"; README "Replay and export").

The run: ``rv_roll_const_q`` with a planned fsw restart at 3.0 s (``fault.fsw_restart_s``: the
fsw is SIGKILLed, a new one rejoins) and ``CTRL_PD`` set 25 -> 27 rad/s over MAVLink after 0.5 s,
before the restart. The killed fsw writes no ``fsw_stats.json``, so before the parameter journal
(``fsw_params.jsonl``, fsw/param_journal.py) the change was known nowhere and the replay flew the
first fsw at 25 rad/s: DIFFERENT from the first firing after the change (exit 1) against its own
build. With the journal the first replayed fsw takes the change at its tick and the second
starts from the run's start values, as the run's did: identical, exit 0.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

from fsw.param_journal import read as read_journal

ROOT = Path(__file__).resolve().parents[2]


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _fly_changed_then_restarted(run_dir: Path) -> None:
    from pymavlink import mavutil

    port = _free_udp_port()
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "4",
                            "--set", "fault.fsw_restart_s=3.0", "--mavlink", f"udpout:127.0.0.1:{port}",
                            "--out", str(run_dir), "--no-plots"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    link = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    acked = False
    try:
        deadline = time.monotonic() + 60
        while not acked and time.monotonic() < deadline and run.poll() is None:
            msg = link.recv_match(blocking=True, timeout=0.2)
            if msg is None:
                continue
            kind = msg.get_type()
            if kind == "ATTITUDE" and msg.time_boot_ms >= 500:
                link.mav.param_set_send(1, 1, b"CTRL_PD", 27.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            elif kind == "PARAM_VALUE" and msg.param_id == "CTRL_PD" and abs(msg.param_value - 27.0) < 1e-6:
                acked = True
        out = run.communicate(timeout=120)[0]
    finally:
        link.close()
        if run.poll() is None:
            run.kill()
            run.wait()
    assert acked, "setup: the fsw never took CTRL_PD = 27 in flight"
    assert run.returncode == 0, out[-800:]


def test_a_change_made_before_a_planned_restart_replays_identical(tmp_path):
    run_dir = tmp_path / "run"
    _fly_changed_then_restarted(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["faults_injected"]["fsw_restarts"] == 1, summary["faults_injected"]
    processes = read_journal(run_dir / "fsw_params.jsonl")
    # setup: two fsw processes, the change made by the first (before the 3.0 s restart, tick 3000)
    assert len(processes) == 2, processes
    (start0, changes0), (start1, changes1) = processes
    assert start0["CTRL_PD"] == 25.0 and start1["CTRL_PD"] == 25.0   # scenario value, both starts
    assert [(v["CTRL_PD"]) for _, v in changes0] == [27.0] and 500 <= changes0[0][0] < 3000, changes0
    assert changes1 == []
    replay = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(run_dir)], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    said = replay.stdout + replay.stderr
    assert replay.returncode == 0, said[-800:]
    assert "identical to the recording" in said and "1 in-flight parameter changes replayed" in said, said
    assert "1 fsw restart replayed" in said, said
