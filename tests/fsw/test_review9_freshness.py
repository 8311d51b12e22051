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

from fsw.health import InputMonitor, sample_tick


def test_a_frozen_16_bit_stamp_never_becomes_fresh_again():
    deadline = 50                                    # HLTH_AUX_TMO default, 50 ms at 1 kHz
    m = InputMonitor("aux", deadline)
    frozen = 1000 & 0xFFFF                           # the sensor's clock stopped at tick 1000
    fresh_after = []
    for now in range(1000, 1000 + 40_000):           # 40 s of frames, one per tick
        m.arrived(sample_tick(now, frozen))
        ok = m.update(now)
        if now > 1000 + deadline and ok:
            fresh_after.append(now)
    # the sample is 40 s old at the end: it must never have been fresh past its deadline
    assert not fresh_after, (f"a sample frozen at tick 1000 was fresh again from tick "
                             f"{fresh_after[0]} ({len(fresh_after)} ticks)")
