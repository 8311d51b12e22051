"""Review 15b (issue 15, "hil replay"): a run whose parameter was changed in flight.

The issue: replay "compare[s] its commands frame by frame with the recording: identical for the
same build (bit-exact) ... exit 0 when identical, 1 when not. This is the regression check a team
runs on every change". The README ("Telemetry and hil monitor", "Parameters in flight") offers
`hil monitor --set-param CTRL_PD=26` on a running vehicle; in lockstep the change is applied
between ticks at a recorded simulated time (telemetry.tlog holds the PARAM_SET, sim-time
stamped).

Hole: `hil replay` flies the parameters `fsw_stats.json` holds, which are the values at the END
of the run (``app.stats()["params"] = self.params.values()``), from tick 0, and it does not know
a value was set mid-run. So the same build, replayed against its own recording, is reported
DIFFERENT (exit 1), a false regression. Reproduced by hand:

    hil run rv_roll_const_q --duration 6 --mavlink udpout:127.0.0.1:24551 --out R &
    sleep 2.5; hil monitor --url udpin:127.0.0.1:24551 --set-param CTRL_PD=27
    hil replay R   ->  "DIFFERENT in 1298 ticks; first at tick 245 (0.245 s):
                        VALVE_CMD.VALVE: recorded -1, replayed 0", exit 1

(Tick 245 is where the recorded run, still at pd = 25 rad/s, first fired; the replay flies 27
from tick 0.) Acceptable outcomes: identical (the change replayed at its tick), or a one-line
refusal (exit 2) that names the in-flight parameter change; not a "DIFFERENT" verdict on the
build.
"""

from __future__ import annotations

import subprocess
import sys

from tests.tools.param_in_flight import ROOT, fly_with_param_set


def test_replay_of_a_run_with_an_in_flight_parameter_change_is_not_a_false_regression(tmp_path):
    run_dir = tmp_path / "run"
    # after 0.5 s of simulated time (the fsw's ATTITUDE time_boot_ms, lockstep: sim time) and
    # so after the recorded run's first firing at pd = 25 rad/s (tick 245), set pd = 27 rad/s
    fly_with_param_set(["rv_roll_const_q", "--duration", "3"], run_dir, "CTRL_PD", 27.0, after_ms=500)
    replay = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(run_dir)], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    said = replay.stdout + replay.stderr
    assert "Traceback" not in said, said[-800:]
    # the same build against its own recording: identical, or refused naming the change; never
    # "DIFFERENT" (exit 1), which is the verdict on a changed law
    assert replay.returncode == 0 or (replay.returncode == 2 and "param" in said.lower()), said[-800:]
