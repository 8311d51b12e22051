"""interfaces.can.pacing.wait_for: both realtime loops' wait for a cycle's absolute deadline.

It receives frames (handled as they come, in order) with a timeout that ends SPIN_S = 100 us
before the deadline, then polls the bus (timeout 0) until the deadline; it never returns
before the deadline, and polls once when already late.
"""

from __future__ import annotations

import time

import can
import pytest

from interfaces.can import pacing


class RecordingBus:
    """A bus of queued frames that records every recv timeout it is asked for (and, with no
    frame left, really waits that long)."""

    def __init__(self, frames):
        self.frames = list(frames)
        self.timeouts = []

    def recv(self, timeout=None):
        self.timeouts.append(timeout)
        if self.frames:
            return self.frames.pop(0)
        time.sleep(timeout)
        return None


def _frames(n):
    return [can.Message(arbitration_id=0x100 + i, data=bytes([i]), is_extended_id=False) for i in range(n)]


def test_handles_every_frame_in_order_and_returns_at_the_deadline_not_before():
    bus = RecordingBus(_frames(3))
    got = []
    target = time.perf_counter() + 3e-3  # three 1 kHz periods ahead
    n = pacing.wait_for(bus, target, got.append)
    assert time.perf_counter() >= target
    assert n == 3 and [m.arbitration_id for m in got] == [0x100, 0x101, 0x102]


def test_the_receive_timeout_ends_spin_s_before_the_deadline_then_it_polls():
    bus = RecordingBus([])
    target = time.perf_counter() + 1e-3
    pacing.wait_for(bus, target, None)
    assert 0.0 < bus.timeouts[0] <= 1e-3 - pacing.SPIN_S
    assert bus.timeouts[0] == pytest.approx(1e-3 - pacing.SPIN_S, abs=0.2e-3)  # (the call's own time)
    assert bus.timeouts[-1] == 0.0  # the spin: polls only


def test_late_it_polls_once_and_returns_at_once():
    bus = RecordingBus(_frames(2))
    got = []
    n = pacing.wait_for(bus, time.perf_counter() - 5e-3, got.append)  # 5 ms late
    assert n == 2 and len(got) == 2
    assert bus.timeouts == [0.0, 0.0, 0.0]  # two frames, then the empty poll that ends the wait


class EmptyBus:
    def recv(self, timeout=None):
        return None


def test_the_wait_does_not_grow_the_heap():
    # per cycle, late (one poll) and on time (the spin): nothing kept
    from tests.stepcheck import assert_no_allocation
    bus = EmptyBus()
    assert_no_allocation(lambda: pacing.wait_for(bus, 0.0, None), n=2000, warmup=200)
    assert_no_allocation(lambda: pacing.wait_for(bus, time.perf_counter() + 50e-6, None), n=200, warmup=20)


@pytest.mark.parametrize("target", [float("nan"), float("inf")])
def test_a_deadline_that_is_no_finite_time_is_refused_not_waited_for(target):
    # review 15e: a NaN deadline (inf - inf, a tick grid never found) made ``left <= 0.0`` never
    # true: the wait polled the bus for ever (a core at SCHED_FIFO spinning for the rest of the run)
    bus = RecordingBus(_frames(1))
    with pytest.raises(ValueError, match="not a finite time"):
        pacing.wait_for(bus, target, None)
    assert bus.timeouts == []   # refused before the first receive
