"""The flight software's health monitors against the injected faults, closed loop, in process.

Each app's documented reaction (module docstrings of ``fsw/apps/<app>/app.py``): a stale input
(older than its ``HLTH_*_TMO`` deadline; by its SAMPLE_TICK where the frame has one) or a corrupt
one (failed E2E) puts the app in its safe state, and it recovers on the next good frame; a
wrong value arriving fresh and intact is not detected by any health monitor (no app has a
plausibility check), except where a model of the actuator watches it (the roll-out steering
monitor). The expected ticks follow from the deadlines and the fault windows; the apps' mode
changes are read from ``app.events`` (tick, text).
"""

from __future__ import annotations

import io

import pytest

from tools import scenario
from tools.inprocess import InProcessRun


def flight(name: str, **settings):
    csv = io.StringIO()
    run = InProcessRun(scenario.load(name, {k: str(v) for k, v in settings.items()}), csv_file=csv)
    run.run()
    return run, csv.getvalue()


def changes(run) -> list[tuple[int, str]]:
    """(tick, first word of the text) of every mode change after the start."""
    return [(k, text.split(":")[0]) for k, text in run.app.events[1:]]


RV = dict(name="rv_roll_const_q", **{"run.duration_s": 0.6, "fault.from_s": 0.2, "fault.for_s": 0.2})


def test_rv_roll_delay_beyond_the_deadline_is_stale_5_ms_after_onset():
    # HLTH_RATE_TMO = 5 ms: the last fresh sample is tick 199, stale when older than 5 ticks
    # (tick 205); the FIFO's backlog drains at tick 400 + 20 - 1 with the sample of tick 419
    run, _ = flight(**RV, **{"fault.kind": "delay", "fault.ticks": 20})
    assert changes(run) == [(205, "FAILSAFE"), (419, "ACTIVE")]
    assert run.app.events[1][1] == "FAILSAFE: roll rate stale, thrusters off"


@pytest.mark.parametrize("kind, extra, counter, least", [
    ("delay", {"fault.ticks": 5}, "delayed", 200),       # as old as the deadline, not older
    ("jitter", {"fault.ticks": 5, "fault.seed": 7}, "delayed", 150),  # held 1..5 ticks: 5 in 6 frames
    ("duplicate", {"fault.every": 1}, "duplicated", 200),
    ("babble", {"fault.babble_id": "foreign"}, "corrupted", 200),
    ("stuck", {}, "altered", 200),
    ("bias", {"fault.bias": 20.0}, "altered", 200),
    ("drift", {"fault.drift_per_s": 100.0}, "altered", 199),   # the ramp's first frame adds 0: not altered
    ("bitflip", {"fault.e2e": "recompute", "fault.bits": 3}, "altered", 200),
    ("noise", {"fault.noise": 5.0}, "altered", 200),
    ("reorder", {"fault.every": 10, "fault.ticks": 1}, "reordered", 20),  # 1 ms late: within the deadline
    ("actuator_stuck", {}, "overridden", 200),
    ("runaway", {"fault.runaway_per_s": 10.0}, "overridden", 200),
])
def test_rv_roll_no_reaction_to_faults_that_leave_the_input_fresh_and_intact(kind, extra, counter, least):
    run, _ = flight(**RV, **{"fault.kind": kind, **extra})
    assert changes(run) == []
    assert least <= run.faults.injected[counter] <= 200  # the fault was there, in the 200-tick window


def test_rv_roll_total_frame_loss_is_stale_5_ms_after_onset_like_a_silence():
    # every frame of [200, 400) lost: the last sample is tick 199, stale at 205 (HLTH_RATE_TMO
    # = 5 ms); the first frame after the window is fresh. The 4-bit alive counter cannot count
    # 200 losses (200 mod 16 = 8 counted): the monitor's freshness is what sees them
    run, _ = flight(**RV, **{"fault.kind": "loss", "fault.loss_pct": 100.0})
    assert changes(run) == [(205, "FAILSAFE"), (400, "ACTIVE")]
    assert run.faults.injected["dropped"] == 200 and run.fsw_codec.counters().lost == 200 % 16


