"""plant_sim.faults: each fault kind does exactly what its settings say, frame by frame.

A :class:`FrameFaults` of seed 000's settings is fed synthetic RATE_SENSOR frames (raw
ROLL_RATE and SAMPLE_TICK set per tick), and what comes out is decoded by a receiving codec
as the flight software's would: values, arrival ticks, E2E verdicts and counters are checked
against the numbers the settings imply (the DBC scale of ROLL_RATE is 1/128 rad/s per count,
interfaces/can/rv_roll.dbc; one tick is 1 ms).
"""

from __future__ import annotations

import pytest

from interfaces.can.codec import MAX_DELTA, E2ECodec, dbc_path
from plant_sim.faults import FAULT_KEYS, FOREIGN_ID, FrameFaults, frame_fault_values
from plant_sim.main import model_module, model_names
from plant_sim.settings import SettingError, resolve

PERIOD_S = 1e-3
K0, K1 = 100, 150  #: window [0.1 s, 0.15 s) in ticks
WINDOW = {"fault.from_s": 0.1, "fault.for_s": 0.05}


def faults_of(app: str = "rv_roll", **overrides) -> FrameFaults:
    module = model_module(app)
    values = resolve(module.SETTINGS, overrides)
    return FrameFaults(frame_fault_values(values), E2ECodec(dbc_path(app), rx_names=module.RX_NAMES), PERIOD_S)


def fly(faults: FrameFaults, n: int = 250, rate=lambda k: k):
    """Send n ticks of RATE_SENSOR (ROLL_RATE = rate(k)); returns (arrivals, receiving codec):
    arrivals = [(tick received, decoded signals or the codec's drop reason, frame id)]."""
    rx = E2ECodec(dbc_path("rv_roll"), rx_names=("RATE_SENSOR", "THRUST_AIR", "TICK"))
    out = []
    for k in range(n):
        msgs = [*faults.sensor_frames("RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": rate(k), "SAMPLE_TICK": k},
                                      k, k * PERIOD_S), *faults.tick_frames(k, k * PERIOD_S)]
        for msg in msgs:
            decoded = rx.decode(msg)
            out.append((k, decoded[1] if decoded else rx.last_error, msg.arbitration_id))
    return out, rx


def good(arrivals):
    return [(k, s) for k, s, _ in arrivals if isinstance(s, dict)]


def test_no_fault_passes_every_frame_unchanged():
    arrivals, rx = fly(faults_of())
    assert [(k, s["ROLL_RATE"], s["SAMPLE_TICK"]) for k, s in good(arrivals)] == [(k, k, k) for k in range(250)]
    assert rx.counters().ok == 250 and not faults_of().active


def test_stuck_freezes_the_value_of_the_first_frame_of_the_window():
    f = faults_of(**WINDOW, **{"fault.kind": "stuck"})
    arrivals, rx = fly(f)
    got = {k: s["ROLL_RATE"] for k, s in good(arrivals)}
    assert all(got[k] == K0 for k in range(K0, K1))               # frozen at its value at 0.1 s
    assert all(got[k] == k for k in (*range(K0), *range(K1, 250)))
    assert f.injected["altered"] == K1 - K0 and rx.counters().ok == 250  # fresh and intact frames


def test_bias_is_in_the_signals_dbc_unit_and_saturates_at_its_range():
    # 1.0 rad/s at 1/128 rad/s per count = 128 counts; the DBC range ends at 32767 counts
    f = faults_of(**WINDOW, **{"fault.kind": "bias", "fault.bias": 1.0})
    got = {k: s["ROLL_RATE"] for k, s in good(fly(f, rate=lambda k: 32700 if k == K1 - 1 else 0)[0])}
    assert [got[k] for k in (K0 - 1, K0, K1 - 2, K1 - 1, K1)] == [0, 128, 128, 32767, 0]


def test_drift_is_a_ramp_from_zero_at_the_window_start():
    # 10 rad/s per second at 128 counts per rad/s: 1 ms in, 0.01 rad/s = 1.28 counts -> 1;
    # 25 ms in, 0.25 rad/s = 32 counts; 49 ms in (the last tick), 0.49 rad/s = 62.72 -> 63;
    # 0 at the window's first tick and none after it
    f = faults_of(**WINDOW, **{"fault.kind": "drift", "fault.drift_per_s": 10.0})
    got = {k: s["ROLL_RATE"] for k, s in good(fly(f, rate=lambda k: 0)[0])}
    assert [got[k] for k in (K0 - 1, K0, K0 + 1, K0 + 25, K1 - 1, K1)] == [0, 0, 1, 32, 63, 0]


