"""Input health (freshness, integrity, episodes), the parameter table, and the executive.

DESIGN.md "The flight software": every input frame has a freshness deadline; a stale or corrupt
input moves the app to its safe state; parameters are range-checked and refused with a clear
message, leaving the table untouched; rate groups run at integer divisors of the base tick and
count deadline misses.
"""

from __future__ import annotations

import math
import time

import pytest

from fsw.apps.rv_roll import app as rv_roll
from fsw.executive import Executive, RateGroup
from fsw.health import InputMonitor
from fsw.params import ParamDef, ParamTable


# -- InputMonitor ---------------------------------------------------------------------------

@pytest.mark.parametrize("deadline", [1, 5, 50])
def test_stale_exactly_after_deadline(deadline):
    # a frame at tick 0 is usable up to tick 0 + deadline, stale from deadline + 1 on
    m = InputMonitor("rate", deadline)
    m.arrived()
    health = [m.update(t) for t in range(deadline + 4)]
    assert health == [True] * (deadline + 1) + [False] * 3
    assert m.stale_ticks == 3
    assert m.stale_episodes == 1


def test_unhealthy_before_first_frame_without_an_episode():
    m = InputMonitor("rate", 5)
    assert [m.update(t) for t in range(10)] == [False] * 10
    assert m.stale_ticks == 10
    assert m.stale_episodes == 0  # never healthy: no healthy -> stale transition


def test_fresh_frame_every_tick_stays_healthy():
    m = InputMonitor("rate", 1)
    for t in range(100):
        m.arrived()
        assert m.update(t)
    assert m.stale_ticks == 0 and m.corrupt_frames == 0


def test_corrupt_frame_makes_that_tick_unhealthy_only():
    m = InputMonitor("rate", 5)
    out = []
    for t in range(10):
        if t == 4:
            m.corrupt()  # a frame of this input failed its E2E check at tick 4
        else:
            m.arrived()
        out.append(m.update(t))
    assert out == [True] * 4 + [False] + [True] * 5
    assert m.corrupt_frames == 1
    assert m.stale_episodes == 1


def test_corrupt_and_good_frame_at_the_same_tick_is_unhealthy():
    m = InputMonitor("rate", 5)
    m.arrived()
    m.update(0)
    m.arrived()
    m.corrupt()
    assert not m.update(1)
    m.arrived()
    assert m.update(2)


def test_episodes_counted():
    # three outages of different lengths -> three episodes, stale ticks summed
    m = InputMonitor("rate", 2)
    gaps = {(10, 15), (30, 31), (50, 60)}  # ticks with no frame
    for t in range(80):
        if not any(a <= t < b for a, b in gaps):
            m.arrived()
        m.update(t)
    # a gap of g ticks is stale for g - deadline ticks (when g > deadline)
    assert m.stale_episodes == 2
    assert m.stale_ticks == (5 - 2) + (10 - 2)


def test_deadline_must_be_positive():
    with pytest.raises(ValueError, match="at least one tick"):
        InputMonitor("rate", 0)


# -- ParamTable -----------------------------------------------------------------------------

def test_rv_roll_defaults_cross_check():
    t = rv_roll.new_param_table()
    v = t.values()
    # Fig 15b order and the analog runs' band
    assert v["CTRL_PA"] < v["CTRL_PB"] < v["CTRL_PC"] < v["CTRL_PD"]
    assert (v["CTRL_PA"], v["CTRL_PB"], v["CTRL_PC"], v["CTRL_PD"]) == (8.0, 13.0, 20.0, 25.0)
    assert 1000 % int(v["TLM_HZ"]) == 0
    assert rv_roll.check_params(v) is None
    # MAVLink param ids are at most 16 characters
    assert all(1 <= len(n) <= 16 for n in t.names())


@pytest.mark.parametrize("name,value", [("CTRL_PA", 500.0), ("CTRL_PD", -201.0), ("CTRL_TSD", 2.0),
                                        ("HLTH_RATE_TMO", 0.0), ("TLM_HZ", 1000.0)])
def test_out_of_range_refused_and_untouched(name, value):
    t = rv_roll.new_param_table()
    before, gen = t.values(), t.generation
    reason = t.set(name, value)
    assert reason and "out of range" in reason and name in reason
    assert t.values() == before and t.generation == gen


