"""Review 15c (issue 15, "hil replay": identical for the same build): a run with an in-flight
PARAM_SET before a planned fsw restart replays DIFFERENT against its own build, with no word why.

The README ("Replay and export", and "Not done yet") knows it: "an in-flight change made before
the restart is not recorded (the killed fsw wrote no stats), so such a run replays DIFFERENT
before it". The verdict is still the one for a changed law (exit 1, "DIFFERENT in N ticks"),
on the same build, and the result line says nothing of a lost change: the user cannot tell it
from a regression. The change is on record: the first fsw's ``telemetry.tlog`` holds its
PARAM_VALUE answer (stamped with the simulated time in lockstep), so replay can know it happened.

Reproduced (rv_roll_const_q, restart at 0.4 s, ``hil monitor --set-param CTRL_PD=21`` at 0.1 s):

    hil replay R  ->  "... [1 fsw restart replayed]: DIFFERENT in 369 ticks; first at tick 121
                       (0.121 s): VALVE_CMD.VALVE: recorded -1, replayed 0", exit 1

(At 25 rad/s, the default pd, the first firing is at tick 245; at 21 rad/s it comes a few ticks
after the change: tick 121 by hand, 115 in this test.)
Acceptable outcomes, as review 15b asked of the in-flight change without a restart: identical
(exit 0), or a one-line refusal (exit 2) naming the parameter change; not a bare DIFFERENT.
"""

from __future__ import annotations

import subprocess
import sys

from tests.tools.param_in_flight import ROOT, fly_with_param_set


def test_a_change_before_a_planned_restart_is_not_a_bare_regression_verdict(tmp_path):
    run_dir = tmp_path / "run"
    # at 0.1 s of simulated time (ATTITUDE time_boot_ms, lockstep), before the restart at 0.4 s
    # and before the default pd's first firing (tick 245), set pd = 21 rad/s (fires at tick 121)
    fly_with_param_set(["rv_roll_const_q", "--duration", "0.6", "--set", "fault.fsw_restart_s=0.4"], run_dir,
                       "CTRL_PD", 21.0, after_ms=100, before_ms=300)
    replay = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(run_dir)], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    said = replay.stdout + replay.stderr
    assert "restart" in said, said[-800:]   # setup: the restart was recorded and replayed
    assert "Traceback" not in said, said[-800:]
    assert replay.returncode == 0 or (replay.returncode == 2 and "param" in said.lower()), said[-800:]
