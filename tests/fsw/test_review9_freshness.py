"""Review of issue 9: freshness by SAMPLE_TICK when the stamp stops but frames keep coming.

``fsw.health.sample_tick`` unwraps a 16-bit stamp to the tick nearest ``now``; its docstring
argues that every sample older than its deadline is seen as stale because a lockstep run's
watchdog ends after 5 s *without frames*. A sensor whose sample clock stops while its frames keep
arriving (alive counter advancing, so E2E accepts them) is not silence: after 32,768 ticks the
frozen stamp reads as a sample from the future, which ``InputMonitor`` takes as "now", and the
input is fresh again. (mrv entries fly for minutes with 16-bit stamps on every sensor frame.)
FAILS on 0bbe9dc.
"""

from __future__ import annotations

import pytest

from fsw.health import InputMonitor, sample_tick


@pytest.mark.parametrize("seconds", [40, 70])
def test_a_frozen_16_bit_stamp_never_becomes_fresh_again(seconds):
    """40 s: past half the 16-bit wrap (the stamp reads as far ahead); 70 s: past a whole wrap
    (it reads as just ahead, within the 1 s a realtime plant may lead: the second review of
    issue 9 found it fresh again for ~1 s in every 65.5 s until a repeated stamp counted as no
    new sample)."""
    deadline = 50                                    # HLTH_AUX_TMO default, 50 ms at 1 kHz
    m = InputMonitor("aux", deadline)
    frozen = 1000 & 0xFFFF                           # the sensor's clock stopped at tick 1000
    fresh_after = []
    for now in range(1000, 1000 + seconds * 1000):   # frames every tick, the stamp frozen
        m.arrived(sample_tick(now, frozen))
        if m.update(now) and now > 1000 + deadline:
            fresh_after.append(now)
    # the sample is old at the end: it must never have been fresh past its deadline
    assert not fresh_after, (f"a sample frozen at tick 1000 was fresh again from tick "
                             f"{fresh_after[0]} to {fresh_after[-1]} ({len(fresh_after)} ticks)")
