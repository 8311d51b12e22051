"""Allocation proof shared by the fixed-point kernel tests (trig, cordic, recip, lookup, mat3).

:func:`assert_allocation_free` runs a step over a cycle of inputs 10**4 times after a warm-up
and checks three independent things: :func:`tests.stepcheck.assert_no_allocation`
(``sys.getallocatedblocks``), ``tracemalloc`` (exactly zero net blocks traced in ``fsw/``, no
net block nor byte in total) and ``gc`` (no new container object survives).

The inputs repeat with a period that divides both the warm-up and the run, so the kernel's
state slots hold the same values at both snapshots: the ints a slot holds (a small int is
shared, a large one is a block of its own) then count the same, and "net zero" is exact.
"""

from __future__ import annotations

import gc
import itertools
import tracemalloc

from tests.stepcheck import assert_no_allocation


def assert_allocation_free(step, inputs: list[tuple], n: int = 10_000, warmup: int = 1_000) -> None:
    """``step(*args)`` for ``args`` cycling over ``inputs`` allocates nothing that survives."""
    assert n % len(inputs) == 0 and warmup % len(inputs) == 0, "the input period must divide n and warmup"
    feed = itertools.cycle(inputs)

    def call():
        step(*next(feed))

    assert_no_allocation(call, n=n, warmup=warmup)
    gc.collect()
    objects_before = len(gc.get_objects())
    for _ in range(n):
        call()
    gc.collect()
    assert len(gc.get_objects()) <= objects_before, "container objects survived the calls"
    tracemalloc.start()
    try:
        for _ in range(warmup):
            call()
        before = tracemalloc.take_snapshot()
        for _ in range(n):
            call()
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    diff = [d for d in after.compare_to(before, "filename") if "tracemalloc" not in d.traceback[0].filename]
    in_fsw = sum(d.count_diff for d in diff if "/fsw/" in d.traceback[0].filename)
    assert in_fsw == 0, f"{in_fsw} net blocks allocated in fsw/ over {n} calls"
    assert sum(d.count_diff for d in diff) <= 0, f"net blocks allocated over {n} calls: {diff[:3]}"
    assert sum(d.size_diff for d in diff) <= 0, f"traced memory grew over {n} calls: {diff[:3]}"
