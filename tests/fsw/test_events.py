"""The event log (fsw/events.py): events kept and bounded, STATUSTEXT queued and said by the
telemetry groups, never from inside a control group (issue 9: the INIT -> ACTIVE notice sent
from the 1 kHz group overran its budget on the first tick of every run, HEALTH bit 3)."""

from __future__ import annotations

import inspect

import pytest

from fsw.events import KEPT, QUEUED, EventLog
from tools import scenario
from tools.inprocess import InProcessRun


class Recorder:
    """A telemetry link that records every STATUSTEXT with the app methods on the call stack;
    every other message is accepted and dropped."""

    def __init__(self) -> None:
        self.said: list[tuple[int, str, set[str]]] = []
        self.named: list[tuple[int, str, float]] = []

    def named_value_float(self, ms: int, name: str, value: float) -> None:
        self.named.append((ms, name, value))

    def statustext(self, severity: int, text: str) -> None:
        callers = {f.function for f in inspect.stack()[1:12]}
        self.said.append((severity, text, callers))

    def __getattr__(self, name):
        return lambda *args, **kwargs: None


def test_events_are_kept_bounded_and_queued_in_order():
    rec = Recorder()
    log = EventLog(rec)
    for k in range(KEPT + 5):
        log.record(k, 5, f"e{k}")
    assert len(log.events) == KEPT and log.events[0] == (0, "e0")
    assert len(log.queued) == QUEUED and log.dropped == KEPT + 5 - QUEUED
    log.flush()
    assert [t for _, t, _ in rec.said] == [f"e{k}" for k in range(QUEUED)] and not log.queued
    assert log.stats(first=2) == {"events": [{"tick": 0, "text": "e0"}, {"tick": 1, "text": "e1"}],
                                  "statustext_dropped": KEPT + 5 - QUEUED}


def test_without_telemetry_nothing_is_queued():
    log = EventLog(None)
    log.record(3, 4, "x")
    log.say(6, "y")
    assert log.events == [(3, "x")] and not log.queued and log.dropped == 0


#: per app: a scenario whose first ticks change the mode (mrv: from its IMU loss at 1.0 s), the
#: ticks to fly, and the rate-group tasks that must never send a STATUSTEXT
FAST_TASKS = {"rv_roll_const_q": (60, {"_control"}), "rollout_normal": (60, {"_control", "_guidance"}),
              "spin_2hz": (60, {"_control"}), "mrv_imu_loss": (1150, {"_fast", "_slow", "_guidance"})}


@pytest.mark.parametrize("name", sorted(FAST_TASKS))
def test_statustext_is_sent_by_telemetry_not_by_the_control_groups(name):
    run = InProcessRun(scenario.load(name, {}))
    rec = Recorder()
    run.app.tlm = rec
    run.app.log.tlm = rec
    ticks, fast = FAST_TASKS[name]
    run.run(max_ticks=ticks)
    assert run.app.events, "the mode changed: an event"
    assert rec.said, "and its STATUSTEXT reached the ground station"
    for _, text, callers in rec.said:
        assert not callers & fast, (text, callers & fast)
        assert callers & {"_telemetry", "_heartbeat"}, (text, callers)


def test_deadline_misses_are_said_live_once_a_second():
    """Issue 15: a deadline miss is visible live: the count as NAMED_VALUE_FLOAT dl_miss at every
    heartbeat (ticks 0, 1000, 2000 at 1 kHz), a WARNING STATUSTEXT in the second it grew."""
    run = InProcessRun(scenario.load("rv_roll_const_q", {}))
    rec = Recorder()
    run.app.tlm = rec
    run.app.log.tlm = rec
    for g in run.app.executive.groups:   # no real overrun on a loaded machine: only the ones made here
        g.budget_ns = 10**15
    run.run(max_ticks=500)
    run.app.executive.groups[0].misses += 3      # the control group over its budget 3 times
    run.app.executive.cycle_overruns += 2        # and 2 realtime cycles over their period
    run.run(max_ticks=2001)
    assert [(ms, v) for ms, name, v in rec.named if name == "dl_miss"] == [(0, 0.0), (1000, 5.0), (2000, 5.0)]
    warnings = [t for sev, t, _ in rec.said if t.startswith("deadline")]
    assert warnings == ["deadline: 5 misses in the last second (5 since the start)"]