def test_delay_holds_every_frame_n_ticks_and_drains_in_order_after_the_window():
    f = faults_of(**WINDOW, **{"fault.kind": "delay", "fault.ticks": 7})
    arrivals, rx = fly(f)
    at = {s["SAMPLE_TICK"]: k for k, s in good(arrivals)}
    assert all(at[j] == j + 7 for j in range(K0, K1))
    assert all(at[j] == K1 + 6 for j in range(K1, K1 + 7))  # behind the backlog (a FIFO)
    assert all(at[j] == j for j in (*range(K0), *range(K1 + 7, 250)))
    assert [s["SAMPLE_TICK"] for _, s in good(arrivals)] == list(range(250))  # none lost, none reordered
    assert f.injected["delayed"] == K1 - K0 and rx.counters().lost == 0


@pytest.mark.parametrize("seed", [1, 2])
def test_jitter_holds_each_frame_0_to_n_ticks_in_order_without_loss(seed):
    f = faults_of(**{"fault.from_s": 0.0, "fault.for_s": 0.2, "fault.kind": "jitter", "fault.ticks": 5,
                     "fault.seed": seed})
    arrivals, rx = fly(f)
    frames = good(arrivals)
    holds = [k - s["SAMPLE_TICK"] for k, s in frames]
    assert [s["SAMPLE_TICK"] for _, s in frames] == list(range(250)) and rx.counters().lost == 0
    assert min(holds) == 0 and max(holds) == 5  # 200 frames: each bound reached ((5/6)^200 ~ 1e-16)
    assert f.injected["delayed"] == sum(1 for h in holds[:200] if h > 0)
    again = [k for k, _ in good(fly(faults_of(**{"fault.from_s": 0.0, "fault.for_s": 0.2, "fault.kind": "jitter",
                                                  "fault.ticks": 5, "fault.seed": seed}))[0])]
    assert again == [k for k, _ in frames]  # the seed makes it reproducible


def test_noise_burst_has_the_standard_deviation_asked_in_the_dbc_unit_and_is_zero_mean():
    # sd 0.5 rad/s at 128 counts per rad/s: 64 counts. Over 2000 frames the sample sd of a normal
    # is within 5 % of 64 (its relative standard error is 1/sqrt(2 n) = 1.6 %: 3 sigma) and the
    # mean within 3 sd/sqrt(n) = 4.3 counts of 0; nothing outside the window, frames all intact
    kw = {"fault.from_s": 0.1, "fault.for_s": 2.0, "fault.kind": "noise", "fault.noise": 0.5, "fault.seed": 3}
    f = faults_of(**kw)
    arrivals, rx = fly(f, n=2200, rate=lambda k: 0)
    got = {k: s["ROLL_RATE"] for k, s in good(arrivals)}
    burst = [got[k] for k in range(100, 2100)]
    mean = sum(burst) / len(burst)
    sd = (sum((x - mean) ** 2 for x in burst) / (len(burst) - 1)) ** 0.5
    assert abs(sd - 64.0) < 0.05 * 64.0 and abs(mean) < 4.3
    assert all(got[k] == 0 for k in (*range(100), *range(2100, 2200)))
    # altered: the frames the burst changed (the rate is 0: those not 0), not the draws that round
    # to 0 counts (P(|N(0, 64)| < 0.5) = 0.62 %: ~12 of 2000)
    changed = sum(1 for x in burst if x != 0)
    assert f.injected["altered"] == changed and 1950 < changed < 2000 and rx.counters().ok == 2200
    assert {k: s["ROLL_RATE"] for k, s in good(fly(faults_of(**kw), n=2200, rate=lambda k: 0)[0])} == got  # seeded


