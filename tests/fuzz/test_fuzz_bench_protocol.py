"""Fuzzing the lockstep bench protocol of both nodes (``fsw/node.py``, ``plant_sim/node.py``).

Each input is a sequence of frames as a bus could deliver them to one node: TICK / FSW_ACK /
STOP in any order, with any tick numbers, duplicated (an earlier frame delivered again),
frames that only the other side of the bus listens to (another fsw's VALVE_CMD or ACK, another
plant's TICK or sensor frames), sensor / actuator frames with any in-range values, and frames
that fail their E2E check. The fsw side starts with its app in INIT (no sensor frame heard yet).

The oracle re-derives which frames the node must act on from how they were made: a frame
made by a sender's codec passes E2E unless its alive counter equals the last one accepted for
that id (a repeat); a damaged frame never does; a frame of an id the node does not listen to
is ignored. Properties:

* fsw: only an accepted TICK runs the app, and every one does: its actuator frames then
  FSW_ACK echoing the tick, nothing else is ever sent; ``tick_gaps`` counts accepted ticks
  that are not the previous one plus one; STOP is latched; the only exception ever raised is
  the documented :class:`fsw.node.ProtocolError`, exactly for an accepted TICK whose base
  period differs from the app's (the process exits 4).
* plant: an ACK is taken only if it is newer than the last one taken and not for a tick the
  plant has not sent yet; every other ACK is counted in ``stale_acks``; READY sets ``ready``;
  ``acked`` never decreases and never passes the last tick sent. No exception.
"""

from __future__ import annotations

from pathlib import Path

import functools
import random
import socket
from typing import NamedTuple
from unittest import mock

import can
import pytest
from hypothesis import given, strategies as st

from fsw import lookup, main as fsw_main
from fsw.node import RESEND_TICK, FswNode, ProtocolError, READY_TICK
from interfaces.mavlink.telemetry import TelemetryLink
from plant_sim import main as plant_main
from plant_sim.node import PlantNode
from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.dbc_cache import APPS, DBS, new_codec, parsed_dbcs, raw_declared_range
from tools import scenario

#: a scenario of every app with a DBC (the first by name), for its fsw parameters
SCENARIO = {app: min(n for n, path in scenario._paths().items() if path.parent.parent.name == app)
            for app in APPS if (Path(scenario.__file__).parent.parent / "plant_sim" / app / "scenarios").is_dir()}


class RecordingBus:
    """Stands in for the bus: keeps what the node sends."""

    def __init__(self) -> None:
        self.sent: list[can.Message] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.sent.append(msg)


def senders_frames(app: str, sender: str) -> list[str]:
    return [m.name for m in DBS[app].messages if sender in m.senders]


class Event(NamedTuple):
    """One frame on the wire. ``kind``: "frame" (made by the listened-to side's codec),
    "foreign" (a frame only the other side listens to), "repeat" (frame number ``arg`` of the
    made ones again), "damaged" (bit ``arg`` flipped). ``tick``: for TICK / FSW_ACK, the tick
    number, as ("abs", n) or ("rel", offset from the plant's last sent tick); ``base_us``:
    for TICK, the base period (None = the app's); ``begin``: the plant sends its next tick
    first."""

    kind: str
    name: str | None = None
    signals: dict | None = None
    arg: int = 0
    tick: tuple = ("abs", 0)
    base_us: int | None = None
    begin: bool = False


def _raw_value(r: random.Random, lo: int, hi: int) -> int:
    """A raw value in [lo, hi]: an end of the range a quarter of the time each, else any."""
    pick = r.random()
    return lo if pick < 0.25 else hi if pick < 0.5 else r.randint(lo, hi)