def test_rv_roll_a_frame_overtaken_by_7_is_dropped_by_the_e2e_check_as_out_of_order():
    # every 10th frame of [200, 400) (ticks 209, 219, ..., 399) arrives 7 ticks late, after the
    # frame of tick j + 7: its alive counter is 7 behind the last one taken (a step of 9 >
    # MAX_DELTA = 8) and was skipped when frame j + 1 arrived: dropped as a late frame, not
    # counted lost (interfaces/can/codec.py). The newer samples keep the roll rate fresh: no
    # FAILSAFE (before the sequence window and InputMonitor.accept: a one-tick FAILSAFE at each
    # j + 7, its 7-tick-old SAMPLE_TICK past HLTH_RATE_TMO = 5 ms, and 16 frames counted lost)
    run, _ = flight(**RV, **{"fault.kind": "reorder", "fault.every": 10, "fault.ticks": 7})
    assert changes(run) == []
    c = run.fsw_codec.counters()
    assert run.faults.injected["reordered"] == 20 == c.out_of_order and c.lost == 0


def test_rv_roll_a_frame_overtaken_beyond_the_e2e_window_is_refused_by_the_monitor():
    # 9 ticks late: 9 behind = a counter step of 7 <= MAX_DELTA, which profile 2's 4-bit counter
    # reads as a new frame after 6 lost (codec docstring); the fsw's monitor refuses its
    # SAMPLE_TICK, older than the newest taken (fsw.health.InputMonitor.accept): values not
    # stored, freshness untouched, counted; no FAILSAFE (it was one at each late frame before)
    run, _ = flight(**RV, **{"fault.kind": "reorder", "fault.every": 10, "fault.ticks": 9})
    assert changes(run) == []
    assert run.faults.injected["reordered"] == 20 == run.app.rate_in.out_of_order
    assert run.app.stats()["out_of_order"] == {"roll rate": 20, "thrust/air data": 0}


def test_rv_roll_wire_bitflips_failsafe_for_exactly_the_tick_of_each_corrupt_frame():
    # every 10th frame of [200, 400): ticks 209, 219, ..., 399; ACTIVE again the next tick
    run, _ = flight(**RV, **{"fault.kind": "bitflip", "fault.every": 10, "fault.bits": 2})
    want = [e for k in range(209, 400, 10) for e in ((k, "FAILSAFE"), (k + 1, "ACTIVE"))]
    assert changes(run) == want
    assert run.app.rate_in.corrupt_frames == 20 == run.fsw_codec.counters().crc_errors


def test_rv_roll_babbling_on_its_own_id_failsafes_the_whole_window():
    run, _ = flight(**RV, **{"fault.kind": "babble"})
    assert changes(run) == [(200, "FAILSAFE"), (400, "ACTIVE")]
    assert run.app.events[1][1] == "FAILSAFE: roll rate corrupt or invalid, thrusters off"


def test_rv_roll_hardover_holds_the_valve_on_whatever_the_fsw_commands():
    run, csv = flight(**RV, **{"fault.kind": "hardover", "fault.hardover": "min"})
    rows = [line.split(",") for line in csv.splitlines()[1:]]
    u_cmd = [int(r[3]) for r in rows]  # the command the plant's valves obey (COLUMNS: u_cmd)
    assert u_cmd[200:400] == [-1] * 200 and set(u_cmd[:200]) != {-1}
    assert changes(run) == []  # no actuator monitor in seed 000's flight software


def test_spin_imu_delay_is_stale_after_its_3_ms_deadline_and_babble_is_corrupt():
    base = {"name": "spin_2hz", "run.duration_s": 0.4, "fault.from_s": 0.2, "fault.for_s": 0.1}
    run, _ = flight(**base, **{"fault.kind": "delay", "fault.ticks": 10})
    # HLTH_IMU_TMO = 3 ms: last fresh IMU_ACC sample 199, stale at 203; backlog drains at 309
    assert changes(run) == [(203, "FAILSAFE"), (309, "ACTIVE")]
    run, _ = flight(**base, **{"fault.kind": "babble"})
    assert changes(run) == [(200, "FAILSAFE"), (300, "ACTIVE")]