def test_noise_saturates_at_the_dbc_range():
    # sd 1000 rad/s = 128000 counts about a value at the top (32767): about half the draws
    # would exceed the DBC range [-256|255.99] rad/s; every one is clamped to it, none wraps
    f = faults_of(**WINDOW, **{"fault.kind": "noise", "fault.noise": 1000.0})
    got = [s["ROLL_RATE"] for k, s in good(fly(f, rate=lambda k: 32767)[0]) if K0 <= k < K1]
    assert len(got) == K1 - K0 and got.count(32767) > 10 and got.count(-32768) > 10
    assert all(-32768 <= x <= 32767 for x in got)


@pytest.mark.parametrize("pct", [10.0, 50.0])
def test_loss_drops_that_share_of_the_windows_frames_and_the_receiver_counts_each(pct):
    # 2000 frames in the window: the count lost is binomial(2000, p); 4 sd of it is
    # 4 sqrt(2000 p (1 - p)) = 54 (p = 0.1) or 89 (p = 0.5) frames. Runs of fewer than MAX_DELTA
    # = 8 losses in a row are all seen by the 4-bit alive counter (a step of 2..8); a longer run
    # (p^8 per frame: 4e-3 at 50 %, 1e-8 at 10 %) may put the next frame's counter on one skipped
    # just before the run, which the E2E sequence window reads as a late frame and drops
    # (interfaces/can/codec.py): only after such a run, and then counted lost
    f = faults_of(**{"fault.from_s": 0.1, "fault.for_s": 2.0, "fault.kind": "loss", "fault.loss_pct": pct,
                     "fault.seed": 5})
    arrivals, rx = fly(f, n=2200)
    seen = [s["SAMPLE_TICK"] for _, s in good(arrivals)]
    refused = [k for k, s, _ in arrivals if s == "out_of_order"]   # the frame of tick k (one per tick)
    lost = 2000 - sum(1 for j in seen if 100 <= j < 2100) - len(refused)
    p = pct / 100
    assert abs(lost - 2000 * p) < 4 * (2000 * p * (1 - p)) ** 0.5
    assert f.injected["dropped"] == lost
    arrived = set(seen) | set(refused)
    for k in refused:
        assert all(j not in arrived for j in range(k - MAX_DELTA, k))   # after a run of >= 8 lost
    assert lost <= rx.counters().lost <= lost + len(refused)
    if pct == 10.0:
        assert refused == [] and rx.counters().lost == lost
    assert [j for j in seen if not 100 <= j < 2100] == [*range(100), *range(2100, 2200)]
    assert seen == sorted(seen)  # lost, never reordered


def test_loss_of_0_and_100_percent():
    none = faults_of(**WINDOW, **{"fault.kind": "loss", "fault.loss_pct": 0.0})
    assert len(good(fly(none)[0])) == 250 and none.injected["dropped"] == 0
    every = faults_of(**WINDOW, **{"fault.kind": "loss", "fault.loss_pct": 100.0})
    assert [s["SAMPLE_TICK"] for _, s in good(fly(every)[0])] == [*range(K0), *range(K1, 250)]
    assert every.injected["dropped"] == K1 - K0


@pytest.mark.parametrize("ticks", [1, 3])
def test_reorder_delivers_every_nth_frame_after_the_frames_of_n_later_ticks(ticks):
    # every 5th frame of the window (the 5th, 10th, ...: ticks 104, 109, ..., 149) held `ticks`
    # ticks while the others pass: it arrives at tick j + ticks, after that tick's own frame
    f = faults_of(**WINDOW, **{"fault.kind": "reorder", "fault.every": 5, "fault.ticks": ticks})
    arrivals, rx = fly(f)
    late = list(range(K0 + 4, K1, 5))
    # the receiver's E2E sequence window drops each late frame (its alive counter `ticks` behind
    # the last one taken, a skipped one: interfaces/can/codec.py), so the arrivals show the
    # late frame as "out_of_order" at its arrival tick, right after the frame of j + ticks
    rate = [(k, s) for k, s, fid in arrivals if fid == rx.frame_id("RATE_SENSOR")]
    order = [s["SAMPLE_TICK"] for _, s in rate if isinstance(s, dict)]
    at = {s["SAMPLE_TICK"]: k for k, s in rate if isinstance(s, dict)}
    dropped = [(i, k) for i, (k, s) in enumerate(rate) if s == "out_of_order"]
    assert order == sorted(set(range(250)) - set(late))          # the others in order, none lost
    assert all(at[j] == j for j in order)
    assert [k for _, k in dropped] == [j + ticks for j in late]  # each arriving `ticks` late
    assert all(rate[i - 1][1]["SAMPLE_TICK"] == k for i, k in dropped)   # right after that tick's frame
    assert f.injected["reordered"] == len(late) == 10
    # counted as out of order, not lost (before the window: 16 lost per late frame, each taken)
    c = rx.counters()
    assert (c.out_of_order, c.lost, c.ok) == (len(late), 0, 250 - len(late))


