"""The flight-software side of the bench protocol, for any app.

Lockstep (the plant owns time): the plant sends the sensor frames of tick k, then TICK(k).
On TICK(k) the node runs the app's rate groups for tick k, sends the app's actuator frames,
then FSW_ACK(k). Before the first tick it announces itself with FSW_ACK(0xFFFFFFFF) every
0.1 s. A TICK whose counter is not the previous one plus one is counted in ``tick_gaps``;
frames that fail their E2E check are counted by the codec and reported to the app
(``on_corrupt``), never raised. A plant silent for ``tick_timeout_s`` ends the node with
:class:`PeerLost` (the liveness watchdog).

Realtime: the node runs the rate groups on its own monotonic clock at the base rate, with
whatever input frames have arrived, acknowledging the newest TICK it has seen; it records
the lateness of every cycle (jitter) and counts cycles that overran their period.
"""

from __future__ import annotations

import array
import time

import can

from interfaces.can.codec import E2ECodec

READY_TICK = 0xFFFFFFFF
FLAG_STOP, FLAG_REALTIME = 1, 2


class PeerLost(RuntimeError):
    """The other side of the bus stopped answering."""


class ProtocolError(RuntimeError):
    """The plant sent something this node cannot run with (e.g. another base rate)."""


class FswNode:
    """Connects one app to a bus. ``app`` provides rx_names, on_input, on_corrupt, executive,
    tx_frames(tick), health_bits() and period_s (see :mod:`fsw.apps.rv_roll.app`)."""

    def __init__(self, app, codec: E2ECodec, bus: can.BusABC, tick_timeout_s: float = 5.0,
                 start_timeout_s: float = 30.0) -> None:
        self.app = app
        self.codec = codec
        self.bus = bus
        self.tick_timeout_s = tick_timeout_s
        self.start_timeout_s = start_timeout_s
        self.base_us = round(app.period_s * 1e6)
        self.last_tick = -1
        self.ticks = 0
        self.tick_gaps = 0
        self.stopped = False
        self.realtime_lateness_us = array.array("i")
        self.realtime_overruns = 0
        self._rx_names = set(app.rx_names)

    # -- frames -------------------------------------------------------------------------

    def _send(self, name: str, signals: dict, stamp: float) -> None:
        self.bus.send(self.codec.encode(name, signals, stamp))

    def handle(self, msg: can.Message, run_on_tick: bool = True) -> None:
        decoded = self.codec.decode(msg)
        if decoded is None:
            if self.codec.last_error in ("crc", "malformed"):
                name = self.codec.name_of(msg.arbitration_id)
                if name in self._rx_names:
                    self.app.on_corrupt(name)
            return
        name, signals = decoded
        if name != "TICK":
            self.app.on_input(name, signals)
            return
        if signals["BASE_US"] != self.base_us:
            raise ProtocolError(f"plant runs a {signals['BASE_US']} us tick, this app a {self.base_us} us tick")
        tick = signals["TICK"]
        if self.last_tick >= 0 and tick != self.last_tick + 1:
            self.tick_gaps += 1
        self.last_tick = tick
        if signals["FLAGS"] & FLAG_STOP:
            self.stopped = True
        if run_on_tick:
            self.run_tick(tick)

    def run_tick(self, tick: int) -> None:
        """Run the app's groups for ``tick``; send its frames, then the ACK."""
        exec_ns = self.app.executive.run_tick(tick)
        self.ticks += 1
        stamp = tick * self.app.period_s
        for name, signals in self.app.tx_frames(tick):
            self._send(name, signals, stamp)
        self._send("FSW_ACK", {"HEALTH": self.app.health_bits(), "TICK": max(0, self.last_tick),
                               "EXEC_US": min(65535, exec_ns // 1000)}, stamp)

    def announce(self) -> None:
        self._send("FSW_ACK", {"HEALTH": 0, "TICK": READY_TICK, "EXEC_US": 0}, 0.0)

    # -- loops --------------------------------------------------------------------------

    def run_lockstep(self) -> None:
        """Serve ticks until the plant sends STOP; raises PeerLost when it falls silent."""
        deadline = time.monotonic() + self.start_timeout_s
        while self.last_tick < 0:
            self.announce()
            until = time.monotonic() + 0.1
            while (left := until - time.monotonic()) > 0:
                msg = self.bus.recv(left)
                if msg is not None:
                    self.handle(msg)
                    if self.last_tick >= 0:
                        break
            if self.last_tick < 0 and time.monotonic() > deadline:
                raise PeerLost(f"no TICK from the plant within {self.start_timeout_s:g} s of start")
        while not self.stopped:
            msg = self.bus.recv(self.tick_timeout_s)
            if msg is None:
                raise PeerLost(f"plant silent for {self.tick_timeout_s:g} s after tick {self.last_tick}")
            self.handle(msg)

    def run_realtime(self, max_ticks: int) -> None:
        """Run on the wall clock until STOP (or ``max_ticks``); jitter is recorded per cycle."""
        period = self.app.period_s
        lateness = self.realtime_lateness_us
        deadline = time.monotonic() + self.start_timeout_s
        while self.last_tick < 0:  # wait for the plant's clock to start
            self.announce()
            msg = self.bus.recv(0.1)
            if msg is not None:
                self.handle(msg, run_on_tick=False)
            if time.monotonic() > deadline:
                raise PeerLost(f"no TICK from the plant within {self.start_timeout_s:g} s of start")
        t0 = time.perf_counter()
        last_heard = time.monotonic()
        k = 0
        while not self.stopped and k < max_ticks:
            target = t0 + k * period
            while True:  # drain the bus every cycle, even when late
                left = target - time.perf_counter()
                msg = self.bus.recv(left if left > 0.0002 else 0.0)
                if msg is not None:
                    last_heard = time.monotonic()
                    self.handle(msg, run_on_tick=False)
                elif left <= 0:
                    break
            late = time.perf_counter() - target
            self.run_tick(k)
            if time.perf_counter() - target > period:
                self.realtime_overruns += 1
            lateness.append(int(late * 1e6))
            k += 1
            if time.monotonic() - last_heard > self.tick_timeout_s:
                raise PeerLost(f"plant silent for {self.tick_timeout_s:g} s at fsw cycle {k}")
