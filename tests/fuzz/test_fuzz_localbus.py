"""Fuzzing the localbus datagram parser (``interfaces/can/localbus.py``).

A localbus socket can be written by any process of the user, so the receive side must take
anything: truncated datagrams (shorter than the 14-byte header), oversized ones (longer than
header + 64 data bytes), garbage, and datagrams of another layout (the header has no version
field: a "version 2" header with more fields is just a datagram whose lengths do not add up).
Properties: parsing never raises; a datagram is accepted exactly when it is one a LocalBus
sender can produce (the oracle below re-derives that from the header layout, independently of
``parse_datagram``), and then yields exactly the frame that was packed; everything else is
dropped and counted in ``rx_malformed``; through a real socket, garbage never hides or
reorders the good frames around it.
"""

from __future__ import annotations

import math
import select
import socket
import struct

import can
import pytest
from hypothesis import example, given, strategies as st

from interfaces.can.localbus import LocalBus, parse_datagram
from tests.fuzz.budget import bounded, fuzz_settings

HEADER = struct.Struct("<dIBB")  # the layout LocalBus.send writes: timestamp, id, flags, dlc
FD_LENGTHS = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64}


def well_formed(datagram: bytes) -> bool:
    """Oracle: could LocalBus.send have written this datagram for some valid can.Message?"""
    if len(datagram) < HEADER.size:
        return False
    stamp, arb_id, flags, dlc = HEADER.unpack_from(datagram)
    data = datagram[HEADER.size:]
    ext, rtr, fd = flags & 1, flags & 2, flags & 8
    if flags & ~15 or math.isnan(stamp) or math.isinf(stamp):
        return False
    if arb_id >= (1 << 29 if ext else 1 << 11):
        return False
    if rtr:
        return not fd and not data and dlc <= 8
    return dlc == len(data) and len(data) in (FD_LENGTHS if fd else range(9))


def frame_fields(msg: can.Message) -> tuple:
    return (msg.timestamp, msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame,
            msg.is_error_frame, msg.is_fd, msg.dlc, bytes(msg.data))


def expected_fields(datagram: bytes) -> tuple:
    stamp, arb_id, flags, dlc = HEADER.unpack_from(datagram)
    return (stamp, arb_id, bool(flags & 1), bool(flags & 2), bool(flags & 4), bool(flags & 8),
            dlc, datagram[HEADER.size:])


@st.composite
def packed(draw):
    """Datagrams with a real header: mostly plausible fields, sometimes any."""
    stamp = draw(st.floats(allow_nan=True, allow_infinity=True) | st.floats(0, 1e4))
    arb_id = draw(st.integers(0, 0x7FF) | st.integers(0, 0xFFFFFFFF))
    flags = draw(st.integers(0, 15) | st.integers(0, 255))
    data = draw(st.binary(max_size=8) | st.sampled_from(sorted(FD_LENGTHS)).flatmap(
        lambda n: st.binary(min_size=n, max_size=n)) | st.binary(max_size=80))
    dlc = draw(st.just(len(data) & 0xFF) | st.integers(0, 255))
    return HEADER.pack(stamp, arb_id, flags, dlc) + data


datagrams = st.one_of(
    packed(),
    st.binary(max_size=HEADER.size - 1),                  # truncated header
    st.binary(min_size=HEADER.size + 65, max_size=300),   # oversized
    st.binary(max_size=100),                              # garbage
    # another layout: a version byte and a 64-bit id in front of a header-sized tail
    st.builds(lambda v, tail: struct.pack("<BQ", v, 0x100) + tail, st.integers(0, 255), st.binary(max_size=72)),
)


@fuzz_settings(2000)
@given(datagram=datagrams)
@example(datagram=b"")
@example(datagram=HEADER.pack(float("nan"), 0x100, 0, 8) + bytes(8))   # found: NaN stamp accepted
@example(datagram=HEADER.pack(0.0, 0x100, 0, 8) + bytes(3))            # found: dlc 8 with 3 bytes accepted
@example(datagram=HEADER.pack(0.0, 0x100, 0, 100) + bytes(100))        # found: classic frame of 100 bytes accepted
@example(datagram=HEADER.pack(0.0, 0x100, 0, 200) + bytes(200))        # found: cut to 128 bytes, accepted
@example(datagram=HEADER.pack(0.0, 0xFFFFFFFF, 0, 8) + bytes(8))       # found: 32-bit standard id accepted
def test_parser_accepts_exactly_what_a_sender_can_write(datagram):
    with bounded():
        msg = parse_datagram(datagram, "fuzz")
    if well_formed(datagram):
        assert msg is not None and frame_fields(msg) == expected_fields(datagram)
    else:
        assert msg is None


@pytest.fixture(scope="module")
def bus_pair(tmp_path_factory):
    """A LocalBus receiver, a LocalBus sender and a raw datagram socket, in one bus directory."""
    directory = tmp_path_factory.mktemp("localbus")
    rx = LocalBus(channel=str(directory))
    (rx_path,) = (str(p) for p in directory.iterdir())  # the receiver's socket file
    tx = LocalBus(channel=str(directory))
    raw = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    yield rx, tx, raw, rx_path
    raw.close()
    tx.shutdown()
    rx.shutdown()


@fuzz_settings(60)
@given(junk=st.lists(datagrams, max_size=6), ids=st.lists(st.integers(0, 0x7FF), min_size=1, max_size=3))
def test_garbage_on_the_socket_is_counted_and_never_hides_a_frame(bus_pair, junk, ids):
    rx, tx, raw, rx_path = bus_pair
    before = rx.rx_malformed
    expected = []
    with bounded():
        for i, datagram in enumerate(junk):
            raw.sendto(datagram, rx_path)
            if well_formed(datagram[:HEADER.size + 65]):
                expected.append(expected_fields(datagram))
            if i < len(ids):
                frame = can.Message(arbitration_id=ids[i], data=bytes([i] * 8), is_extended_id=False)
                tx.send(frame)
                expected.append(frame_fields(frame))
        for i in range(len(junk), len(ids)):
            frame = can.Message(arbitration_id=ids[i], data=bytes([i] * 8), is_extended_id=False)
            tx.send(frame)
            expected.append(frame_fields(frame))
        got = []  # a datagram is queued when sendto returns: read until the queue is empty
        while select.select([rx], [], [], 0)[0]:
            msg = rx.recv(0)
            if msg is not None:
                got.append(frame_fields(msg))
    assert got == expected
    assert rx.rx_malformed - before == len(junk) - (len(expected) - len(ids))
