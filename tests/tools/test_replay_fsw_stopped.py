"""``hil replay`` of a run whose fsw was killed by a signal (tools/replay_cmd.py ``_fsw_end``).

SIGKILL leaves no ``fsw_stats.json`` and may come from outside (the OOM killer, an operator, a
supervisor): no death of the law is recorded, so the tick it was killed in is not held against
the build (review 15e: a build replayed against its own SIGKILL'd run was told DIFFERENT), and
the result says the cause is not known. Another signal (SIGSEGV, SIGABRT: the process's own fault)
is a death: the tick is replayed, and a build that answers it is DIFFERENT there.

The run directory is the stored rv_roll reference cut as a killed run leaves it: the can.log
through the plant's frames of tick 200 (its TICK last, tests/data/
replay/rv_roll), no fsw_stats.json, the summary's failure as
tools/run_cmd.py ``_died`` writes it.
"""

from __future__ import annotations

import json
import shutil

import pytest

from tests.tools.patched_tree import ROOT, replay

FIXTURE = ROOT / "tests" / "data" / "replay" / "rv_roll"
KILL_TICK = 200   #: [C] chosen: mid-run of the 400-tick reference
TICK_ID = 0x100   #: the TICK frame's id (interfaces/can/rv_roll.dbc: BO_ 256 TICK)


def _killed(tmp_path, signum: int):
    run = tmp_path / "killed"
    shutil.copytree(FIXTURE, run)
    lines = (FIXTURE / "can.log").read_text().splitlines(keepends=True)
    ticks = [i for i, line in enumerate(lines) if line.split()[2].startswith(f"{TICK_ID:03X}#")]
    assert int.from_bytes(bytes.fromhex(lines[ticks[KILL_TICK]].split("#")[1].split()[0])[2:6], "little") == KILL_TICK
    (run / "can.log").write_text("".join(lines[:ticks[KILL_TICK] + 1]))   # through tick KILL_TICK's TICK
    (run / "fsw_stats.json").unlink()
    summary = json.loads((run / "summary.json").read_text())
    summary["failure"] = f"flight software was killed by signal {signum} near tick {KILL_TICK}"
    (run / "summary.json").write_text(json.dumps(summary))
    return run


def test_a_run_whose_fsw_was_sigkilled_replays_identical_and_says_the_cause_is_not_known(tmp_path):
    proc = replay(_killed(tmp_path, 9))
    assert proc.returncode == 0 and "identical" in proc.stdout, proc.stdout + proc.stderr
    assert "SIGKILL" in proc.stdout and "cannot say" in proc.stdout, proc.stdout
    assert f"{KILL_TICK} ticks" in proc.stdout   # ticks 0-199 compared, tick 200 not


@pytest.mark.parametrize("signum", [11])   # SIGSEGV: the process's own fault
def test_a_run_whose_fsw_died_of_another_signal_is_a_death(tmp_path, signum):
    proc = replay(_killed(tmp_path, signum))
    assert proc.returncode == 1 and f"first at tick {KILL_TICK} " in proc.stdout, proc.stdout + proc.stderr
