"""The fsw's realtime cycles locked to the plant's TICKs (fsw/node.py ``tick_grid_s``, ``RT_PHASE``).

Review 15c: the fsw's cycle phase against the plant's tick varied 0.33-0.73 of a period from run
to run (the grid taken modulo a period from the first 10 arrivals after start-up, when the
plant's first ticks come late and in bursts), and where it sat late the fsw's sends ran past the
plant's next tick: ACK misses with neither side late. The node now takes the grid from every
TICK's arrival less its tick number's periods, the earliest of them (each arrival is the plant's
grid point plus a delay >= 0, whatever the tick), so a burst of late TICKs cannot move it, and a
later on-time TICK moves it (and the fsw's cycles) earlier. Logic only: a fake clock, no timing.
"""

from __future__ import annotations

import pytest

import fsw.node
from fsw.apps.rv_roll import app as rv
from fsw.node import FswNode
from interfaces.can.codec import E2ECodec, dbc_path
from interfaces.can.precompiled import PrecompiledCodec

P = 1e-3          #: the 1 kHz base period (fsw/apps/rv_roll/app.py)
GRID_S = 50.0     #: [C] chosen: the plant's tick 0 on the monotonic clock


class _Clock:
    now = 0.0

    def perf_counter(self) -> float:
        return self.now


class _NullBus:
    def send(self, msg) -> None:
        pass


def _node_and_ticks(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(fsw.node, "time", clock)
    codec = PrecompiledCodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES)
    node = FswNode(rv.build(rv.new_param_table(), None, codec), codec, _NullBus())
    plant = E2ECodec(dbc_path("rv_roll"))

    def arrive(tick: int, delay_us: float) -> None:
        clock.now = GRID_S + tick * P + delay_us * 1e-6
        node._handle_rt(plant.encode("TICK", {"TICK": tick, "FLAGS": 0, "BASE_US": 1000}, tick * P))

    return node, arrive


def test_a_burst_of_late_ticks_does_not_move_the_grid(monkeypatch):
    node, arrive = _node_and_ticks(monkeypatch)
    # start-up: ticks 0-5 come in a burst 2.9 ms late to 0.4 ms late (a plant catching up: 0.1 ms
    # apart), then on time with 150-400 us of delay, the least 150 us (tick 8)
    delays = [2900, 2400, 1900, 1400, 900, 400, 300, 250, 150, 400, 200]
    for tick, d in enumerate(delays):
        arrive(tick, d)
    assert abs(node.tick_grid_s - (GRID_S + 150e-6)) < 1e-9, node.tick_grid_s - GRID_S
    # the modulo-a-period estimate (main's pacing.tick_grid_s) put the grid 0.4 of a period late
    # from these same first 10 arrivals (checked by hand); a late TICK does not move it later
    arrive(11, 900)
    assert abs(node.tick_grid_s - (GRID_S + 150e-6)) < 1e-9


def test_an_earlier_tick_moves_the_grid_earlier(monkeypatch):
    node, arrive = _node_and_ticks(monkeypatch)
    for tick, d in enumerate([600, 500, 450]):
        arrive(tick, d)
    assert abs(node.tick_grid_s - (GRID_S + 450e-6)) < 1e-9
    arrive(3, 90)  # an on-time TICK after start-up: the fsw's later cycles follow it
    assert abs(node.tick_grid_s - (GRID_S + 90e-6)) < 1e-9


def test_frames_other_than_a_new_tick_leave_the_grid(monkeypatch):
    node, arrive = _node_and_ticks(monkeypatch)
    arrive(0, 300)
    arrive(0, 10)  # a repeat of tick 0 (the plant's STOP repeats): not a new TICK, not timed
    assert abs(node.tick_grid_s - (GRID_S + 300e-6)) < 1e-9


class _LateTickBus(_NullBus):
    """A bus on the fake clock whose only frame is a TICK that arrives at ``at`` s (never: None)."""

    def __init__(self, clock, at, frame):
        self.clock, self.at, self.frame = clock, at, frame

    def recv(self, timeout=None):
        if self.at is not None and self.clock.now + timeout >= self.at:
            self.clock.now, self.at = max(self.clock.now, self.at), None
            return self.frame
        self.clock.now += timeout
        return None


def _probed(monkeypatch, tick_at):
    clock = _Clock()
    clock.now = GRID_S
    monkeypatch.setattr(fsw.node, "time", clock)
    codec = PrecompiledCodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES)
    frame = E2ECodec(dbc_path("rv_roll")).encode("TICK", {"TICK": 3, "FLAGS": 0, "BASE_US": 1000}, 3 * P)
    node = FswNode(rv.build(rv.new_param_table(), None, codec), codec,
                   _LateTickBus(clock, tick_at, frame), tick_timeout_s=1.0)
    node.last_tick = 2   # the announce loop's TICK (untimed)
    return node, clock


def test_a_probe_window_without_a_new_tick_waits_for_one(monkeypatch):
    # review 15e: no TICK in the 20 ms probe window (a 50 ms plant stall) left the grid inf and
    # the loop's phase NaN; now the probe goes on until a TICK comes (here 50 ms in)
    node, clock = _probed(monkeypatch, GRID_S + 0.05)
    node._tick_arrivals(fsw.node.PHASE_PROBE_TICKS, fsw.node.PHASE_PROBE_TICKS * 2 * P)
    assert node.last_tick == 3
    assert node.tick_grid_s == GRID_S + 0.05 - 3 * P   # its arrival less its tick's periods


def test_a_plant_silent_through_the_probe_ends_the_fsw_at_its_watchdog(monkeypatch):
    node, clock = _probed(monkeypatch, None)
    try:
        node._tick_arrivals(fsw.node.PHASE_PROBE_TICKS, fsw.node.PHASE_PROBE_TICKS * 2 * P)
    except fsw.node.PeerLost as exc:
        assert "1 s" in str(exc)
    else:
        raise AssertionError("the probe returned with no TICK seen")
    assert clock.now == pytest.approx(GRID_S + 1.0)   # the watchdog's 1 s, not the 20 ms window, nor for ever
