"""localbus flow control with its non-blocking socket (interfaces/can/localbus.py, module docstring).

The socket has no timeout of its own (a socket timeout costs a poll() per sendto and recv):
the sender waits for a full peer queue itself. What the docstring promises, checked here: a
peer that reads late still gets every frame in order (lossless); a peer that never reads makes
``send`` raise :class:`can.CanOperationError` after ``send_timeout`` s, not sooner, not hang;
with ``send_timeout=0`` the frame is dropped and counted in ``tx_overruns``; a frame already
queued is returned by ``recv(0)``.
"""

from __future__ import annotations

import threading
import time

import can
import pytest

from interfaces.can.localbus import LocalBus


def _msg(i: int) -> can.Message:
    return can.Message(arbitration_id=0x100, data=i.to_bytes(8, "little"), is_extended_id=False)


@pytest.fixture
def busdir(tmp_path):
    return str(tmp_path / "bus")


def _fill(a: LocalBus) -> int:
    """Frames sent before the peer's queue was full (the kernel's net.unix.max_dgram_qlen)."""
    n = 0
    while True:
        try:
            a.send(_msg(n))
        except can.CanOperationError:
            return n
        n += 1


def test_never_read_peer_raises_after_send_timeout(busdir):
    a, b = LocalBus(busdir, send_timeout=0.2), LocalBus(busdir)
    try:
        t0 = time.monotonic()
        queued = _fill(a)
        waited = time.monotonic() - t0
        assert queued >= 1
        assert 0.2 <= waited < 2.0  # one send_timeout (plus scheduling), not an endless wait
        got = [b.recv(0) for _ in range(queued)]
        assert [int.from_bytes(m.data, "little") for m in got] == list(range(queued))
        assert b.recv(0) is None  # the frame that timed out was not sent
    finally:
        a.shutdown()
        b.shutdown()


def test_late_reader_gets_every_frame_in_order(busdir):
    a, b = LocalBus(busdir, send_timeout=5.0), LocalBus(busdir)
    n = 200  # many times the kernel's queue of datagrams: the sender waits on it repeatedly
    got = []

    def reader():
        time.sleep(0.05)  # the sender meets a full queue first
        while len(got) < n and (m := b.recv(2.0)) is not None:
            got.append(int.from_bytes(m.data, "little"))
            if len(got) % 50 == 0:
                time.sleep(0.01)  # and again, with the sleep-and-retry part of the wait

    th = threading.Thread(target=reader)
    th.start()
    try:
        for i in range(n):
            a.send(_msg(i))
        th.join(10)
        assert got == list(range(n))
    finally:
        a.shutdown()
        b.shutdown()


def test_lossy_bus_counts_overruns_instead_of_waiting(busdir):
    a, b = LocalBus(busdir, send_timeout=0), LocalBus(busdir)
    try:
        t0 = time.monotonic()
        for i in range(50):
            a.send(_msg(i))
        assert time.monotonic() - t0 < 0.5
        received = 0
        while b.recv(0) is not None:
            received += 1
        assert received >= 1 and a.tx_overruns == 50 - received
    finally:
        a.shutdown()
        b.shutdown()
