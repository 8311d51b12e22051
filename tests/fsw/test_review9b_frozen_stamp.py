"""Second review of issue 9: a 16-bit SAMPLE_TICK frozen for a full wrap (65.536 s) must not read fresh again (the 1 s "ahead" bound alone let it back for ~1 s in every 65.5 s)."""
from fsw.health import InputMonitor, sample_tick


def test_a_frozen_16_bit_stamp_stays_stale_past_a_whole_wrap():
    deadline = 50                                    # HLTH_AUX_TMO default, 50 ms at 1 kHz
    m = InputMonitor("aux", deadline)
    frozen = 1000 & 0xFFFF                           # the sensor's clock stopped at tick 1000
    fresh_after = []
    for now in range(1000, 1000 + 70_000):           # 70 s of frames, one per tick
        m.arrived(sample_tick(now, frozen))
        if m.update(now) and now > 1000 + deadline:
            fresh_after.append(now)
    assert not fresh_after, (f"frozen at tick 1000, fresh again from tick {fresh_after[0]} "
                             f"to {fresh_after[-1]} ({len(fresh_after)} ticks)")
