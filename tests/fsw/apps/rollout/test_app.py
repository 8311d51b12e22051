"""The rollout app (seed 001): DBC contract, parameters, modes and safe states driven by fed
frames (no bus: on_input / executive.run_tick / tx_frames), steering-failure detection,
step purity of its 1 kHz and 100 Hz tasks, and the float-chain swap."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from fsw.apps.rollout import app as ro
from fsw.apps.rollout import coefficients as C
from fsw.apps.rollout.brake_pressure import VALVE_TRAVEL_M, SPOOL_LSB_M
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.rollout.float_reference import FloatRolloutChain
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

RETURN = -round(VALVE_TRAVEL_M / SPOOL_LSB_M)   # spool at full return travel, VALVE_CMD counts


@pytest.fixture(scope="module")
def codec():
    return E2ECodec(dbc_path(ro.APP), rx_names=ro.RX_NAMES)


class Bench:
    """Feeds the app frames as the plant would (raw integers), with a float steering actuator
    H_steer = 2700/((s+20)(s+135)) (ZOH at 1 kHz) answering STEER_POS unless ``stuck``."""

    def __init__(self, app, nose=36400, wheel=36000, p=300):
        self.app, self.k = app, 0
        self.nose, self.wheel, self.p = nose, wheel, p
        self.psi, self.y = 0, 0
        self.drop = set()
        self.invalid = set()
        self.stuck = None
        self.late = {}  # frame (or "INS") -> its frames carry the sample of this many ticks ago
        num, den = signal.cont2discrete(([2700.0], np.polymul([1, 20], [1, 135])), 1e-3, "zoh")[:2]
        self.b, self.a = np.ravel(num), den
        self.zi = np.zeros(2)
        self.meas_s = 0.0

    def tick(self):
        app, k = self.app, self.k
        st = lambda n: 0 if n in self.invalid else 1  # noqa: E731
        t = lambda n: (k - self.late.get(n, 0)) & 0xFFFF  # noqa: E731  SAMPLE_TICK: low 16 bits
        if "WHEEL_SPEED" not in self.drop:
            app.on_input("WHEEL_SPEED", {"STATUS": st("WHEEL_SPEED"), "W_LEFT": self.wheel,
                                         "W_RIGHT": self.wheel, "SAMPLE_TICK": t("WHEEL_SPEED")})
        if "WHEEL_NOSE" not in self.drop:
            app.on_input("WHEEL_NOSE", {"STATUS": st("WHEEL_NOSE"), "W_NOSE": self.nose, "SAMPLE_TICK": t("WHEEL_NOSE")})
        if "BRAKE_PRESS" not in self.drop:
            app.on_input("BRAKE_PRESS", {"STATUS": st("BRAKE_PRESS"), "P_LEFT": self.p, "P_RIGHT": self.p,
                                         "SAMPLE_TICK": t("BRAKE_PRESS")})
        if "STEER_POS" not in self.drop:
            meas = self.stuck if self.stuck is not None else round(self.meas_s)
            app.on_input("STEER_POS", {"STATUS": 1, "DELTA_S": meas, "DELTA_R": 0, "SAMPLE_TICK": t("STEER_POS")})
        if k % 10 == 0 and "INS" not in self.drop:
            app.on_input("INS_NAV", {"STATUS": st("INS"), "PSI": self.psi, "R": 0, "SAMPLE_TICK": t("INS")})
            app.on_input("INS_VEL", {"STATUS": 1, "VX": 5000, "SAMPLE_TICK": t("INS")})
            app.on_input("INS_POS", {"STATUS": 1, "Y": self.y, "X": 0, "SAMPLE_TICK": t("INS")})
        app.executive.run_tick(k)
        frames = dict(app.tx_frames(k))
        y, self.zi = signal.lfilter(self.b, self.a, [frames["STEER_CMD"]["DELTA_S"]], zi=self.zi)
        self.meas_s = float(y[0])
        self.k += 1
        return frames

    def run(self, n):
        f = None
        for _ in range(n):
            f = self.tick()
        return f


def make_app(codec, **params):
    table = ro.new_param_table()
    assert table.update(params) is None
    return ro.build(table, None, codec, C)


# -- contract ----------------------------------------------------------------------------

def test_module_contract(codec):
    assert ro.APP == "rollout" and ro.BASE_HZ == 1000
    assert ro.MODES == ("INIT", "ACTIVE", "DEGRADED", "SAFE")
    assert "TICK" in ro.RX_NAMES
    names = {p.name for p in ro.PARAMS}
    assert all(len(n) <= 16 for n in names)
    assert set(ro.SCENARIO_KEYS.values()) <= names
    for key in ("control.steer_enable", "control.brake_on_s", "control.slip_target",
                "control.rudder_enable", "control.diffbrake_enable"):
        assert key in ro.SCENARIO_KEYS
    app = make_app(codec)
    assert app.rx_names == ro.RX_NAMES and app.period_s == 1e-3
    groups = {g.name: g.divisor for g in app.executive.groups}
    assert groups["control"] == 1 and groups["guidance"] == 10


def test_build_refuses_a_dbc_scale_mismatch(codec):
    class Wrong:
        def scale(self, frame, sig):
            return 0.1 if (frame, sig) == ("BRAKE_PRESS", "P_LEFT") else codec.scale(frame, sig)

        def cycle_time_s(self, frame):
            return codec.cycle_time_s(frame)
    with pytest.raises(ValueError, match="P_LEFT"):
        ro.build(ro.new_param_table(), None, Wrong(), C)


def test_build_checks_every_sensor_frame_and_its_sample_tick(codec):
    # the contract check covers the split frames: each sensor frame's period and SAMPLE_TICK
    assert set(ro.SAMPLED_FRAMES) <= set(ro.LAW_PERIODS)
    for frame in ro.SAMPLED_FRAMES:
        assert ro.LAW_SCALES[(frame, "SAMPLE_TICK")] == 1.0

    class Wrong:
        def scale(self, frame, sig):
            return codec.scale(frame, sig)

        def cycle_time_s(self, frame):
            return 0.01 if frame == "WHEEL_NOSE" else codec.cycle_time_s(frame)
    with pytest.raises(ValueError, match="WHEEL_NOSE"):
        ro.build(ro.new_param_table(), None, Wrong(), C)


def test_parameter_refusals():
    t = ro.new_param_table()
    assert "out of range" in t.set("CTRL_SLIP", 0.9)
    assert "STR_FAIL_TOL" in t.set("STR_FAIL_TOL", 0.3)        # >= STR_LIM 0.1745
    assert "divide" in t.set("TLM_HZ", 7)
    assert t.set("AX_RUDDER_EN", 0.5) is not None               # integer parameter
    assert t.get("CTRL_SLIP") == 0.1 and t.generation == 0      # untouched


def test_tx_frames_encode_on_the_wire(codec):
    b = Bench(make_app(codec))
    b.psi = 30
    frames = b.run(2500)
    for name, sig in frames.items():
        codec.encode(name, dict(sig))                             # raises if out of range
    assert set(frames) == {"VALVE_CMD", "STEER_CMD"}
    assert frames["VALVE_CMD"]["MODE"] == ro.ACTIVE and frames["STEER_CMD"]["AXES"] == 7


# -- modes and safe states ---------------------------------------------------------------

def test_init_until_every_input_seen(codec):
    app = make_app(codec)
    b = Bench(app)
    b.drop = {"INS"}
    f = b.run(50)
    assert app.mode == ro.INIT and f["STEER_CMD"]["AXES"] == 0
    b.drop = set()
    b.run(20)
    assert app.mode == ro.ACTIVE


def test_wheel_speed_loss_releases_the_brakes(codec):
    app = make_app(codec, CTRL_BRAKE_ON=0.1)
    b = Bench(app)
    b.run(600)
    assert app.chain.t_left > 0                     # braking
    b.drop = {"WHEEL_SPEED"}
    f = b.run(10)
    assert app.mode == ro.SAFE
    assert f["VALVE_CMD"]["XV_LEFT"] == f["VALVE_CMD"]["XV_RIGHT"] == RETURN
    assert f["VALVE_CMD"]["MODE"] == ro.SAFE and app.health_bits() & ro.HEALTH_WHEELS
    assert any("SAFE: wheel speeds lost" in t for _, t in app.events)
    b.drop = set()
    b.run(5)
    assert app.mode == ro.ACTIVE and app.health_bits() == 0
    assert app.mode_changes == 3                    # INIT->ACTIVE->SAFE->ACTIVE


def _react(codec, frame, late=None, drop=False, before=600, n=40):
    """Mode, health bits, the last commands and the events of an app whose ``frame`` goes
    silent (``drop``) or is delivered every tick with a sample ``late`` ticks old, for ``n``
    ticks after ``before`` healthy ones; then ``n`` healthy ticks again."""
    app = make_app(codec, CTRL_BRAKE_ON=0.1)
    b = Bench(app)
    b.psi = -40
    b.run(before)
    if drop:
        b.drop = {frame}
    else:
        b.late = {frame: late}
    f = b.run(n)
    during = (app.mode, app.health_bits(), f, list(app.events))
    b.drop, b.late = set(), {}
    b.run(n)
    return during, app.mode


@pytest.mark.parametrize("frame, late", [("WHEEL_SPEED", 4), ("BRAKE_PRESS", 4), ("STEER_POS", 4),
                                         ("WHEEL_NOSE", 4), ("INS", 31)])
def test_a_late_old_sample_is_stale_as_a_silent_frame(codec, frame, late):
    # Issue 9: freshness by the sample's own SAMPLE_TICK. Deadlines: HLTH_FAST_TMO 3 ms = 3 ticks,
    # HLTH_INS_TMO 30 ms = 30 ticks; a sample one tick older than that, arriving on time every
    # tick, must get exactly the reaction of the frame going silent (mode, HEALTH bits, commands,
    # events), and control must come back when fresh samples do.
    silent, back_s = _react(codec, frame, drop=True)
    stale, back_l = _react(codec, frame, late=late)
    assert stale[:3] == silent[:3]
    assert silent[0] != ro.ACTIVE                      # the silence is a reaction at all
    assert [t for _, t in stale[3]] == [t for _, t in silent[3]]
    # when: the silent input goes stale one deadline after its last sample (tick 599); so does
    # the late one: its first late samples are older than the newest taken (599) and refused
    # (out of order, fsw.health.InputMonitor.accept), the later ones are past the deadline
    deadline = late - 1
    assert [k for k, _ in silent[3]][1:] == [599 + deadline + 1 if frame != "INS" else 590 + deadline + 1]
    assert [k for k, _ in stale[3]][1:] == [k for k, _ in silent[3]][1:]
    assert back_s == back_l == ro.ACTIVE


@pytest.mark.parametrize("frame, late", [("WHEEL_SPEED", 3), ("INS", 20)])
def test_a_sample_within_its_deadline_is_fresh(codec, frame, late):
    (mode, bits, _, _), _ = _react(codec, frame, late=late)
    assert mode == ro.ACTIVE and bits == 0


def test_sample_tick_unwraps_the_low_16_bits():
    # the tick nearest now with those low bits: across the 2**16 wrap too (65.536 s at 1 kHz)
    assert ro.sample_tick(70000, (70000 - 5) & 0xFFFF) == 69995
    assert ro.sample_tick(65536 + 2, 65535) == 65535
    assert ro.sample_tick(65536 + 2, 1) == 65537
    assert ro.sample_tick(100, 100) == 100
    assert ro.sample_tick(3, 65535) == 0               # before the first tick: the earliest
    # a plant ahead of the fsw (realtime): a sample 2 ticks ahead is ahead, not 65,534 old
    assert ro.sample_tick(70000, (70000 + 2) & 0xFFFF) == 70002
    # ages up to 32,767 ticks are read exactly; the deadlines are at most 1 s (HLTH_INS_TMO)
    assert ro.sample_tick(200000, (200000 - 32767) & 0xFFFF) == 200000 - 32767
    assert max(p.hi for p in ro.PARAMS if p.name.startswith("HLTH_")) * ro.BASE_HZ < 32768


def test_a_sample_ahead_of_the_fsw_counts_as_taken_now(codec):
    # realtime: the plant's tick runs ahead of the fsw's; its samples must not read as stale
    app = make_app(codec)
    b = Bench(app)
    b.run(100)
    b.late = {"WHEEL_SPEED": -2, "INS": -2}
    b.run(50)
    assert app.mode == ro.ACTIVE and app.health_bits() == 0


def test_invalid_or_corrupt_pressure_is_safe_too(codec):
    app = make_app(codec, CTRL_BRAKE_ON=0.1)
    b = Bench(app)
    b.run(300)
    b.invalid = {"BRAKE_PRESS"}
    f = b.run(1)
    assert app.mode == ro.SAFE and f["VALVE_CMD"]["XV_LEFT"] == RETURN
    b.invalid = set()
    b.run(1)
    assert app.mode == ro.ACTIVE
    app.on_corrupt("BRAKE_PRESS")
    f = b.tick()
    assert app.mode == ro.SAFE and f["VALVE_CMD"]["XV_RIGHT"] == RETURN
    assert app.stats()["inputs"]["BRAKE_PRESS"]["corrupt_frames"] == 1


def test_ins_loss_neutralizes_steering_and_rudder_but_keeps_braking(codec):
    app = make_app(codec, CTRL_BRAKE_ON=0.1)
    b = Bench(app)
    b.psi = -40                                        # nose 0.23 deg left: axes act
    b.run(1000)
    f = b.tick()
    assert f["STEER_CMD"]["DELTA_S"] != 0 and f["STEER_CMD"]["DELTA_R"] != 0
    b.drop = {"INS"}
    f = b.run(40)
    assert app.mode == ro.DEGRADED and app.health_bits() & ro.HEALTH_INS
    assert f["STEER_CMD"] == {"AXES": 0, "DELTA_S": 0, "DELTA_R": 0}
    assert app.chain.dc == 0 and app.chain.t_left == app.chain.t_right > 0   # symmetric braking
    assert any("INS lost" in t for _, t in app.events)


def test_commanded_axis_failure_others_carry_on(codec):
    app = make_app(codec, AX_RUDDER_EN=0)
    b = Bench(app)
    b.psi = -40
    f = b.run(500)
    assert app.mode == ro.DEGRADED and f["STEER_CMD"]["AXES"] == ro.AXIS_STEER | ro.AXIS_DIFF
    assert f["STEER_CMD"]["DELTA_R"] == 0 and f["STEER_CMD"]["DELTA_S"] > 0
    assert app.stats()["axes"]["rudder"] == {"enabled": False, "active": False}


def test_stuck_steering_is_detected_and_dropped(codec):
    app = make_app(codec)
    b = Bench(app)
    b.psi = -40
    b.run(3000)                                        # healthy actuator: no false alarm
    assert not app.steer_mon.failed and app.mode == ro.ACTIVE
    b.stuck = 0                                        # jams at neutral
    b.psi = -400                                       # 2.3 deg heading error: a real demand
    n = 0
    while not app.steer_mon.failed and n < 3000:
        f = b.tick()
        n += 1
    assert app.steer_mon.failed
    assert n < 600                                     # within STR_FAIL_TIME 0.3 s + actuator lag
    f = b.tick()
    assert f["STEER_CMD"]["DELTA_S"] == 0 and f["STEER_CMD"]["AXES"] == ro.AXIS_RUDDER | ro.AXIS_DIFF
    assert f["STEER_CMD"]["DELTA_R"] != 0 and app.mode == ro.DEGRADED
    assert app.health_bits() & ro.HEALTH_STEER_FAIL
    assert any("steering axis FAILED" in t for _, t in app.events)


# -- purity, float swap ------------------------------------------------------------------

def test_tasks_are_pure_and_allocation_free(codec):
    for f in (ro.RolloutApp._control, ro.RolloutApp._guidance, ro.RolloutApp._health,
              ro.SteeringMonitor.step):
        assert_step_source_is_pure(f)
    app = make_app(codec, CTRL_BRAKE_ON=0.0)
    b = Bench(app)
    b.psi = -20
    b.run(50)
    state = {"k": 100}

    def one():
        k = state["k"] = state["k"] + 1
        app.executive.run_tick(k * 10)            # control + guidance (telemetry off: None)
    assert_no_allocation(one, n=10_000)


def test_float_chain_swap(codec):
    fx = Bench(make_app(codec, CTRL_BRAKE_ON=0.1))
    fl_app = make_app(codec, CTRL_BRAKE_ON=0.1)
    fl_app.use_chain(FloatRolloutChain)
    fl = Bench(fl_app)
    assert isinstance(fl_app.chain, FloatRolloutChain)
    for b in (fx, fl):
        b.psi = -40
    transition = []
    for _ in range(1500):
        a, c = fx.tick(), fl.tick()
        transition.append(fx.app.chain.transition.value)
        # same inputs (the stand-in actuator answers each from its own command): steering to
        # 3 LSB (1e-4 rad; 2 LSB of the kernel, 1 of the actuator echo rounding) plus, while the
        # transition moves the reference by fractions of a PSI_FINE count per tick, its rounding
        # to the count (the controllers' input word): each count it steps kicks the steering
        # command by the controller's high-frequency gain, about 7 LSB for one tick (0.04 deg,
        # filtered out by the 20 / 135 rad/s actuator; the float twin is unquantized).
        # Measured 9 LSB (rudder 40 LSB, 0.23 deg)
        assert abs(a["STEER_CMD"]["DELTA_S"] - c["STEER_CMD"]["DELTA_S"]) <= 10
    # the transition started at the measured heading's difference from the command (-40 INS
    # counts, -10240 PSI_FINE counts) and decays as (1 + wn t) e^(-wn t) at wn = 2 rad/s
    start = next(i for i, v in enumerate(transition) if v)
    left = transition[-1] / -10240
    t = (len(transition) - start) * 1e-3
    assert abs(left - (1 + 2 * t) * math.exp(-2 * t)) < 0.01
    assert fl_app.stats()["mode"] == "ACTIVE"


# -- touchdown detection (weight on wheels from the main-wheel speeds) ------------------------

def test_brakes_arm_at_detected_touchdown_plus_brake_on_time(codec):
    """The brake-on time counts from the detected touchdown, not from the plant's tick 0: with
    the main wheels standing still (in the air) for 300 ms the brakes stay at return, and they
    arm CTRL_BRAKE_ON after the first tick the wheels turned (5 confirming ticks above 2 rad/s)."""
    from fsw.apps.rollout.touchdown import WOW_CONFIRM_TICKS
    app = make_app(codec, CTRL_BRAKE_ON=0.2)
    bench = Bench(app, wheel=0)
    bench.run(300)
    assert app.touchdown.tick_td == -1
    bench.wheel = 36000                 # 180 rad/s: on the runway from tick 300
    bench.run(WOW_CONFIRM_TICKS + 10)
    assert app.touchdown.tick_td == 300
    bench.run(300 + 200 - bench.k - 1)  # up to tick 498: not yet armed
    assert bench.tick()["VALVE_CMD"]["XV_LEFT"] == RETURN
    bench.run(5)                        # armed from tick 500: the pressure loop drives the spool
    assert bench.tick()["VALVE_CMD"]["XV_LEFT"] != RETURN


def test_touchdown_needs_confirming_ticks_and_healthy_wheels():
    from fsw.apps.rollout.touchdown import TouchdownDetector
    td = TouchdownDetector(confirm_ticks=5)
    spin = td.spin
    for k in range(4):                  # a 4-tick blip is not a touchdown
        assert td.step(k, spin, 0, 1) == 0
    assert td.step(4, 0, 0, 1) == 0
    for k in range(10, 20):             # an unhealthy wheel-speed frame is no evidence
        assert td.step(k, spin, spin, 0) == 0
    for k in range(30, 35):
        td.step(k, 0, spin, 1)
    assert td.tick_td == 30
    assert td.step(99, 0, 0, 1) == 1    # latched