@pytest.mark.parametrize("app, actuator, values, want", [
    # VALVE [-1|1]: stuck at the first value of the window (-1 at tick K0) whatever follows
    ("rv_roll", "VALVE_CMD.VALVE", lambda k: -1 if k % 3 == 1 else 1, -1),  # K0 = 100: -1
    ("rollout", "STEER_CMD.DELTA_S", lambda k: k, K0),
])
def test_actuator_stuck_keeps_the_first_command_of_the_window_at_the_plant(app, actuator, values, want):
    f = faults_of(app, **WINDOW, **{"fault.kind": "actuator_stuck", "fault.actuator": actuator})
    frame, signal = actuator.split(".")
    seen = [f.command(frame, {signal: values(k), "MODE": 1}, k)[signal] for k in range(250)]
    assert seen[K0:K1] == [want] * (K1 - K0)
    assert seen[:K0] + seen[K1:] == [values(k) for k in (*range(K0), *range(K1, 250))]
    assert f.injected["overridden"] == K1 - K0


def test_runaway_ramps_the_command_from_its_window_start_value_and_saturates():
    # STEER_CMD.DELTA_S: 1e-4 rad per count, range [-3.2768|3.2767] rad. 2 rad/s = 2 mrad a tick
    # = 20 counts a tick from the command at the onset (500 counts), whatever is commanded
    # after (here 0); 20 counts a tick reaches 32767 after ceil(32267 / 20) = 1614 ticks
    kw = {"fault.kind": "runaway", "fault.actuator": "STEER_CMD.DELTA_S", "fault.runaway_per_s": 2.0}
    f = faults_of("rollout", **{"fault.from_s": 0.1, "fault.for_s": 2.0}, **kw)
    seen = [f.command("STEER_CMD", {"DELTA_S": 500 if k == K0 else 0}, k)["DELTA_S"] for k in range(2200)]
    assert seen[K0 - 1] == 0 and seen[K0] == 500 and seen[K0 + 1] == 520 and seen[K0 + 100] == 2500
    assert seen[K0 + 1613] == 32760 and seen[K0 + 1614] == 32767 and set(seen[K0 + 1614:2100]) == {32767}
    assert seen[2100:] == [0] * 100 and f.injected["overridden"] == 2000
    down = faults_of("rollout", **WINDOW, **{**kw, "fault.runaway_per_s": -0.5})  # -5 counts a tick
    assert [down.command("STEER_CMD", {"DELTA_S": 7}, k)["DELTA_S"] for k in (K0, K0 + 1, K1 - 1)] == [7, 2, -238]


def test_bitflips_on_the_wire_are_all_caught_by_e2e():
    # CRC-8H2F (AUTOSAR E2E profile 2) has Hamming distance 4 over 8-byte frames: every pattern
    # of up to 3 flipped bits is detected. 3 bits in every frame over 2 s: 2000 of 2000 caught.
    f = faults_of(**{"fault.from_s": 0.0, "fault.for_s": 2.0, "fault.kind": "bitflip", "fault.bits": 3})
    arrivals, rx = fly(f, n=2000)
    assert [s for _, s, _ in arrivals] == ["crc"] * 2000
    assert f.injected["corrupted"] == rx.counters().crc_errors == 2000


def test_bitflip_every_nth_frame_of_the_window():
    f = faults_of(**WINDOW, **{"fault.kind": "bitflip", "fault.bits": 1, "fault.every": 4})
    arrivals, rx = fly(f)
    bad = [k for k, s, _ in arrivals if s == "crc"]
    assert bad == list(range(K0 + 3, K1, 4))  # the 4th, 8th, ... frame of the window
    assert rx.counters().crc_errors == f.injected["corrupted"] == 12 and rx.counters().lost == 0


