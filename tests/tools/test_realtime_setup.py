"""Realtime set-up (interfaces/can/pacing.py) and ``hil run --rt-priority`` (tools/run_cmd.py).

Pacing (the wait for each deadline): tests/interfaces/realtime/test_wait_for.py. Set-up after
start-up: GC frozen and off for the loop, on again after; a refused SCHED_FIFO (no CAP_SYS_NICE) is a one-line notice, never an exception. The option is
refused with a one-line usage error (exit 2, before any directory is made) outside realtime
mode and outside SCHED_FIFO's 1-99.
"""

from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest

from interfaces.can import pacing

ROOT = Path(__file__).resolve().parents[2]


def test_gc_is_frozen_and_off_in_the_loop_and_back_on_after():
    assert gc.isenabled()
    try:
        notices = pacing.enter_realtime()
        assert notices == [] and not gc.isenabled() and gc.get_freeze_count() > 0
    finally:
        pacing.leave_realtime()
        gc.unfreeze()
    assert gc.isenabled()


def test_refused_fifo_is_a_notice_not_an_error(monkeypatch):
    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    try:
        notices = pacing.enter_realtime(rt_priority=30)
    finally:
        pacing.leave_realtime()
        gc.unfreeze()
    assert len(notices) == 1 and "SCHED_FIFO priority 30 refused" in notices[0] and "\n" not in notices[0]
    assert pacing.fifo_permitted(30) == "Operation not permitted"


def test_fifo_check_leaves_the_policy_as_it_was():
    before = os.sched_getscheduler(0)
    pacing.fifo_permitted(10)
    assert os.sched_getscheduler(0) == before


@pytest.mark.parametrize("extra,why", [(["--rt-priority", "10"], "only with --mode realtime"),
                                       (["--mode", "realtime", "--rt-priority", "-1"], "must be 1-99"),
                                       (["--mode", "realtime", "--rt-priority", "100"], "must be 1-99")])
def test_rt_priority_usage_errors(extra, why, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mavlink", "none",
                           "--out", str(tmp_path / "run"), *extra], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and why in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert not (tmp_path / "run").exists()


def test_deadline_miss_fraction_criterion():
    from tools.summary import deadline_criterion
    # 5 misses in 5000 cycles = 0.1 %: holds at the bound, fails at a tighter one
    rt = {"mode": "realtime"}
    assert deadline_criterion({**rt, "deadline_miss_fraction": 5 / 5000}, 0.001)["ok"]
    assert not deadline_criterion({**rt, "deadline_miss_fraction": 5 / 5000}, 0.0005)["ok"]
    assert not deadline_criterion({**rt, "deadline_miss_fraction": None}, 1.0)["ok"]  # not reported: fails


def test_deadline_miss_fraction_is_not_judged_off_the_wall_clock():
    # lockstep / in process (no "mode": a campaign row): wall-clock overruns are not the flight's
    from tools.summary import deadline_criterion
    for summary in ({"mode": "lockstep", "deadline_miss_fraction": 0.5}, {"deadline_miss_fraction": 0.5}):
        c = deadline_criterion(summary, 0.001)
        assert c["ok"] and c["judged"] is False and "not judged" in c["note"], c


def test_a_campaign_cannot_ask_for_the_deadline_criterion_in_its_run_criteria(tmp_path, capsys):
    # README (deadline criterion): campaign rows fly lockstep in process, where it is not judged;
    # a campaign's own [run_criteria] naming it is refused before anything flies (exit 2, one line)
    from tools import cli
    path = tmp_path / "c.toml"
    path.write_text('[campaign]\nscenario = "rv_roll_const_q"\nruns = 1\nset = { "run.duration_s" = 0.1 }\n'
                    '[run_criteria]\nmax_deadline_miss_fraction = 0.001\n')
    assert cli.main(["campaign", str(path), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "does not report 'max_deadline_miss_fraction'" in err, err
