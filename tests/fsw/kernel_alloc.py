"""Allocation proof shared by the fixed-point kernel tests (trig, cordic, recip, lookup, mat3).

:func:`assert_allocation_free` runs a call 10**4 times after a warm-up and checks three
independent things: :func:`tests.stepcheck.assert_no_allocation` (``sys.getallocatedblocks``),
``tracemalloc`` (zero net blocks traced in ``fsw/`` and in total, no
net growth in bytes), and ``gc`` (no new container
object survives).
"""

from __future__ import annotations

import gc
import tracemalloc

from tests.stepcheck import assert_no_allocation


def assert_allocation_free(call, n: int = 10_000, warmup: int = 1_000) -> None:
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
    diff = after.compare_to(before, "filename")
    in_fsw = sum(d.count_diff for d in diff if "/fsw/" in d.traceback[0].filename)
    mine = [d for d in diff if "tracemalloc" not in d.traceback[0].filename]
    total = sum(d.count_diff for d in mine)
    grown = sum(d.size_diff for d in mine)
    assert in_fsw == 0, f"{in_fsw} blocks allocated in fsw/ over {n} calls"
    assert total <= 0, f"{total} net blocks allocated over {n} calls"
    assert grown <= 0, f"traced memory grew by {grown} bytes over {n} calls"