def test_bitflip_in_the_sensor_passes_e2e_with_exactly_n_bits_of_the_signal_changed():
    f = faults_of(**WINDOW, **{"fault.kind": "bitflip", "fault.bits": 2, "fault.e2e": "recompute"})
    arrivals, rx = fly(f, rate=lambda k: 1000)
    got = {k: s["ROLL_RATE"] for k, s in good(arrivals)}
    assert rx.counters().ok == 250 and f.injected["altered"] == K1 - K0
    assert all(bin((got[k] ^ 1000) & 0xFFFF).count("1") == 2 for k in range(K0, K1))
    assert all(got[k] == 1000 for k in (*range(K0), *range(K1, 250)))


@pytest.mark.parametrize("where, reason", [("own", "crc"), ("foreign", "unknown")])
def test_babble_adds_n_bad_frames_every_tick_of_the_window(where, reason):
    f = faults_of(**WINDOW, **{"fault.kind": "babble", "fault.babble_id": where, "fault.babble_count": 3})
    arrivals, rx = fly(f)
    extra = [(k, s, i) for k, s, i in arrivals if not isinstance(s, dict)]
    want_id = rx.frame_id("RATE_SENSOR") if where == "own" else FOREIGN_ID
    assert sorted({k for k, _, _ in extra}) == list(range(K0, K1))
    assert len(extra) == 3 * (K1 - K0) == f.injected["corrupted"]
    assert all(s == reason and i == want_id for _, s, i in extra)
    assert [s["SAMPLE_TICK"] for _, s in good(arrivals)] == list(range(250))  # the real frames all pass
    assert rx.counters().lost == 0


def test_duplicate_sends_every_nth_frame_twice_and_the_receiver_drops_the_copies():
    f = faults_of(**WINDOW, **{"fault.kind": "duplicate", "fault.every": 3})
    arrivals, rx = fly(f)
    dups = [k for k, s, _ in arrivals if s == "duplicate"]
    assert dups == list(range(K0 + 2, K1, 3)) and f.injected["duplicated"] == len(dups) == 16
    assert rx.counters().duplicates == 16 and rx.counters().ok == 250


@pytest.mark.parametrize("app, actuator, side, want", [
    ("rv_roll", "VALVE_CMD.VALVE", "max", 1),                 # [-1|1]: CCW pair on
    ("rv_roll", "VALVE_CMD.VALVE", "min", -1),
    ("rollout", "STEER_CMD.DELTA_S", "max", 32767),           # 3.2767 rad at 1e-4 rad per count
    ("mrv", "ELEVON_A.D_L", "min", -(1 << 19)),               # -8 rad, 20-bit signed
])
def test_hardover_drives_the_command_signal_to_its_dbc_limit_in_the_window(app, actuator, side, want):
    f = faults_of(app, **WINDOW, **{"fault.kind": "hardover", "fault.actuator": actuator, "fault.hardover": side})
    frame, signal = actuator.split(".")
    seen = [f.command(frame, {signal: 0, "MODE": 1}, k)[signal] for k in range(250)]
    assert seen == [0] * K0 + [want] * (K1 - K0) + [0] * (250 - K1)
    assert f.command("FSW_ACK", {signal: 0}, K0) == {signal: 0} and f.injected["hardover"] == K1 - K0


def test_every_app_has_the_same_fault_settings_with_frame_names_from_its_dbc():
    for app in model_names():
        module = model_module(app)
        keys = [s.key for s in module.SETTINGS if s.key in FAULT_KEYS]
        assert keys == list(FAULT_KEYS), app
        codec = E2ECodec(dbc_path(app))
        signal = next(s for s in module.SETTINGS if s.key == "fault.signal")
        for choice in signal.choices:
            frame, name = choice.split(".")
            assert codec.db.get_message_by_name(frame).get_signal_by_name(name).name == name
        with pytest.raises(SettingError, match="fault.signal"):
            resolve(module.SETTINGS, {"fault.signal": "NO_SUCH.FRAME"})
        with pytest.raises(SettingError, match="fault.bits"):
            resolve(module.SETTINGS, {"fault.bits": 4})  # beyond the CRC's guaranteed detection
