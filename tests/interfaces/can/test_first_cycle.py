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
