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
import subprocess
import sys

from fsw.param_journal import read as read_journal
from tests.tools.param_in_flight import ROOT, fly_with_param_set


def test_a_change_made_before_a_planned_restart_replays_identical(tmp_path):
    run_dir = tmp_path / "run"
    # after 0.5 s of simulated time (ATTITUDE time_boot_ms), before the restart at 3.0 s
    fly_with_param_set(["rv_roll_const_q", "--duration", "4", "--set", "fault.fsw_restart_s=3.0"], run_dir,
                       "CTRL_PD", 27.0, after_ms=500)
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
