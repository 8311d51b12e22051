"""The plant's realtime ACK misses start at the fsw's first ACK (plant_sim/node.py, ``ack_missed``).

The fsw starts its realtime loop only after timing 10 TICK arrivals (the plant's tick grid,
``fsw.node.PHASE_PROBE_TICKS``) and freezing its GC; it acknowledges nothing meanwhile, and its
first ACK is for the newest TICK it has seen. Cycle traces of 5 s runs showed ticks 1-15 (up to
1-50) counted as misses in every run, and the first ACK counted 15-50 ticks "skipped": a
start-up, not a miss. Fed by hand, as the realtime loop meets them: ticks begun, then ACKs
encoded by the fsw's own codec.
"""

from __future__ import annotations

from tests.tools.test_realtime_ack_kinds import _ack, _pair

START_TICKS = 12  #: ticks the fsw spends starting (10 timed TICKs and its GC freeze, as measured)


def test_no_miss_before_the_fsws_first_ack_and_every_miss_after_it():
    plant, fsw, bus = _pair()
    try:
        for k in range(START_TICKS):  # the fsw is starting: it sees the TICKs, answers none
            assert not plant.ack_missed(k)
            plant.begin_tick(k)
        plant.handle(_ack(fsw, START_TICKS - 1))  # its first cycle answers the newest TICK
        assert not plant.ack_missed(START_TICKS)
        plant.begin_tick(START_TICKS)
        # from here on the fsw is running: a tick not answered by the next one is a miss
        assert plant.ack_missed(START_TICKS + 1)
        plant.begin_tick(START_TICKS + 1)
        plant.handle(_ack(fsw, START_TICKS + 1))
        assert not plant.ack_missed(START_TICKS + 2)
        assert (plant.ack_misses, plant.ack_late, plant.ack_skipped) == (1, 0, 1)
        assert plant.ticks_before_first_ack == START_TICKS
    finally:
        bus.shutdown()
