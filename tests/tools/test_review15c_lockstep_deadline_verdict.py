"""Review 15c (issue 15, "a deadline miss in realtime mode is visible ... as a scenario criterion
(``max_deadline_miss_fraction``)"; review 15b's fix: "a campaign row judges it by the same code"):
a lockstep run's verdict on that criterion is the machine's load, not the run.

In lockstep the fsw is not paced: its ``deadline_misses`` are rate groups whose wall-clock run
time went over their budget (``fsw/executive.py``: ``time.perf_counter_ns`` around each task; the
rv_roll control group's budget is 200 us). ``tools.summary.scenario_criteria`` judges
``max_deadline_miss_fraction`` on them in every mode, and every campaign row (lockstep, in
process, on a Dask worker sharing its cores) with it. Two bit-identical lockstep runs then get
different verdicts. Reproduced here (load 1.8-2.9, one after the other):

    hil run rollout_normal --duration 3 --mavlink none --no-plots --out A   # twice, A and B
    A: digest_fsw db6206c7..., rate_group_overruns 4, deadline_miss_fraction 0.00133
    B: digest_fsw db6206c7..., rate_group_overruns 1, deadline_miss_fraction 0.00033

so a scenario with ``max_deadline_miss_fraction = 0.001`` fails A and passes B, and a campaign
row and its ``hil campaign refly`` (which compares ``passed``) can disagree on the same flight.
Below, the executive's clock is made deterministic (1 us a reading) and, in one of two
in-process flights of the same row, jumps 1 ms once inside one control-group run (what a
descheduled moment of a loaded machine does). Acceptable: the same flight (same digests) gets
the same verdict, whatever the wall clock did; the criterion then means something only where it
is paced on the wall clock (realtime), as the README already argues for ``--can virtual``.
"""

from __future__ import annotations

import io
import types

import fsw.executive

JUMP_AT_CALL = 200     #: [C] chosen: an end-of-task reading mid-run (2 readings per group run)
JUMP_NS = 1_000_000    #: 1 ms: over the rv_roll control group's 200 us budget (fsw/apps/rv_roll/app.py)


def _fly(monkeypatch, jump: bool):
    from tools import scenario
    from tools.campaign.execute import in_process_summary, judge

    calls = [0]

    def clock() -> int:  # 1 us a reading (no real time: both flights deterministic), + the jump
        calls[0] += 1
        return calls[0] * 1000 + (JUMP_NS if jump and calls[0] >= JUMP_AT_CALL else 0)

    monkeypatch.setattr(fsw.executive, "time", types.SimpleNamespace(perf_counter_ns=clock))
    sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.3"})
    # 1 overrun in 300 ticks is 0.0033: over the 0.001 a realtime scenario might ask for
    sc.criteria["max_deadline_miss_fraction"] = 0.001
    summary = in_process_summary(sc, io.StringIO())
    summary.pop("fsw_events")
    criteria, passed = judge(sc, summary, {})
    return summary, passed


def test_two_identical_lockstep_flights_get_the_same_deadline_verdict(monkeypatch):
    quiet, quiet_passed = _fly(monkeypatch, jump=False)
    preempted, preempted_passed = _fly(monkeypatch, jump=True)
    assert quiet["digest_fsw"] == preempted["digest_fsw"] and quiet["digest_plant"] == preempted["digest_plant"]
    assert preempted["deadline_misses"] >= 1, "setup: the clock jump made no overrun"
    assert quiet["deadline_misses"] == 0
    assert quiet_passed == preempted_passed, (
        f"the same lockstep flight passed={quiet_passed} with a quiet clock and passed={preempted_passed} "
        f"with one 1 ms preemption (deadline_misses {quiet['deadline_misses']} vs {preempted['deadline_misses']})")
