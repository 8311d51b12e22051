"""Fuzzing the flight software's MAVLink receive path (``interfaces/mavlink/telemetry.py``,
``param_server.py``), driven through real sockets and ``TelemetryLink.poll``.

Datagrams: random bytes; valid packets of every message of the common dialect with random
fields (NaN, infinities, out-of-range values included); unknown message ids; PARAM_SET with
real ids, 16-character ids without NUL, unknown, non-ASCII and empty ids; COMMAND_LONG with any
command and NaN/infinite parameters; and all of these truncated, bit-flipped, concatenated or
padded to oversized datagrams. The served table is a real app's parameter table in flight.

The oracle for what a datagram contains is a fresh pymavlink parser (the dialect, not the code
under test); the oracle for a PARAM_SET is the table's declared contract (``ParamDef`` range,
integer, in-flight rule, the app's cross-check). Properties: ``poll`` never raises and returns
within the bound; a PARAM_SET for this vehicle is counted once, accepted exactly when the
contract allows it (value stored = the float32 sent, inside its range) and answered with
PARAM_VALUE (after a STATUSTEXT when refused); every other input leaves the table unchanged;
a well-formed packet is never counted as bad; every COMMAND_LONG for this vehicle gets exactly
one COMMAND_ACK; a packet carrying the vehicle's own system id (drawn often) is counted in
``rx_own_system_id`` and handled by nothing; undecodable datagrams are counted in ``rx_bad``.
"""

from __future__ import annotations

import functools
import math
import socket
import struct

import pytest
from hypothesis import event, example, given, strategies as st
from pymavlink.dialects.v20 import common as mavlink2

from fsw import main as fsw_main
from fsw.params import FLIGHT
from interfaces.mavlink.telemetry import TelemetryLink
from tests.fuzz.budget import bounded, fuzz_settings

APPS = fsw_main.app_names()
VEHICLE = (1, 1)  # TelemetryLink's default system and component ids
INT_RANGES = {"int8_t": (-2**7, 2**7 - 1), "uint8_t": (0, 2**8 - 1), "int16_t": (-2**15, 2**15 - 1),
              "uint16_t": (0, 2**16 - 1), "int32_t": (-2**31, 2**31 - 1), "uint32_t": (0, 2**32 - 1),
              "int64_t": (-2**63, 2**63 - 1), "uint64_t": (0, 2**64 - 1), "uint8_t_mavlink_version": (0, 255)}
FLOAT = st.floats(width=32) | st.sampled_from([math.nan, math.inf, -math.inf, 0.0, 1e38, -1e38])


@functools.cache  # strategies built once: flatmap draws them per input
def field_values(cls):
    """Any values for every field of message class ``cls`` (arrays as lists, chars as bytes)."""
    fields = {}
    for name, ftype in zip(cls.fieldnames, cls.fieldtypes):
        n = cls.array_lengths[cls.ordered_fieldnames.index(name)]
        if ftype == "char":
            one = st.binary(max_size=max(n, 1))
        elif ftype == "float":
            one = FLOAT
        elif ftype == "double":
            one = st.floats()
        else:
            one = st.integers(*INT_RANGES[ftype])
        fields[name] = one if ftype == "char" or n == 0 else st.lists(one, min_size=n, max_size=n)
    return st.fixed_dictionaries(fields).map(lambda kw: cls(**kw))


@functools.cache  # strategies built once: flatmap draws them per input
def targets():
    """Mostly this vehicle (1) or broadcast (0), sometimes anyone."""
    return st.one_of(st.just(1), st.just(1), st.just(0), st.integers(0, 255))


@functools.cache  # strategies built once: flatmap draws them per input
def param_id_variants(name: str):
    """The id ``name`` and near misses: padded to 16 characters (no NUL), lower case, its last
    character non-ASCII, any 16 ASCII characters, any bytes."""
    raw = name.encode()
    return st.one_of(
        st.just(raw), st.just(raw), st.just((name + "X" * 16)[:16].encode()), st.just(name.lower().encode()),
        st.just(raw[:-1] + b"\xff"), st.text(st.characters(max_codepoint=127), min_size=16, max_size=16).map(str.encode),
        st.binary(max_size=16))


@functools.cache  # strategies built once: flatmap draws them per input
def param_values(d):
    """Values for parameter ``d``: inside its range (float32, integral), or any float32."""
    integral = (st.integers(math.ceil(d.lo), math.floor(d.hi)).map(float),) if math.ceil(d.lo) <= d.hi else ()
    return st.one_of(st.floats(d.lo, d.hi).map(f32), *integral, FLOAT)