def _tick(r: random.Random) -> tuple:
    """("abs", n) with n small, any 32-bit or READY_TICK; or ("rel", -2..3)."""
    pick = r.randrange(4)
    if pick == 0:
        return ("abs", r.randint(0, 30))
    if pick == 1:
        return ("abs", r.choice((0, 2**32 - 1, r.randint(0, 2**32 - 1))))
    if pick == 2:
        return ("abs", READY_TICK)
    return ("rel", r.randint(-2, 3))


@functools.cache  # one strategy per node kind and app
def wire(app: str, own: str, other: str, special: str):
    """Events a node of ``own`` side may receive; ``special`` is the protocol frame it reacts
    to (TICK for the fsw, FSW_ACK for the plant), drawn as often as each other kind.

    Each event is made from one drawn integer (a seed): hypothesis draws up to 25 integers per
    input instead of ~15 values per event, which made the drawing, not the node, the cost of
    an input (issue 14: thousands of inputs per target in the default profile). Hypothesis
    still shrinks a failing input: fewer events, smaller seeds."""
    return st.lists(st.integers(0, 2**64 - 1).map(event_maker(app, own, other, special)), max_size=25)


@functools.cache
def event_maker(app: str, own: str, other: str, special: str):
    """The function of a seed that makes one event of :func:`wire` (also used by the atheris
    harness, ``scripts/fuzz_atheris.py fsw_node``)."""
    mine = senders_frames(app, other)       # frames this node listens to
    foreign = senders_frames(app, own)      # frames only the other side listens to
    ranges = {name: [(sg.name, *raw_declared_range(sg)) for sg in DBS[app].get_message_by_name(name).signals
                     if sg.name not in ("CRC", "ALIVE")] for name in {special, *mine, *foreign}}

    def event(seed: int) -> Event:
        r = random.Random(seed)
        kind = r.randrange(5)
        kind, name = (("frame", special), ("frame", r.choice(mine)), ("foreign", r.choice(foreign)),
                      ("repeat", None), ("damaged", r.choice(mine)))[kind]
        signals = {n: _raw_value(r, lo, hi) for n, lo, hi in ranges[name]} if name else None
        return Event(kind, name, signals, r.randint(0, 63), _tick(r),
                     None if r.random() < 0.5 else _raw_value(r, 1, 65535), r.random() < 0.5)

    return event