@pytest.mark.parametrize("changes,needle", [
    ({"CTRL_PD": 15.0}, "pa < pb < pc < pd"),
    ({"CTRL_PA": 14.0}, "pa < pb < pc < pd"),
    ({"CTRL_PC": 12.0}, "pa < pb < pc < pd"),
    ({"TLM_HZ": 30}, "must divide"),
    ({"TLM_HZ": 2.5}, "not an integer"),
    ({"CTRL_PA": "abc"}, "not a number"),
    ({"CTRL_PA": math.nan}, "not finite"),
    ({"CTRL_PA": math.inf}, "not finite"),
    ({"NO_SUCH": 1.0}, "unknown parameter"),
])
def test_refusals_leave_values_untouched(changes, needle):
    t = rv_roll.new_param_table()
    before, gen = t.values(), t.generation
    reason = t.update(changes)
    assert reason is not None and needle in reason
    assert t.values() == before
    assert t.generation == gen


def test_update_is_all_or_nothing():
    t = rv_roll.new_param_table()
    before = t.values()
    assert t.update({"CTRL_PA": 7.0, "CTRL_PB": 500.0}) is not None
    assert t.values() == before


def test_accepted_change_bumps_generation_once():
    t = rv_roll.new_param_table()
    assert t.generation == 0
    assert t.update({"CTRL_PC": 19.0, "CTRL_PD": 24.0}) is None
    assert t.generation == 1
    assert t.get("CTRL_PC") == 19.0 and t.get("CTRL_PD") == 24.0
    assert t.set("TLM_HZ", 40) is None  # 40 divides 1000
    assert t.generation == 2


def test_moving_the_band_in_the_right_order_works():
    # raising pd above the old value first, then pc: each intermediate table is consistent
    t = rv_roll.new_param_table()
    assert t.set("CTRL_PC", 26.0) is not None
    assert t.set("CTRL_PD", 30.0) is None
    assert t.set("CTRL_PC", 26.0) is None


def test_param_types_for_mavlink():
    t = rv_roll.new_param_table()
    assert t.param_type("TLM_HZ") == 6  # MAV_PARAM_TYPE_INT32
    assert t.param_type("CTRL_PA") == 9  # MAV_PARAM_TYPE_REAL32


def test_paramdef_validation():
    with pytest.raises(ValueError, match="1..16"):
        ParamDef("A_NAME_TOO_LONG_X", 0.0, -1.0, 1.0, "", "")
    with pytest.raises(ValueError, match="default"):
        ParamDef("X", 2.0, -1.0, 1.0, "", "")


def test_table_without_check():
    t = ParamTable([ParamDef("X", 0.0, -1.0, 1.0, "m", "x")])
    assert t.set("X", 1.0) is None and t.get("X") == 1.0
    assert "out of range" in t.set("X", 1.5)


# -- Executive ------------------------------------------------------------------------------

def test_divisor_and_offset_scheduling():
    calls: list[tuple[str, int]] = []
    ex = Executive([
        RateGroup("fast", lambda k: calls.append(("fast", k)), 1),
        RateGroup("ten", lambda k: calls.append(("ten", k)), 10, 3),
        RateGroup("hundred", lambda k: calls.append(("hundred", k)), 100, 0),
    ])
    for k in range(300):
        ex.run_tick(k)
    assert [k for n, k in calls if n == "fast"] == list(range(300))
    assert [k for n, k in calls if n == "ten"] == list(range(3, 300, 10))
    assert [k for n, k in calls if n == "hundred"] == [0, 100, 200]
    # table order within a tick
    assert calls[:2] == [("fast", 0), ("hundred", 0)]
    assert calls[calls.index(("fast", 3)) + 1] == ("ten", 3)
    s = ex.stats()
    assert s["fast"]["runs"] == 300 and s["ten"]["runs"] == 30 and s["hundred"]["runs"] == 3


def test_deadline_misses_counted(monkeypatch):
    # a fake monotonic clock: each task advances it by its "execution time"
    clock = {"ns": 0}
    monkeypatch.setattr(time, "perf_counter_ns", lambda: clock["ns"])

    def spend(ns):
        def task(k):
            clock["ns"] += ns
        return task

    ex = Executive([RateGroup("ok", spend(400_000), 1, budget_us=500),
                    RateGroup("slow", spend(600_000), 2, budget_us=500),
                    RateGroup("edge", spend(500_000), 1, budget_us=500)])  # == budget: no miss
    total = 0
    for k in range(10):
        total += ex.run_tick(k)
    assert ex.groups[0].misses == 0
    assert ex.groups[1].misses == 5 and ex.groups[1].runs == 5
    assert ex.groups[2].misses == 0
    assert ex.deadline_misses == 5
    assert total == 10 * 400_000 + 5 * 600_000 + 10 * 500_000
    st = ex.stats()["slow"]
    assert st["deadline_misses"] == 5 and st["max_us"] == 600.0 and st["mean_us"] == 600.0