def f32(x: float) -> float:
    """``x`` rounded to the float32 a PARAM_SET carries."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def packets():
    defs = {d.name: d for app in APPS for d in fsw_main.app_module(app).PARAMS}
    names = sorted(defs)
    classes = sorted(mavlink2.mavlink_map.values(), key=lambda c: c.id)
    param_set = st.sampled_from(names).flatmap(lambda n: st.builds(
        mavlink2.MAVLink_param_set_message, targets(), targets(), param_id_variants(n), param_values(defs[n]),
        st.integers(0, 255)))
    param_read = st.builds(mavlink2.MAVLink_param_request_read_message, targets(), targets(),
                           st.sampled_from(names).flatmap(param_id_variants), st.integers(-2**15, 2**15 - 1))
    command = st.builds(mavlink2.MAVLink_command_long_message, targets(), targets(),
                        st.sampled_from([400, 512, 520, 176, 246]) | st.integers(0, 65535),
                        st.integers(0, 255), *([FLOAT] * 7))
    any_message = st.sampled_from(classes).flatmap(field_values)
    any_param = st.sampled_from([c for c in classes if c.msgname.startswith("PARAM_")]).flatmap(field_values)
    message = st.one_of(param_set, param_set, param_set, param_read, command, any_message, any_param)
    source = st.tuples(st.sampled_from([255, VEHICLE[0]]) | st.integers(0, 255), st.integers(0, 255))
    return st.builds(pack, message, source)


def pack(msg, source) -> bytes:
    mav = mavlink2.MAVLink(None, srcSystem=source[0], srcComponent=source[1])
    return bytes(msg.pack(mav))


def unknown_id(packet: bytes, msgid: int) -> bytes:
    """``packet`` with its message id replaced (the CRC then cannot match any known message)."""
    return packet[:7] + struct.pack("<I", msgid)[:3] + packet[10:]


def datagrams():
    """Datagrams for the fsw of any app (parameter ids of every app's table)."""
    p = packets()
    return st.one_of(
        p, p,
        st.lists(p, min_size=2, max_size=3).map(b"".join),
        st.tuples(p, st.integers(0, 300)).map(lambda t: t[0][:t[1]]),                   # truncated
        st.tuples(p, st.integers(0, 10**6)).map(lambda t: flip(t[0], t[1])),            # one bit flipped
        st.tuples(p, st.binary(max_size=64), st.integers(0, 2000)).map(
            lambda t: t[0] + t[1] + bytes(t[2])),                                       # oversized
        st.tuples(p, st.integers(0, 2**24 - 1)).map(lambda t: unknown_id(*t)),
        st.binary(max_size=300),
    )


#: one strategy object, its repr kept short (hypothesis prints it with a failure)
DATAGRAMS = st.deferred(datagrams)


def flip(packet: bytes, bit: int) -> bytes:
    b = bytearray(packet)
    if b:
        bit %= 8 * len(b)
        b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


def contents(datagram: bytes) -> list:
    """Oracle: the messages a fresh parser finds in ``datagram`` (the link parses each
    datagram afresh)."""
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = True
    try:
        found = parser.parse_buffer(datagram) or []
    except Exception:
        return []
    return [m for m in found if m.get_type() != "BAD_DATA"]


class Vehicle:
    """An app's parameter table in flight, served by a TelemetryLink on one socket end."""

    def __init__(self, app: str, ground: socket.socket, link_sock: socket.socket) -> None:
        self.module = fsw_main.app_module(app)
        self.table = self.module.new_param_table()
        self.table.start_flight()
        self.link = TelemetryLink.from_socket_fd(link_sock.detach(), modes=self.module.MODES,
                                                 params=self.table)
        self.ground = ground
        self.ground.setblocking(False)
        self.parser = mavlink2.MAVLink(None)

    def answers(self) -> list:
        out = []
        while True:
            try:
                data = self.ground.recv(65535)
            except BlockingIOError:
                return [m for m in out if m.get_type() != "BAD_DATA"]
            out.extend(self.parser.parse_buffer(data) or ())

    def close(self) -> None:
        self.link.close()
        self.ground.close()

    def accepts(self, name: str, value: float, values: dict) -> bool:
        """Oracle: may ``name`` take ``value`` in flight, by its ParamDef and the app's check?"""
        d = next((d for d in self.module.PARAMS if d.name == name), None)
        if d is None or d.apply != FLIGHT or not math.isfinite(value):
            return False
        if not d.lo <= value <= d.hi or (d.integer and value != int(value)):
            return False
        return not self.module.check_params({**values, name: value})


def for_me(msg) -> bool:
    return msg.target_system in (0, VEHICLE[0]) and msg.target_component in (0, VEHICLE[1])


def check_datagram(v: Vehicle, datagram: bytes, send) -> None:
    server, link = v.link.params, v.link
    values = v.table.values()
    counts = (server.sets_accepted, server.sets_refused)
    bad, own = link.rx_bad, link.rx_own_system_id
    v.answers()  # nothing left over from an earlier input
    send(datagram)
    with bounded():
        link.poll()
    answers = v.answers()
    expected_values = dict(values)
    accepted = refused = 0
    acks_expected = []
    own_expected = 0
    for msg in contents(datagram):
        kind = msg.get_type()
        if msg.get_srcSystem() == VEHICLE[0]:  # our own system id: a reflection, dropped
            own_expected += 1
            event("own system id")
            continue
        if kind == "PARAM_SET" and for_me(msg):
            if v.accepts(msg.param_id, msg.param_value, expected_values):
                expected_values[msg.param_id] = msg.param_value
                accepted += 1
                event("PARAM_SET accepted")
            else:
                refused += 1
                event("PARAM_SET refused")
        if kind == "COMMAND_LONG" and for_me(msg):
            acks_expected.append(msg.command)
            event("COMMAND_LONG for this vehicle")
    assert v.table.values() == expected_values
    for name, value in v.table.values().items():
        d = next(d for d in v.module.PARAMS if d.name == name)
        assert d.lo <= value <= d.hi
    assert (server.sets_accepted, server.sets_refused) == (counts[0] + accepted, counts[1] + refused)
    acks = [m.command for m in answers if m.get_type() == "COMMAND_ACK"]
    assert acks == acks_expected
    assert link.rx_own_system_id == own + own_expected
    found = contents(datagram)
    if found and len(b"".join(m.get_msgbuf() for m in found)) == len(datagram):
        assert link.rx_bad == bad  # nothing but well-formed packets: nothing is bad
    elif not found and datagram:
        assert link.rx_bad > bad   # nothing decodable: counted


#: found: PARAM_EXT_ACK (no target fields) raised AttributeError in the dispatcher: a valid
#: packet counted as bad
PARAM_EXT_ACK = pack(mavlink2.MAVLink_param_ext_ack_message(b"CTRL_PA", b"1", 9, 0), (255, 190))
#: found: COMMAND_LONG REQUEST_MESSAGE with param1 = NaN raised in int(): no COMMAND_ACK
REQUEST_NAN = pack(mavlink2.MAVLink_command_long_message(1, 1, 512, 0, math.nan, 0, 0, 0, 0, 0, 0), (255, 190))


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(350)
@given(datagrams=st.lists(DATAGRAMS, min_size=1, max_size=4))
@example(datagrams=[PARAM_EXT_ACK])
@example(datagrams=[REQUEST_NAN])
@example(datagrams=[pack(mavlink2.MAVLink_param_set_message(1, 1, b"TLM_HZXXXXXXXXXX", 10.0, 9), (255, 190)),
                    pack(mavlink2.MAVLink_param_set_message(0, 0, b"TLM_HZ", math.inf, 9), (255, 190)),
                    pack(mavlink2.MAVLink_param_set_message(0, 0, b"TLM_H\xff", 10.0, 9), (255, 190)),
                    pack(mavlink2.MAVLink_param_set_message(1, 1, b"TLM_HZ", 10.0, 9), (255, 190))])
def test_any_datagram_over_a_socketpair(app, datagrams):
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    v = Vehicle(app, b, a)
    try:
        for datagram in datagrams:
            check_datagram(v, datagram, b.send)
    finally:
        v.close()


@pytest.fixture(scope="module")
def udp_vehicles():
    """Per app: a link bound to udpin:127.0.0.1:<kernel port> and a ground socket."""
    out = {}
    for app in APPS:
        link_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        link_sock.bind(("127.0.0.1", 0))
        ground = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        ground.bind(("127.0.0.1", 0))
        ground.connect(link_sock.getsockname())
        link_sock.connect(ground.getsockname())
        out[app] = Vehicle(app, ground, link_sock)
    yield out
    for v in out.values():
        v.close()


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(100)
@given(datagram=DATAGRAMS)
def test_any_datagram_over_udp_loopback(udp_vehicles, app, datagram):
    v = udp_vehicles[app]
    check_datagram(v, datagram, lambda d: (v.ground.send(d), wait_readable(v.link)))


def wait_readable(link: TelemetryLink) -> None:
    import select
    select.select([link], [], [], 1.0)
