"""interfaces.can.pacing.first_cycle_s: the fsw's realtime cycles half a period after the plant's ticks.

README "Benchmarks" (realtime): with its first cycle at an arbitrary moment the fsw answered
each TICK one cycle late whenever its cycles began just before the TICKs arrived. The first
cycle is now placed ``phase`` of a period after a seen TICK, the first such moment not in the
past (the GC freeze after start-up takes milliseconds).
"""

from __future__ import annotations

import pytest

from interfaces.can.pacing import first_cycle_s

P = 1e-3  #: 1 kHz base rate


@pytest.mark.parametrize("delay_s", [0.0, 0.3e-3, 0.5e-3, 0.7e-3, 12.34e-3, 250e-3])
def test_half_a_period_after_a_tick_and_not_in_the_past(delay_s):
    seen = 100.0
    now = seen + delay_s
    t0 = first_cycle_s(seen, now, P, 0.5)
    assert now <= t0 < now + P
    # on the plant's grid (ticks at seen + n P) shifted by half a period, to float precision
    frac = ((t0 - seen) / P) % 1.0
    assert frac == pytest.approx(0.5, abs=1e-6)


def test_tick_grid_from_the_earliest_arrival():
    # the plant's ticks at 5.0 + n P; arrivals delayed by 20-480 us, the first one by 450 us (a
    # start-up stall: the case that put the fsw's cycles just before the TICKs)
    from interfaces.can.pacing import tick_grid_s
    delays_us = [450, 120, 300, 20, 480, 60, 90]
    arrivals = [5.0 + n * P + d * 1e-6 for n, d in enumerate(delays_us)]
    grid = tick_grid_s(arrivals, P)
    frac = ((grid - 5.0) / P) % 1.0
    assert min(frac, 1.0 - frac) * P == pytest.approx(20e-6, abs=1e-9)  # the 20 us delay: the best seen
    assert tick_grid_s([], P) == 0.0
