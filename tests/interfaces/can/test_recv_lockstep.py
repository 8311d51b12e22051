"""interfaces.can.pacing.recv_lockstep: poll, then sleep; the same frames and timeout as bus.recv.

Its docstring: a frame already queued or arriving within the poll window is returned (in
order); with nothing sent it returns None after the poll window plus ``timeout_s``, not before.
"""

from __future__ import annotations

import threading
import time

import can

from interfaces.can.localbus import LocalBus
from interfaces.can.pacing import recv_lockstep


def _msg(i: int) -> can.Message:
    return can.Message(arbitration_id=0x123, data=bytes([i] * 8), is_extended_id=False)


def test_frames_in_order_then_timeout(tmp_path):
    a, b = LocalBus(str(tmp_path / "bus")), LocalBus(str(tmp_path / "bus"))
    try:
        a.send(_msg(1))
        a.send(_msg(2))
        assert recv_lockstep(b, 1.0).data[0] == 1  # queued: no wait
        assert recv_lockstep(b, 1.0).data[0] == 2
        # a frame sent while the receiver polls (well inside a 50 ms poll window)
        sender = threading.Timer(0.005, a.send, (_msg(3),))
        sender.start()
        assert recv_lockstep(b, 1.0, poll_s=0.05).data[0] == 3
        sender.join()
        # nothing sent: None, after the poll window and the timeout
        t0 = time.monotonic()
        assert recv_lockstep(b, 0.1, poll_s=0.01) is None
        assert time.monotonic() - t0 >= 0.11
    finally:
        a.shutdown()
        b.shutdown()
