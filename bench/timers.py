"""Per-call timers for the benchmark scripts (they print figures, assert nothing)."""

from __future__ import annotations

import time


def timed(fn, key: str, spent: dict):
    """``fn`` wrapped so that each call adds its wall time (ns, perf_counter) to ``spent[key]``."""
    def wrapper(*args):
        t0 = time.perf_counter_ns()
        out = fn(*args)
        spent[key] += time.perf_counter_ns() - t0
        return out
    return wrapper
