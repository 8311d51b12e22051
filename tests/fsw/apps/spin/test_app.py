"""The spin app (seed 002) fed frames directly (no bus): DBC contract, the selected autopilot
against its float reference, INIT / ACTIVE / FAILSAFE with integrators held, parameters in
flight (topology by name, command), step purity and allocation-freedom of the control task."""

from __future__ import annotations

import math

import pytest

from fsw.apps.spin import app as sp
from fsw.apps.spin import coefficients as C
from fsw.apps.spin.laws import FIN_Q
from interfaces.can.codec import E2ECodec, dbc_path
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure
from tools.spin.design import document_gains
from tools.spin.reference import REFERENCES

ACC_LSB, RATE_LSB = 2.0 ** -11, 2.0 ** -10


@pytest.fixture(scope="module")
def codec():
    return E2ECodec(dbc_path(sp.APP), rx_names=sp.RX_NAMES)


def make_app(codec, **params):
    table = sp.new_param_table()
    assert table.update(params) is None
    return sp.build(table, None, codec, C)


class Feed:
    """Sends the app constant body measurements (wire counts) and a roll angle turning at
    ``bam_per_tick``; ``drop`` / ``invalid`` frame names are left out / flagged invalid."""

    def __init__(self, app, ay=100, az=-300, q=40, r=-25, bam_per_tick=1 << 24):
        self.app, self.k = app, 0
        self.ay, self.az, self.q, self.r = ay, az, q, r
        self.step_bam = bam_per_tick
        self.drop, self.invalid = set(), set()
        self.skew = 0  # added to IMU_RATE's SAMPLE_TICK
        self.roll_age = 0   # taken from ROLL's SAMPLE_TICK (a late, old roll sample)

    def phi(self, k):
        return (k * self.step_bam) & 0xFFFFFFFF

    def tick(self):
        a, k = self.app, self.k
        v = lambda n: 0 if n in self.invalid else 1  # noqa: E731
        if "IMU_ACC" not in self.drop:
            a.on_input("IMU_ACC", {"STATUS": v("IMU_ACC"), "AY": self.ay, "AZ": self.az, "SAMPLE_TICK": k & 0xFFFF})
        if "IMU_RATE" not in self.drop:
            a.on_input("IMU_RATE", {"STATUS": v("IMU_RATE"), "Q": self.q, "R": self.r,
                                    "SAMPLE_TICK": (k + self.skew) & 0xFFFF})
        if "ROLL" not in self.drop:
            a.on_input("ROLL", {"STATUS": v("ROLL"), "PHI": self.phi(k), "SAMPLE_TICK": (k - self.roll_age) & 0xFFFF})
        a.executive.run_tick(k)
        self.k += 1
        return dict(a.tx_frames(k))["FIN_CMD"]

    def run(self, n):
        f = None
        for _ in range(n):
            f = self.tick()
        return f


# -- contract ----------------------------------------------------------------------------

def test_module_contract(codec):
    assert sp.APP == "spin" and sp.MODES == ("INIT", "ACTIVE", "FAILSAFE")
    ids = {p.name for p in sp.PARAMS}
    assert set(sp.SCENARIO_KEYS.values()) <= ids
    assert all(len(p.name) <= 16 for p in sp.PARAMS)
    assert C.DESIGN == {"CTRL_GAINS": 0.0}
    app = make_app(codec)
    assert app.rx_names == sp.RX_NAMES and app.period_s == 1e-3


def test_build_refuses_other_scales_and_tables(codec):
    class Wrong:
        def __init__(self, real):
            self.real = real

        def scale(self, frame, sig):
            return 2 * self.real.scale(frame, sig) if (frame, sig) == ("IMU_ACC", "AZ") else self.real.scale(frame, sig)

        def cycle_time_s(self, frame):
            return self.real.cycle_time_s(frame)

    with pytest.raises(ValueError, match="IMU_ACC.AZ"):
        sp.build(sp.new_param_table(), None, Wrong(codec), C)
    table = sp.new_param_table()
    assert table.update({"CTRL_GAINS": "design"}) is None
    with pytest.raises(ValueError, match="CTRL_GAINS"):
        sp.build(table, None, codec, C)  # the checked-in tables are the document gains


def test_topology_and_gains_take_their_names():
    t = sp.new_param_table()
    for i, name in enumerate(("2B", "2R", "3B", "3R")):
        assert t.update({"CTRL_TOPO": name}) is None
        assert t.get("CTRL_TOPO") == i
    assert t.update({"CTRL_TOPO": "4X"}) is not None
    assert t.update({"CTRL_TOPO": 4}) is not None
    assert t.update({"CTRL_GAINS": "design"}) is None and t.get("CTRL_GAINS") == 1


# -- the law that flies ------------------------------------------------------------------