@pytest.mark.parametrize("div,off", [(0, 0), (10, 10), (10, -1)])
def test_bad_schedule_refused(div, off):
    with pytest.raises(ValueError, match="divisor"):
        Executive([RateGroup("g", lambda k: None, div, off)])


def test_duplicate_group_refused():
    with pytest.raises(ValueError, match="twice"):
        Executive([RateGroup("g", lambda k: None, 1), RateGroup("g", lambda k: None, 2)])


def test_rv_roll_app_groups():
    # the roll app: control at 1 kHz, telemetry at 1000/TLM_HZ, heartbeat at 1 Hz
    app = rv_roll.RvRollApp(rv_roll.new_param_table())
    div = {g.name: g.divisor for g in app.executive.groups}
    assert div == {"control": 1, "telemetry": 20, "heartbeat": 1000}


# -- freshness by the sample's own tick (issue 9) ------------------------------------------------

def test_late_old_sample_is_stale():
    # a frame arriving now whose sample was taken deadline + 1 ticks ago is already too old;
    # before the fix freshness counted from arrival and the old sample passed as fresh
    m = InputMonitor("rate", 5)
    m.arrived(sample_tick=100 - 6)
    assert m.update(100) is False and m.last_tick == 94
    m.arrived(sample_tick=100 - 5)  # exactly the deadline old: still usable
    assert m.update(100) is True


def test_sample_age_counts_from_its_tick():
    m = InputMonitor("rate", 5)
    m.arrived(sample_tick=7)  # arrives for tick 10, sampled at 7: usable up to 7 + 5
    assert [m.update(t) for t in range(10, 15)] == [True, True, True, False, False]


def test_sample_from_ahead_counts_as_now_and_no_tick_as_arrival():
    m = InputMonitor("rate", 2)
    m.arrived(sample_tick=50)  # a plant clock ahead (realtime): taken "now", not in the future
    assert m.update(40) and m.last_tick == 40
    assert [m.update(t) for t in (41, 42, 43)] == [True, True, False]
    m.arrived()  # a frame without a sample tick: aged from the tick it arrived for
    assert m.update(60) and m.last_tick == 60


def test_accept_refuses_a_sample_older_than_or_the_same_as_the_newest():
    # goal: a frame overtaken on the wire (its sample older than the newest taken) or repeating
    # the newest stamp is refused and counted; freshness stays that of the newest sample
    m = InputMonitor("rate", 5)
    assert m.accept(10, 10)
    m.arrived(10)
    assert m.update(10)
    assert not m.accept(8, 11) and not m.accept(10, 11)    # older; the same
    assert m.accept(12, 12) and not m.accept(11, 12)        # newer, then one older than it (same tick)
    assert m.out_of_order == 3
    assert not m.accept(12 + 0x10000, 70000)   # the same low 16 bits 65.5 s on: a frozen stamp
    assert m.out_of_order == 4


def test_accept_lets_frames_without_a_stamp_and_stamps_from_the_future_through():
    m = InputMonitor("rate", 5)
    assert m.accept(-1, 0) and m.accept(-1, 0)             # no sample tick: nothing to order by
    assert m.accept(5000, 100)                               # beyond AHEAD_TICKS: not the newest
    assert m.accept(101, 101) and m.out_of_order == 0        # so good samples after it are taken


def test_corrupt_now_flag_follows_the_tick():
    m = InputMonitor("rate", 5)
    m.arrived()
    m.update(0)
    m.corrupt()
    m.update(1)
    assert m.corrupt_now
    m.arrived()
    m.update(2)
    assert not m.corrupt_now


class _Codec:
    """The scales RvRollApp reads from its DBC (interfaces/can/rv_roll.dbc)."""

    @staticmethod
    def scale(frame, signal):
        return {"ROLL_RATE": 1 / 128, "THRUST": 0.01, "QBAR": 2.0}[signal]

    @staticmethod
    def cycle_time_s(frame):
        return 0.01


def _rate(app, tick, sample_tick, raw=18 * 128):
    app.on_input("RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": raw, "SAMPLE_TICK": sample_tick})
    app.executive.run_tick(tick)


