"""Executive.run_tick is integer-only and allocation-free (tracer, static check, tracemalloc),
with integer tasks at several rates and offsets, deadline misses and a rate change between
ticks; the zip over two lists it used to make every tick is what the tracer refused."""

from __future__ import annotations

from fsw.executive import Executive, RateGroup
from tests.stepcheck import assert_no_new_objects, step_violations, trace_calls


class Counter:
    """An integer task: counts its runs and sums the ticks it ran at."""

    __slots__ = ("runs", "acc")

    def __init__(self) -> None:
        self.runs = 0
        self.acc = 0

    def task(self, tick: int) -> None:
        self.runs += 1
        self.acc += tick


def make():
    a, b, c = Counter(), Counter(), Counter()
    ex = Executive([RateGroup("fast", a.task, 1, budget_us=0),      # every run a deadline miss
                    RateGroup("ten", b.task, 10, 3),
                    RateGroup("slow", c.task, 100, 0, budget_us=5000)],
                   between_ticks=None)
    return ex, (a, b, c)


TICKS = [(k,) for k in range(1000, 1400)]


def test_run_tick_is_integer_only_and_constructs_nothing():
    ex, tasks = make()
    rec = trace_calls(ex.run_tick, TICKS[:200])
    ex.set_divisor("ten", 20)                        # a rate change between ticks
    trace_calls(ex.run_tick, TICKS[200:], record=rec)
    assert rec.violations == []
    assert rec.functions == {"Executive.run_tick", "Counter.task"}
    assert step_violations(Executive.run_tick, {"modulo"}) == []
    assert tasks[1].runs == 20 + 10 and ex.groups[0].misses == 400


def test_run_tick_leaves_no_object():
    ex, tasks = make()
    assert_no_new_objects(ex.run_tick, TICKS[100:], [ex, *tasks], warmup=TICKS[:100])
    assert tasks[2].runs == 4


def test_the_old_run_tick_is_refused():
    """The loop it replaced, ``for g, budget in zip(self.groups, self._budget_ns)``."""
    class Old(Executive):
        def run_tick(self, tick):
            total = 0
            for g, budget in zip(self.groups, [g.budget_ns for g in self.groups]):
                if tick % g.divisor == g.offset:
                    g.task(tick)
                    total += budget
            return total
    ex = Old(make()[0].groups)
    v = trace_calls(ex.run_tick, TICKS[:3]).violations
    assert any("class zip" in x for x in v) and any("LIST_APPEND" in x or "BUILD_LIST" in x for x in v)
