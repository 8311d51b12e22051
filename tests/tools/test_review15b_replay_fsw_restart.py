"""Review 15b (issue 15, "hil replay ... identical for the same build (bit-exact)"): a run with a
planned fsw restart.

`fault.fsw_restart_s` (lockstep, two processes; README "Fault kinds and fault campaigns") kills
the fsw before that tick and starts a new one, which rejoins with a fresh state (E2E alive
counters from 0, laws from init). Its CAN log records both fsw processes' frames. `hil replay`
feeds the whole recording to ONE fresh fsw, so from the restart tick on the replayed frames are
the old process's continuation, not the new process's: the same build is reported DIFFERENT,
exit 1. Reproduced:

    hil run rv_roll_const_q --duration 0.6 --mavlink none --no-plots --out R --set fault.fsw_restart_s=0.3
    hil replay R  ->  "DIFFERENT in 300 ticks; first at tick 300 (0.300 s):
                       VALVE_CMD.CRC: recorded 85, replayed 187
                       VALVE_CMD.ALIVE: recorded 1, replayed 13"

(ALIVE 1 is the new process's second frame; 13 the old one's count going on.) Acceptable: the
restart replayed at its tick (identical, exit 0), or a one-line refusal (exit 2) that says a
restarted run cannot be replayed; not a "DIFFERENT" verdict on the build.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _hil(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_replay_of_a_run_with_a_planned_fsw_restart_is_not_a_false_regression(tmp_path):
    out = tmp_path / "run"
    run = _hil("run", "rv_roll_const_q", "--duration", "0.6", "--mavlink", "none", "--no-plots", "--out", str(out),
               "--set", "fault.fsw_restart_s=0.3")
    assert run.returncode == 0, run.stdout[-800:]
    replay = _hil("replay", str(out))
    said = replay.stdout + replay.stderr
    assert "Traceback" not in said, said[-800:]
    assert replay.returncode == 0 or (replay.returncode == 2 and "restart" in said.lower()), said[-800:]