@pytest.mark.parametrize("topology", ["2B", "2R", "3B", "3R"])
def test_fins_follow_the_float_reference(codec, topology):
    """The app's fins (Q11.20) against the float law of tools.spin.reference fed the real
    values of the same wire samples, the exact sine/cosine and the command: within 3 LSB of
    FIN_Q over 300 ticks (laws: 1 LSB, test_laws; trig 2**-21 times |fin| < 0.1 rad adds < 0.05 LSB;
    the wire's Q13 output is compared separately)."""
    app = make_app(codec, CTRL_TOPO=topology, CMD_G=0.5)
    f = Feed(app)
    ref = REFERENCES[topology](document_gains(), math.pi / 2)
    worst = 0
    for k in range(300):
        frame = f.tick()
        phi = f.phi(k) * 2 * math.pi / 2 ** 32
        ref.step(f.ay * ACC_LSB, f.az * ACC_LSB, f.q * RATE_LSB, f.r * RATE_LSB, 0.0, 0.5,
                 math.sin(phi), math.cos(phi))
        worst = max(worst, abs(app.dp - FIN_Q.from_float(ref.dp)), abs(app.dy - FIN_Q.from_float(ref.dy)))
        assert abs(frame["DP"] * 2 ** 7 - app.dp) <= 2 ** 6 and abs(frame["DY"] * 2 ** 7 - app.dy) <= 2 ** 6
    assert worst <= 3
    assert frame["TOPOLOGY"] == ("2B", "2R", "3B", "3R").index(topology)
    assert app.mode == sp.ACTIVE


def test_command_steps_on_at_t0(codec):
    app = make_app(codec, CTRL_TOPO="2R", CMD_T0=0.05, CMD_G=2.0)
    f = Feed(app, ay=0, az=0, q=0, r=0, bam_per_tick=0)
    f.run(50)
    assert app.azc == 0 and app.dp == 0
    f.run(1)
    assert app.azc == 2 << 20
    # two-loop at phi = 0: dP = K_A K_SS A_c (rad) within 1 LSB
    g = document_gains()
    assert abs(app.dp - FIN_Q.from_float(g.K_A * g.K_SS2 * 2.0)) <= 1


# -- modes -------------------------------------------------------------------------------

def test_init_until_every_input_arrived(codec):
    app = make_app(codec)
    f = Feed(app)
    f.drop = {"ROLL"}
    frame = f.run(10)
    assert app.mode == sp.INIT and frame["DP"] == 0 and frame["DY"] == 0 and frame["MODE"] == sp.INIT
    f.drop = set()
    f.run(1)
    assert app.mode == sp.ACTIVE


@pytest.mark.parametrize("frame_name", ["IMU_ACC", "IMU_RATE", "ROLL"])
def test_failsafe_on_silence_holds_integrators_and_recovers(codec, frame_name):
    app = make_app(codec, CTRL_TOPO="3R")
    f = Feed(app)
    f.run(200)
    law = app.law
    assert law.xp != 0 and app.mode == sp.ACTIVE
    f.drop = {frame_name}
    f.run(3)  # within the 3-tick deadline
    assert app.mode == sp.ACTIVE
    held = (law.xp, law.xy)
    frame = f.run(50)
    assert app.mode == sp.FAILSAFE and frame["MODE"] == sp.FAILSAFE
    assert frame["DP"] == 0 and frame["DY"] == 0            # fins centred
    assert (law.xp, law.xy) == held                          # integrators held
    assert app.health_bits() != 0
    f.drop = set()
    f.run(1)
    assert app.mode == sp.ACTIVE and (law.xp, law.xy) != held  # resumes from the held state
    assert any(t.startswith("FAILSAFE") for _, t in app.events)
    assert app.stats()["inputs"][frame_name]["stale_episodes"] == 1


def test_failsafe_on_corrupt_invalid_and_mismatched_samples(codec):
    app = make_app(codec, CTRL_TOPO="2B")
    f = Feed(app)
    f.run(10)
    app.on_corrupt("IMU_RATE")
    assert f.tick()["MODE"] == sp.FAILSAFE
    assert f.tick()["MODE"] == sp.ACTIVE
    f.invalid = {"IMU_ACC"}
    assert f.tick()["MODE"] == sp.FAILSAFE
    f.invalid = set()
    f.skew = 4  # the two IMU frames carry samples further apart than the 3-tick deadline
    assert f.tick()["MODE"] == sp.FAILSAFE
    f.skew = 0
    assert f.tick()["MODE"] == sp.ACTIVE


def test_a_late_old_roll_sample_is_stale_as_a_silent_one(codec):
    """Issue 9: inputs are aged by their sample's tick, not by their arrival: ROLL arriving every
    tick but sampled 4 ticks earlier is past the 3-tick deadline (HLTH_IMU_TMO): FAILSAFE, fins
    centred, as when it is silent; 3 ticks old is still fresh."""
    app = make_app(codec, CTRL_TOPO="3R")
    f = Feed(app)
    f.run(200)
    f.roll_age = 3
    assert f.run(20)["MODE"] == sp.ACTIVE
    f.roll_age = 4
    frame = f.run(20)
    assert app.mode == sp.FAILSAFE and frame["DP"] == 0 and frame["DY"] == 0
    assert app.health_bits() & sp.HEALTH_ROLL
    f.roll_age = 0
    assert f.run(1)["MODE"] == sp.ACTIVE


