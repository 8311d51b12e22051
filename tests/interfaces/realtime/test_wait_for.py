"""interfaces.can.pacing.wait_for: both realtime loops' wait for a cycle's absolute deadline.

It sleeps off the bus (a frame arriving then wakes nobody: the peer's sendto pays no wake-up)
to SPIN_S = 100 us before the deadline, then drains the bus, polling it (timeout 0) until the
deadline; it never returns before the deadline, and drains once when already late.
"""

from __future__ import annotations

import time

import can

from interfaces.can import pacing


class RecordingBus:
    """A bus of queued frames that records every recv timeout it is asked for."""

    def __init__(self, frames):
        self.frames = list(frames)
        self.timeouts = []

    def recv(self, timeout=None):
        self.timeouts.append(timeout)
        return self.frames.pop(0) if self.frames else None


def _frames(n):
    return [can.Message(arbitration_id=0x100 + i, data=bytes([i]), is_extended_id=False) for i in range(n)]


def test_sleeps_off_the_bus_then_drains_every_frame_in_order_by_the_deadline():
    bus = RecordingBus(_frames(3))
    got = []
    target = time.perf_counter() + 3e-3  # three 1 kHz periods ahead
    n = pacing.wait_for(bus, target, got.append)
    assert time.perf_counter() >= target  # never before the deadline
    assert n == 3 and [m.arbitration_id for m in got] == [0x100, 0x101, 0x102]
    # the bus was never waited on: every recv was a poll (timeout 0), none a blocking wait
    assert bus.timeouts and set(bus.timeouts) == {0.0}


def test_the_sleep_ends_spin_s_before_the_deadline(monkeypatch):
    slept = []
    monkeypatch.setattr(pacing.time, "sleep", slept.append)
    target = time.perf_counter() + 1e-3
    pacing.wait_for(RecordingBus([]), target, None)
    assert len(slept) == 1 and 0.0 < slept[0] <= 1e-3 - pacing.SPIN_S


def test_late_it_drains_once_and_returns_at_once():
    bus = RecordingBus(_frames(2))
    got = []
    n = pacing.wait_for(bus, time.perf_counter() - 5e-3, got.append)  # 5 ms late
    assert n == 2 and len(got) == 2
    assert bus.timeouts == [0.0, 0.0, 0.0]  # two frames, then the empty poll that ends the wait


class EmptyBus:
    def recv(self, timeout=None):
        return None


def test_the_wait_does_not_grow_the_heap():
    # per cycle, late (poll only) and on time (the sleep and the spin): nothing kept
    from tests.stepcheck import assert_no_allocation
    bus = EmptyBus()
    assert_no_allocation(lambda: pacing.wait_for(bus, 0.0, None), n=2000, warmup=200)
    assert_no_allocation(lambda: pacing.wait_for(bus, time.perf_counter() + 150e-6, None), n=200, warmup=20)