def test_rollout_babble_on_wheel_speeds_releases_the_brakes_and_a_steering_hardover_is_detected():
    run, _ = flight("rollout_normal", **{"run.duration_s": 0.4, "fault.from_s": 0.2, "fault.for_s": 0.1,
                                         "fault.kind": "babble"})
    assert changes(run) == [(200, "SAFE"), (300, "ACTIVE")]
    # the nose wheel driven to the DBC's +3.2767 rad command: the steering monitor's model and
    # the measured angle part by more than STR_FAIL_TOL, for STR_FAIL_TIME = 0.3 s: failed,
    # latched (DEGRADED to the end). 0.3 s at the earliest after the onset.
    run, _ = flight("rollout_normal", **{"run.duration_s": 0.8, "fault.from_s": 0.2, "fault.for_s": 0.6,
                                         "fault.kind": "hardover", "fault.actuator": "STEER_CMD.DELTA_S"})
    (k_fail, what), *rest = [(k, t) for k, t in run.app.events[1:]]
    assert what.startswith("steering axis FAILED") and 500 <= k_fail <= 600
    assert [t.split(":")[0] for _, t in rest] == ["DEGRADED"]


def test_rollout_steering_runaway_is_detected_and_a_stuck_steering_is_not():
    # the nose-wheel command ramping away at 0.5 rad/s from its value at the onset (0.2 s): the
    # steering monitor's model and the measured angle part by more than STR_FAIL_TOL for
    # STR_FAIL_TIME = 0.3 s: failed, latched (DEGRADED) 0.3 s at the earliest after the onset
    base = {"run.duration_s": 1.0, "fault.from_s": 0.2, "fault.for_s": 0.8, "fault.actuator": "STEER_CMD.DELTA_S"}
    run, _ = flight("rollout_normal", **base, **{"fault.kind": "runaway", "fault.runaway_per_s": 0.5})
    (k_fail, what), *rest = [(k, t) for k, t in run.app.events[1:]]
    assert what.startswith("steering axis FAILED") and 500 <= k_fail <= 700
    assert [t.split(":")[0] for _, t in rest] == ["DEGRADED"]
    # stuck where it was at 0.2 s: the nominal roll-out commands little steering after it, the
    # model and the measured angle stay within the tolerance: not detected (a limit of the monitor)
    run, _ = flight("rollout_normal", **base, **{"fault.kind": "actuator_stuck"})
    assert changes(run) == [] and run.faults.injected["overridden"] == 800


def test_mrv_imu_babble_is_corrupt_and_a_delay_is_stale_by_its_sample_tick():
    base = {"name": "mrv_imu_loss", "run.duration_s": 1.3, "fault.silence_from_s": -1, "fault.from_s": 1.0,
            "fault.for_s": 0.1}
    run, _ = flight(**base, **{"fault.kind": "babble"})
    assert [t for _, t in changes(run)] == ["FAILSAFE", "GUIDE"] and changes(run)[0][0] == 1000
    # IMU every 5 ms, stamped with its SAMPLE_TICK: held back 20 ticks, every frame of the window
    # arrives 20 ms old, past HLTH_IMU_TMO = 12 ms: stale from 12 ms after the last fresh sample
    # until the window (1000-1100) has ended and the held frames have drained (the last one held
    # is released at 1100 + 20 ticks at the latest); GUIDE again on the first fresh sample.
    run, _ = flight(**base, **{"fault.kind": "delay", "fault.ticks": 20})
    (k1, m1), (k2, m2) = changes(run)
    assert (m1, m2) == ("FAILSAFE", "GUIDE") and 1008 <= k1 <= 1015 and 1100 < k2 <= 1125
