"""localbus batch datagrams (``LocalBus.send_batch``, ``parse_batch``; module docstring of
interfaces/can/localbus.py): a lockstep tick's frames in one datagram.

What is promised and checked here: a receiving LocalBus hands a batch's frames out one per
``recv``, in the order sent, each the frame that was sent (every kind: classic, extended, remote,
CAN FD); the batch costs one directory check (``lstat``) and one datagram (``sendto``) per peer
instead of one per frame; the single-frame parser still refuses a batch record (the MORE flag
is an unknown flag bit to it); a batch with one bad record is dropped whole and counted once in
``rx_malformed``; more frames than ``_MAX_BATCH`` go as several datagrams, none lost.
"""

from __future__ import annotations

import os
import socket

import can
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interfaces.can import localbus
from interfaces.can.localbus import _FLAG_MORE, _HEADER, _MAX_BATCH, LocalBus, parse_batch, parse_datagram

_FD_LENGTHS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64)  # ISO 11898-1 CAN FD lengths


@pytest.fixture
def pair(tmp_path):
    a, b = LocalBus(str(tmp_path / "bus")), LocalBus(str(tmp_path / "bus"))
    yield a, b
    a.shutdown()
    b.shutdown()


@st.composite
def frames(draw):
    kind = draw(st.sampled_from(("classic", "extended", "remote", "fd")))
    ext = kind == "extended"
    arb = draw(st.integers(0, (1 << 29) - 1 if ext else (1 << 11) - 1))
    stamp = draw(st.floats(0.0, 1e6, allow_nan=False))
    if kind == "remote":
        return can.Message(timestamp=stamp, arbitration_id=arb, is_extended_id=False, is_remote_frame=True,
                           dlc=draw(st.integers(0, 8)))
    n = draw(st.sampled_from(_FD_LENGTHS)) if kind == "fd" else draw(st.integers(0, 8))
    return can.Message(timestamp=stamp, arbitration_id=arb, is_extended_id=ext, is_fd=kind == "fd",
                       data=draw(st.binary(min_size=n, max_size=n)))


def _same(got: can.Message, sent: can.Message) -> bool:
    return (got.timestamp == sent.timestamp and got.arbitration_id == sent.arbitration_id
            and got.is_extended_id == sent.is_extended_id and got.is_remote_frame == sent.is_remote_frame
            and got.is_fd == sent.is_fd and got.dlc == sent.dlc and bytes(got.data) == bytes(sent.data))


@settings(max_examples=60, deadline=None)
@given(st.lists(frames(), min_size=1, max_size=2 * _MAX_BATCH + 3))
def test_batch_frames_come_out_one_per_recv_in_order(tmp_path_factory, sent):
    bus_dir = str(tmp_path_factory.mktemp("bus"))
    a, b = LocalBus(bus_dir), LocalBus(bus_dir)
    try:
        a.send_batch(sent)
        got = [b.recv(0) for _ in sent]
        assert all(m is not None for m in got)
        assert all(_same(g, s) for g, s in zip(got, sent))
        assert b.recv(0) is None  # nothing more than was sent
        assert b.rx_malformed == 0
    finally:
        a.shutdown()
        b.shutdown()


def test_one_lstat_and_one_datagram_per_batch(pair, monkeypatch):
    a, b = pair
    tick = [can.Message(arbitration_id=0x100 + i, data=bytes([i] * 8), is_extended_id=False) for i in range(6)]
    a.send(tick[0])  # the peer list read once (the directory's change settles below)
    b.recv(0)
    calls = {"lstat": 0, "sendto": 0}
    real_lstat = os.lstat

    def counting_lstat(path, *args, **kwargs):
        calls["lstat"] += 1
        return real_lstat(path, *args, **kwargs)

    monkeypatch.setattr(localbus.os, "lstat", counting_lstat)
    sock = a._sock
    sent = []
    a._sock = type("CountingSock", (), {"sendto": lambda self, d, p: (sent.append(d), sock.sendto(d, p))[1]})()
    try:
        a.send_batch(tick)
    finally:
        a._sock = sock
    assert calls["lstat"] == 1  # the directory's inode checked once for the six frames
    assert len(sent) == 1  # one datagram to the one peer
    assert [b.recv(0).arbitration_id for _ in tick] == [m.arbitration_id for m in tick]


def test_single_frame_parser_refuses_a_batch_record():
    record = _HEADER.pack(1.0, 0x100, _FLAG_MORE, 1) + b"\x01"
    assert parse_datagram(record) is None  # flag 16 is beyond the four a single frame may set
    assert parse_batch(record + _HEADER.pack(1.0, 0x101, 0, 1) + b"\x02") is not None


@pytest.mark.parametrize("tail", [
    _HEADER.pack(1.0, 0x800, 0, 1) + b"\x02",   # an 11-bit id beyond 0x7FF
    _HEADER.pack(1.0, 0x101, 0, 3) + b"\x02",   # a dlc longer than the record's data
    _HEADER.pack(1.0, 0x101, 0, 1) + b"\x02\x03",  # a byte after the last record
    _HEADER.pack(1.0, 0x101, _FLAG_MORE, 1) + b"\x02",  # MORE on the last record: cut short
])
def test_batch_with_a_bad_record_is_dropped_whole(pair, tail):
    a, b = pair
    a.send(can.Message(arbitration_id=0x7, data=b"", is_extended_id=False))  # b's peer list, a known
    b.recv(0)
    datagram = _HEADER.pack(1.0, 0x100, _FLAG_MORE, 1) + b"\x01" + tail
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as s:
        s.sendto(datagram, str(b._path))
    assert b.recv(0.05) is None  # not even the first, good record
    assert b.rx_malformed == 1
