"""Rate groups driven by the base tick: which task runs at which tick, and how long it took.

A rate group is data, as in F Prime's divider sets or ArduPilot's scheduler table: a task, a
divisor of the base tick, an offset and a time budget. :meth:`Executive.run_tick` runs, in table
order, every group due at that tick (``tick % divisor == offset``), measures each with the
monotonic clock and counts budget overruns (deadline misses). Timing never changes what the
tasks compute, so lockstep runs stay bit-exact. After the groups of a tick, ``between_ticks``
(if given) runs outside every group's budget: the app applies parameter changes there.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class RateGroup:
    """One row of the schedule; the statistics are filled in by the executive."""

    name: str
    task: Callable[[int], None]
    divisor: int
    offset: int = 0
    budget_us: int = 500
    runs: int = 0
    misses: int = 0
    total_ns: int = 0
    max_ns: int = 0
    last_ns: int = 0
    budget_ns: int = field(init=False, repr=False, default=0)

    def __post_init__(self) -> None:
        self.budget_ns = self.budget_us * 1000

    def stats(self) -> dict:
        return {"divisor": self.divisor, "runs": self.runs, "budget_us": self.budget_us,
                "deadline_misses": self.misses,
                "mean_us": round(self.total_ns / self.runs / 1e3, 2) if self.runs else None,
                "max_us": round(self.max_ns / 1e3, 2)}


@dataclass
class Executive:
    """Runs the rate groups of one app, checked once at configure time."""

    groups: list[RateGroup] = field(default_factory=list)
    between_ticks: Callable[[], None] | None = None
    #: cycles that overran their period, counted by whoever paces them (the node, in realtime)
    cycle_overruns: int = 0
    #: the tick run last (``between_ticks`` reads it: an app's own tick may lag in a slower group)
    tick: int = -1

    def __post_init__(self) -> None:
        names = set()
        for g in self.groups:
            if g.divisor < 1 or not 0 <= g.offset < g.divisor:
                raise ValueError(f"rate group {g.name}: need divisor >= 1 and 0 <= offset < divisor")
            if g.name in names:
                raise ValueError(f"rate group {g.name} listed twice")
            names.add(g.name)

    def run_tick(self, tick: int) -> int:
        """Run the groups due at ``tick``; returns the total execution time in ns.

        Integer-only and allocation-free (``tests/fsw/test_executive_proofs.py``): it walks
        the group list made at configure time and reads each group's integer fields."""
        clock = time.perf_counter_ns
        total = 0
        self.tick = tick
        for g in self.groups:
            if tick % g.divisor != g.offset:
                continue
            t0 = clock()
            g.task(tick)
            dt = clock() - t0
            g.runs += 1
            g.total_ns += dt
            g.last_ns = dt
            if dt > g.max_ns:
                g.max_ns = dt
            if dt > g.budget_ns:
                g.misses += 1
            total += dt
        if self.between_ticks is not None:
            self.between_ticks()
        return total

    def set_divisor(self, name: str, divisor: int) -> None:
        """Change a group's rate between ticks (e.g. the telemetry rate); its statistics stay."""
        for g in self.groups:
            if g.name == name:
                if divisor < 1 or not 0 <= g.offset < divisor:
                    raise ValueError(f"rate group {name}: need divisor >= 1 and 0 <= offset < divisor")
                g.divisor = divisor
                return
        raise KeyError(name)

    @property
    def deadline_misses(self) -> int:
        """Rate-group runs over their budget."""
        return sum(g.misses for g in self.groups)

    @property
    def misses_total(self) -> int:
        """Every deadline miss: rate groups over budget and cycles over their period."""
        return self.deadline_misses + self.cycle_overruns

    def stats(self) -> dict:
        return {g.name: g.stats() for g in self.groups}