def test_rv_roll_app_ages_the_rate_sample_by_its_tick():
    app = rv_roll.build(rv_roll.new_param_table(), None, _Codec())
    for k in range(20):
        _rate(app, k, k)
    assert app.mode == rv_roll.ACTIVE
    # the deadline is HLTH_RATE_TMO = 5 ms = 5 ticks. A sample 6 ticks old, older than the newest
    # taken (19): refused (fsw.health.InputMonitor.accept), its value not stored; before the fix
    # it was taken as the newest: FAILSAFE at once although a newer sample was in hand
    _rate(app, 20, 14, raw=-18 * 128)
    assert app.mode == rv_roll.ACTIVE and app.rate_in.out_of_order == 1 and app.p_raw == 18 * 128
    # the stream delayed by 6 ticks from then on: samples 15..19 refused (19 is the same as the
    # newest), 20.. taken but 6 old: stale at tick 25 = 19 + 6, as if the frame had gone silent
    for k in range(21, 25):
        _rate(app, k, k - 6)
    assert app.mode == rv_roll.ACTIVE
    for k in range(25, 30):
        _rate(app, k, k - 6)
        assert app.mode == rv_roll.FAILSAFE and app.u == 0 and app.health_bits() & 1
    assert app.rate_in.out_of_order == 6
    _rate(app, 30, 30)
    assert app.mode == rv_roll.ACTIVE


def test_rv_roll_app_ages_the_thrust_air_sample_by_its_16_bit_tick():
    """THRUST_AIR carries the low 16 bits of its sample's tick (issue 9: age by the sample, not
    by arrival): a frame arriving every 10 ticks but sampled 60 ticks earlier is past
    HLTH_AUX_TMO = 50 ms: HEALTH bit 2 (thrust/air data stale), as for a silent frame; across
    the 16-bit wrap the same. The first late frames' samples (65480 .. 65530) are older than or
    the same as the newest taken (65530): refused, out of order (fsw.health.InputMonitor.accept)."""
    app = rv_roll.build(rv_roll.new_param_table(), None, _Codec())
    fresh, late = [], []
    for k in range(65536 - 300, 65536 + 300):   # through the wrap of the 16-bit stamp
        if k % 10 == 0:
            age = 60 if k >= 65536 else 0
            app.on_input("THRUST_AIR", {"STATUS": 1, "THRUST": 100, "QBAR": 3000, "SAMPLE_TICK": (k - age) & 0xFFFF})
        _rate(app, k, k)
        (late if k >= 65536 else fresh).append(app.health_bits() & 4)
    assert not any(fresh[60:])        # (the first 50 ms: no THRUST_AIR yet in the window)
    # the last fresh sample (65530) is stale from 65581 (51 ticks old) on, as if silent; the
    # frames taken from 65600 on (sampled 65540 ..) are 60-69 ticks old
    assert not any(late[:45]) and all(late[45:])
    assert app.aux_in.out_of_order == 6
    assert app.mode == rv_roll.ACTIVE  # thrust/air data feed telemetry only, not the law


def test_rv_roll_health_bit_1_on_a_corrupt_rate_frame_and_bit_3_on_an_overrun(monkeypatch):
    app = rv_roll.build(rv_roll.new_param_table(), None, _Codec())
    for k in range(10):
        _rate(app, k, k)
        assert app.health_bits() & 0b1010 == 0
    app.on_corrupt("RATE_SENSOR")
    _rate(app, 10, 10)
    bits = app.health_bits()
    assert bits & 2 and bits & 1  # DBC: bit 1 "roll-rate frame failed E2E check this tick"
    _rate(app, 11, 11)
    assert app.health_bits() & 2 == 0
    # an overrun: a clock that makes the control group take 1 ms against its 200 us budget
    clock = {"ns": 0}

    def tick_clock():
        clock["ns"] += 500_000
        return clock["ns"]

    monkeypatch.setattr(time, "perf_counter_ns", tick_clock)
    _rate(app, 12, 12)
    assert app.health_bits() & 8  # DBC: bit 3 "deadline overrun"
    monkeypatch.undo()
    _rate(app, 13, 13)
    assert app.health_bits() & 8 == 0


def test_rv_roll_events_are_capped():
    # a corrupt rate frame every other tick: two mode changes per two ticks, 3000 in all
    app = rv_roll.build(rv_roll.new_param_table(), None, _Codec())
    for k in range(3000):
        if k % 2:
            app.on_corrupt("RATE_SENSOR")
        _rate(app, k, k)
    assert app.mode_changes >= 2900
    assert len(app.events) == 1000  # as the rollout app: bounded memory over any run