# -- parameters in flight ----------------------------------------------------------------

def test_parameters_in_flight(codec):
    app = make_app(codec, CTRL_TOPO="3R")
    f = Feed(app)
    f.run(100)
    three_r = app.laws[3]
    assert app.params.set("CTRL_TOPO", "2R") is None
    assert app.topology == 3                       # applied between ticks, not at once
    f.run(1)
    assert app.topology == 1 and app.law is app.laws[1]
    xi = (three_r.xp, three_r.xy)
    f.run(10)
    assert (three_r.xp, three_r.xy) == xi != (0, 0)  # the 3R law keeps its (held) state
    assert f.tick()["TOPOLOGY"] == 1
    assert app.params.set("CMD_G", 1.0) is None
    f.run(2)
    assert app.azc == 1 << 20
    assert "cannot change in flight" in app.params.set("CTRL_GAINS", 1)


# -- telemetry ---------------------------------------------------------------------------

class Recorder:
    """Stands in for the MAVLink link: records the last call of each message."""

    def __init__(self):
        self.last, self.named, self.text = {}, {}, []

    def register_named_value(self, name):
        assert len(name) <= 10, name  # NAMED_VALUE_FLOAT.name is char[10]

    def attitude(self, ms, *values):
        self.last["ATTITUDE"] = values

    def servo_output_raw(self, usec, outputs):
        self.last["SERVO_OUTPUT_RAW"] = tuple(outputs)

    def named_value_float(self, ms, name, value):
        self.named[name] = value

    def statustext(self, severity, text):
        self.text.append(text)

    def heartbeat(self, *a):
        self.last["HEARTBEAT"] = a

    def sys_status(self, *a):
        self.last["SYS_STATUS"] = a

    def poll(self):
        return 0


def test_mavlink_attitude_fins_and_the_in_and_out_of_plane_acceleration(codec):
    # issue 13: ATTITUDE, SERVO_OUTPUT_RAW for the fins, NAMED_VALUE_FLOAT in-plane /
    # out-of-plane acceleration and topology. At phi = 90 deg the roll-stabilized frame's y is
    # the body's -z and its z the body's y (x~_stab = exp(i phi) x~_body): in-plane (along the
    # inertial-z command) = body A_y, out-of-plane (Im of A~ / i) = -A_y,stab = body A_z.
    table = sp.new_param_table()
    assert table.update({"CTRL_TOPO": "3B", "TLM_HZ": 50}) is None
    rec = Recorder()
    app = sp.build(table, rec, codec, C)
    f = Feed(app, ay=100, az=-300, q=40, r=-25, bam_per_tick=0)
    f.phi = lambda k: 1 << 30  # 90 deg
    frame = f.run(1001)  # telemetry every 20 ticks, heartbeat at tick 1000
    roll, pitch, yaw, p, q, r = rec.last["ATTITUDE"]
    assert roll == pytest.approx(math.pi / 2, abs=1e-9) and (pitch, yaw) == (0.0, 0.0)
    assert q == pytest.approx(40 * RATE_LSB) and r == pytest.approx(-25 * RATE_LSB)
    assert rec.named["a_inplane"] == pytest.approx(100 * ACC_LSB, abs=1e-8)
    assert rec.named["a_outplane"] == pytest.approx(-300 * ACC_LSB, abs=1e-8)
    assert rec.named["topology"] == 2.0 and rec.named["mode"] == sp.ACTIVE
    # fins: 1500 us centred, 500 us per 90 deg, from the fin commands of the telemetry tick
    fin_deg = [math.degrees(v * FIN_Q.lsb) for v in (app.dp, app.dy)]
    assert rec.last["SERVO_OUTPUT_RAW"] == tuple(round(1500 + d * 500 / 90) for d in fin_deg)
    assert rec.named["dP_deg"] == pytest.approx(fin_deg[0]) and frame["MODE"] == sp.ACTIVE
    assert rec.last["HEARTBEAT"] == ("ACTIVE", True, False)
    assert any(t.startswith("ACTIVE: autopilot 3B") for t in rec.text)


# -- purity ------------------------------------------------------------------------------

def test_control_task_is_pure_and_allocation_free(codec):
    assert_step_source_is_pure(sp.SpinApp._control)
    for topology in ("2B", "2R", "3B", "3R"):
        app = make_app(codec, CTRL_TOPO=topology)
        f = Feed(app)
        f.run(20)
        state = {"k": 20}

        def one():
            k = state["k"] = state["k"] + 1
            app.phi = (app.phi + (1 << 24)) & 0xFFFFFFFF
            app.on_input("IMU_ACC", {"STATUS": 1, "AY": 10, "AZ": 20, "SAMPLE_TICK": k & 0xFFFF})
            app.on_input("IMU_RATE", {"STATUS": 1, "Q": 3, "R": 4, "SAMPLE_TICK": k & 0xFFFF})
            app.mon_roll.arrived()
            app._control(k)

        assert_no_allocation(one, n=5_000)