class Wire:
    """Turns events into frames and predicts which ones pass the receiver's E2E check: a
    receiver of its own (``rx``, fed every frame of this side in order) says which; the E2E
    rules themselves (duplicates, the sequence window for late frames, ranges) are proven
    against an independent model in ``test_fuzz_can_codec.py``, this test is about what the
    nodes do with the frames that pass."""

    def __init__(self, app: str) -> None:
        self.own, self.other, self.rx = new_codec(app), new_codec(app), new_codec(app)
        self.made: list[can.Message] = []

    def frame(self, e: Event, signals: dict | None) -> tuple[can.Message | None, bool]:
        if e.kind == "repeat":
            if not self.made:
                return None, False
            msg = self.made[e.arg % len(self.made)]
        elif e.kind == "foreign":
            return self.other.encode(e.name, signals), False
        else:
            msg = self.own.encode(e.name, signals)
            if e.kind == "damaged":
                msg.data[e.arg // 8] ^= 1 << (e.arg % 8)  # CRC-8 catches every single-bit error
                assert self.rx.decode(msg) is None
                return msg, False
            self.made.append(msg)
        return msg, self.rx.decode(msg) is not None


def tick_number(tick: tuple, sent: int) -> int:
    kind, n = tick
    return n if kind == "abs" else max(0, sent + n)


@pytest.fixture(scope="module")
def fsw_params():
    return {app: scenario.load(SCENARIO[app]).fsw_params for app in APPS}


_CHECKED_TABLES: dict[tuple, tuple] = {}


def _checked_once(table, size, value_q):
    """``fsw.lookup._checked_table`` run once per constant table (seed 003's 500 aero tables
    take ~50 ms to check per app built); a fresh list each time, as the real one returns."""
    key = (id(table), size, value_q)
    hit = _CHECKED_TABLES.get(key)
    if hit is None or hit[0] is not table:
        hit = _CHECKED_TABLES[key] = (table, _check_table(table, size, value_q))
    return list(hit[1])


_check_table = lookup._checked_table


def new_fsw(app: str, params: dict, sock: socket.socket):
    module = fsw_main.app_module(app)
    table = module.new_param_table()
    assert table.update(params) is None
    tlm = TelemetryLink.from_socket_fd(sock.detach(), modes=module.MODES, params=table)
    with parsed_dbcs(), mock.patch.object(lookup, "_checked_table", _checked_once):
        the_app, codec = fsw_main.build(app, table, tlm)
    bus = RecordingBus()
    return FswNode(the_app, codec, bus), bus, tlm


class FswRun:
    """One fsw node (its app in INIT, a telemetry link over a socketpair) fed events one by one
    under the oracle of the module docstring; :meth:`feed` is False once the node ended with
    the documented ProtocolError (the process would exit 4)."""

    def __init__(self, app: str, params: dict) -> None:
        self.app = app
        a, self._other_end = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.node, self.bus, self.tlm = new_fsw(app, params, a)
        self.line = Wire(app)
        self.expect_ticks = self.expect_gaps = 0
        self.prev_tick = None
        self.stop = False

    def close(self) -> None:
        self.tlm.close()
        self._other_end.close()

    def drain_telemetry(self) -> None:
        """Throw away what the app's telemetry sent so far (a long run fills the socket)."""
        self._other_end.setblocking(False)
        while True:
            try:
                self._other_end.recv(65535)
            except BlockingIOError:
                return

    def feed(self, e: Event) -> bool:
        app, node, bus = self.app, self.node, self.bus
        signals = dict(e.signals) if e.signals is not None else None
        if e.name == "TICK" and e.kind != "foreign":
            signals["TICK"] = tick_number(e.tick, 0)
            signals["BASE_US"] = node.base_us if e.base_us is None else e.base_us
        msg, accepted = self.line.frame(e, signals)
        if msg is None:
            return True
        fid = msg.arbitration_id
        decoded = DBS[app].decode_message(fid, bytes(msg.data), scaling=False, decode_choices=False)
        is_tick = accepted and node.codec.name_of(fid) == "TICK"
        n_sent, n_ticks = len(bus.sent), node.ticks
        with bounded():
            if is_tick and decoded["BASE_US"] != node.base_us:
                with pytest.raises(ProtocolError):
                    node.handle(msg)
                return False  # the process ends here (exit 4)
            node.handle(msg)
        out = bus.sent[n_sent:]
        if not is_tick:
            if node.codec.name_of(fid) == "TICK" and node.codec.last_error in ("crc", "malformed"):
                # a corrupt TICK is answered at once with FSW_ACK(RESEND_TICK): the plant
                # sends it again (resync instead of a watchdog stall, fsw/node.py)
                assert len(out) == 1 and node.codec.name_of(out[0].arbitration_id) == "FSW_ACK"
                ack = DBS[app].decode_message(out[0].arbitration_id, bytes(out[0].data), scaling=False)
                assert ack["TICK"] == RESEND_TICK
            else:
                assert out == []
            assert node.ticks == n_ticks
            return True
        if self.prev_tick is not None and decoded["TICK"] == self.prev_tick:
            # a repeated TICK (the plant re-sends after a corrupt ACK): its ACK again, not run twice
            assert [node.codec.name_of(m.arbitration_id) for m in out] == ["FSW_ACK"]
            assert node.ticks == n_ticks
            return True
        self.expect_ticks += 1
        if self.prev_tick is not None and decoded["TICK"] != self.prev_tick + 1:
            self.expect_gaps += 1
        self.prev_tick = decoded["TICK"]
        self.stop = self.stop or bool(decoded["FLAGS"] & 1)
        # the frames the app has for this tick (seed 003 sends its elevons at the fast
        # loop's ticks only), then the ACK
        tx_names = [name for name, _ in node.app.tx_frames(decoded["TICK"])]
        assert [node.codec.name_of(m.arbitration_id) for m in out] == tx_names + ["FSW_ACK"]
        ack = DBS[app].decode_message(out[-1].arbitration_id, bytes(out[-1].data), scaling=False)
        assert ack["TICK"] == decoded["TICK"]
        assert node.ticks == self.expect_ticks and node.tick_gaps == self.expect_gaps
        assert node.stopped == self.stop and node.last_tick == self.prev_tick
        bus.sent.clear()  # what was sent is checked: a long run keeps no list of it
        return True


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(250)
@given(data=st.data())
def test_fsw_node_acts_on_exactly_the_accepted_ticks(fsw_params, app, data):
    events = data.draw(wire(app, "FSW", "PLANT", "TICK"))
    run = FswRun(app, fsw_params[app])
    try:
        for e in events:
            if not run.feed(e):
                return
    finally:
        run.close()


@pytest.fixture(scope="module")
def models():
    out = {}
    for app in APPS:
        sc = scenario.load(SCENARIO[app])
        with parsed_dbcs():
            out[app] = plant_main.build(app, sc.plant, None)[0]
        out[app].sensor_frames(0)  # warm up outside the per-input bound
    return out


#: found by this test: an ACK of tick 0 before the plant had sent TICK 0 was taken (the
#: lockstep loop would then not have waited for the fsw's answer to tick 0)
ACK_BEFORE_ANY_TICK = [Event("frame", "FSW_ACK", {"HEALTH": 0, "TICK": 0, "EXEC_US": 0}, tick=("abs", 0))]
#: and an ACK of the tick after the one sent
ACK_FROM_THE_FUTURE = [Event("frame", "FSW_ACK", {"HEALTH": 0, "TICK": 0, "EXEC_US": 0}, tick=("rel", 1),
                             begin=True)]


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(250)
@given(data=st.data())
def test_plant_node_takes_only_new_acks_of_ticks_it_sent(models, app, data):
    check_plant(models[app], app, data.draw(wire(app, "PLANT", "FSW", "FSW_ACK")))


@pytest.mark.parametrize("app", APPS)
@pytest.mark.parametrize("events", [ACK_BEFORE_ANY_TICK, ACK_FROM_THE_FUTURE])
def test_plant_node_regressions(models, app, events):
    check_plant(models[app], app, events)


def check_plant(model, app: str, events: list[Event]) -> None:
    bus = RecordingBus()
    node = PlantNode(model, new_codec(app, plant_main.model_module(app).RX_NAMES), bus, 0.001)
    line = Wire(app)
    sent, acked, stale, ready = -1, -1, 0, False
    for e in events:
        if e.begin:
            with bounded():
                node.begin_tick(sent + 1)
            sent += 1
        signals = dict(e.signals) if e.signals is not None else None
        if e.name == "FSW_ACK" and e.kind != "foreign":
            signals["TICK"] = tick_number(e.tick, sent)
        msg, accepted = line.frame(e, signals)
        if msg is None:
            continue
        n_sent = len(bus.sent)
        with bounded():
            node.handle(msg)
        assert len(bus.sent) == n_sent  # the plant answers nothing
        fid = msg.arbitration_id
        if accepted and node.codec.name_of(fid) == "FSW_ACK":
            tick = DBS[app].decode_message(fid, bytes(msg.data), scaling=False)["TICK"]
            if tick == READY_TICK:
                ready = True
            elif tick == RESEND_TICK:
                pass  # a request to send TICK again (answered only while the plant waits): not stale
            elif acked < tick <= sent:
                acked = tick
            else:
                stale += 1
        assert (node.acked, node.stale_acks, node.ready) == (acked, stale, ready)
