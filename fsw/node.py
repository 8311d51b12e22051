"""The flight-software side of the bench protocol, for any app.

Lockstep (the plant owns time): the plant sends the sensor frames of tick k, then TICK(k).
On TICK(k) the node runs the app's rate groups for tick k, sends the app's actuator frames,
then FSW_ACK(k). Before the first tick it announces itself with FSW_ACK(0xFFFFFFFF) every
0.1 s. A TICK whose counter is not the previous one plus one is counted in ``tick_gaps``;
frames that fail their E2E check are counted by the codec and reported to the app
(``on_corrupt``), never raised. A plant silent for ``tick_timeout_s`` ends the node with
:class:`PeerLost` (the liveness watchdog).

Resynchronisation: a TICK that fails its check is counted (``tick_corrupt``) and answered
with FSW_ACK(RESEND_TICK) so the plant sends it again at once; a TICK repeating the one just
run (the plant re-sends when an ACK reached it corrupt) is answered with its ACK again, without
running the tick twice (``tick_repeats``), also for STOP's tick until the bus has been quiet for
``STOP_LINGER_S``. Either way the run goes on at the next good frame
instead of stalling until the watchdog.

Every ``flush_every`` ticks (100 ms of simulated time by default) ``flush()`` is called, so
a process killed mid-run leaves its logs complete up to then. A :class:`RunDigest` is kept
over every data frame sent and received and every tick run (see
:mod:`interfaces.can.digest`).

Realtime: the node runs the rate groups on its own monotonic clock at the base rate, with
whatever input frames have arrived, acknowledging the newest TICK it has seen; it records
the lateness of every cycle (jitter) and counts cycles that overran their period (a TICK
repeating the newest one seen, which the plant sends after its STOP tick, is counted in
``tick_repeats``, not as a gap; its STOP is taken from whichever copy arrives); after each
cycle's frames and ACK it calls ``service()`` (the telemetry link's paced sends: one MAVLink
message a cycle, :mod:`interfaces.mavlink.telemetry`). Its cycles
are locked to the plant's TICKs: they begin :data:`RT_PHASE` of a period after the earliest
TICK arrival seen (each arrival less its tick number's periods: the plant's grid plus the least
delay, first from :data:`PHASE_PROBE_TICKS` arrivals
timed after start-up, then from every TICK of the loop, an earlier one moving the fsw's later
cycles with it). A cycle then runs with the TICK and sensor frames of the tick just begun, and
its ACK has the rest of the period to reach the plant before the plant's next tick. (With the
cycle started at an arbitrary moment, a cycle that began just before the TICK arrived answered
it one cycle late, a whole run long; with the grid taken modulo a period from the first arrivals,
a start-up burst of late TICKs put the cycles 0.33-0.73 of a period after the plant's tick from
run to run, and the fsw's sends of a late phase ran past the plant's next tick.)
"""

from __future__ import annotations

import array
import time

import can

from interfaces.can.codec import E2ECodec
from interfaces.can.cycle_trace import CycleTrace, trace_dir
from interfaces.can.digest import RunDigest
from interfaces.can.pacing import (enter_lockstep, enter_realtime, first_cycle_s, leave_lockstep, leave_realtime,
                                   recv_lockstep, wait_for)

READY_TICK = 0xFFFFFFFF
RESEND_TICK = 0xFFFFFFFE  #: FSW_ACK.TICK asking the plant to send its current TICK again
FLAG_STOP, FLAG_REALTIME = 1, 2
FLUSH_PERIOD_S = 0.1  #: logs are flushed at least this often, in simulated time
STOP_LINGER_S = 0.05  #: after STOP, lockstep: answer re-sent TICKs until the bus is quiet this long
#: realtime: fsw cycles start this fraction of a period after the earliest TICK arrival ([C]
#: chosen from cycle traces of 2 s spin_2hz runs here: the plant sends its TICK 96-124 us after its
#: tick at the median, 200-270 us at p90; the fsw's cycle takes 77-89 us at the median, 150-230 us
#: at p90, to its ACK: a cycle about half a period after the plant's tick leaves both alike margins;
#: 0.2 gave 52-85 TICKs a run seen a cycle late)
RT_PHASE = 0.45
PHASE_PROBE_TICKS = 10  #: realtime: TICK arrivals timed (after start-up) to find the plant's tick grid


class PeerLost(RuntimeError):
    """The other side of the bus stopped answering."""


class ProtocolError(RuntimeError):
    """The plant sent something this node cannot run with (e.g. another base rate)."""


class FswNode:
    """Connects one app to a bus. ``app`` provides rx_names, on_input, on_corrupt, executive,
    tx_frames(tick), health_bits() and period_s (see :mod:`fsw.apps.rv_roll.app`)."""

    def __init__(self, app, codec: E2ECodec, bus: can.BusABC, tick_timeout_s: float = 5.0,
                 start_timeout_s: float = 30.0, flush=None, service=None) -> None:
        self.app = app
        self.codec = codec
        self.bus = bus
        self.tick_timeout_s = tick_timeout_s
        self.start_timeout_s = start_timeout_s
        self.base_us = round(app.period_s * 1e6)
        self.last_tick = -1
        self.ticks = 0
        self.tick_gaps = 0
        self.tick_corrupt = 0
        self.tick_repeats = 0
        self.stopped = False
        self.realtime_lateness_us = array.array("i")
        self.realtime_notices: list[str] = []
        self.gc_cycle_garbage = None  #: objects the loop left in reference cycles (pacing.leave_realtime)
        self.trace = None  #: realtime: a CycleTrace when HIL_CYCLE_TRACE names a directory
        self._rx_names = set(app.rx_names)
        self._tick_id = codec.frame_id("TICK")
        self.digest = RunDigest()
        self._flush = flush
        self._service = service  # realtime: called once a cycle after its frames (paced telemetry)
        self.flush_every = max(1, round(FLUSH_PERIOD_S / app.period_s))
        self._ack_signals = {"HEALTH": 0, "TICK": 0, "EXEC_US": 0}  # FSW_ACK's, rewritten per ACK
        #: realtime: the earliest TICK arrival less its tick's periods (perf_counter s): the plant's
        #: tick grid plus the least delay seen; the fsw's cycles keep :data:`RT_PHASE` after it
        self.tick_grid_s = float("inf")

    # -- frames -------------------------------------------------------------------------

    def _send(self, name: str, signals: dict, stamp: float) -> None:
        self.bus.send(self.codec.encode(name, signals, stamp))

    def _send_data(self, name: str, signals: dict, stamp: float) -> None:
        msg = self.codec.encode(name, signals, stamp)
        self.digest.frame(msg.arbitration_id, msg.data)
        self.bus.send(msg)

    def handle(self, msg: can.Message, run_on_tick: bool = True) -> None:
        decoded = self.codec.decode(msg)
        if decoded is None:
            if self.codec.last_error in ("crc", "malformed"):
                if msg.arbitration_id == self._tick_id:
                    self.tick_corrupt += 1
                    if run_on_tick:  # lockstep: the plant waits for this tick's ACK
                        self._ack(RESEND_TICK, 0, 0)
                    return
                name = self.codec.name_of(msg.arbitration_id)
                if name in self._rx_names:
                    self.app.on_corrupt(name)
            return
        name, signals = decoded
        if name != "TICK":
            self.digest.frame(msg.arbitration_id, msg.data)
            self.app.on_input(name, signals)
            return
        if signals["BASE_US"] != self.base_us:
            raise ProtocolError(f"plant runs a {signals['BASE_US']} us tick, this app a {self.base_us} us tick")
        tick = signals["TICK"]
        if tick == self.last_tick:  # re-sent: lockstep, our ACK reached the plant corrupt;
            self.tick_repeats += 1  # realtime, the plant repeats its STOP tick
            if run_on_tick:
                self._ack(tick, self.app.health_bits(), 0)
            return
        if self.last_tick >= 0 and tick != self.last_tick + 1:
            self.tick_gaps += 1
        self.last_tick = tick
        if signals["FLAGS"] & FLAG_STOP:
            self.stopped = True
        if run_on_tick:
            self.run_tick(tick)

    def _ack(self, tick: int, health: int, exec_us: int, stamp: float | None = None) -> None:
        ack = self._ack_signals
        ack["HEALTH"] = health
        ack["TICK"] = tick
        ack["EXEC_US"] = exec_us
        if stamp is None:
            stamp = (self.last_tick if self.last_tick > 0 else 0) * self.app.period_s
        self._send("FSW_ACK", ack, stamp)

    def run_tick(self, tick: int) -> None:
        """Run the app's groups for ``tick``; send its frames, then the ACK."""
        exec_ns = self.app.executive.run_tick(tick)
        self.ticks += 1
        self.digest.tick(tick)
        stamp = tick * self.app.period_s
        for name, signals in self.app.tx_frames(tick):
            self._send_data(name, signals, stamp)
        exec_us = exec_ns // 1000
        # (conditionals, not min/max: those build an argument tuple per call in CPython 3.11)
        self._ack(self.last_tick if self.last_tick > 0 else 0, self.app.health_bits(),
                  exec_us if exec_us < 65535 else 65535, stamp if tick == self.last_tick else None)
        if self._flush is not None and self.ticks % self.flush_every == 0:
            self._flush()

    def _handle_rt(self, msg: can.Message) -> None:
        before = self.last_tick
        self.handle(msg, run_on_tick=False)
        if self.last_tick != before:  # a TICK: its arrival less its periods, the grid if earliest
            seen = time.perf_counter() - self.last_tick * self.app.period_s
            if seen < self.tick_grid_s:
                self.tick_grid_s = seen

    def announce(self) -> None:
        self._ack(READY_TICK, 0, 0)

    # -- loops --------------------------------------------------------------------------

    def run_lockstep(self) -> None:
        """Serve ticks until the plant sends STOP; raises PeerLost when it falls silent. The
        garbage collector is frozen and off meanwhile (:func:`interfaces.can.pacing.enter_lockstep`)."""
        enter_lockstep()  # no collection in the loop (interfaces.can.pacing); before the first announcement
        try:
            self._lockstep_loop()
        finally:
            self.gc_cycle_garbage = leave_lockstep()

    def _lockstep_loop(self) -> None:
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
            msg = recv_lockstep(self.bus, self.tick_timeout_s)
            if msg is None:
                raise PeerLost(f"plant silent for {self.tick_timeout_s:g} s after tick {self.last_tick}")
            self.handle(msg)
        # the ACK of the STOP tick may reach the plant corrupt: answer its re-sent TICK too
        while (msg := self.bus.recv(STOP_LINGER_S)) is not None:
            self.handle(msg)

    def run_realtime(self, max_ticks: int, cpu: int | None = None, rt_priority: int | None = None) -> None:
        """Run on the wall clock until STOP (or ``max_ticks``); jitter is recorded per cycle.
        After start-up the process is pinned to ``cpu`` at SCHED_FIFO ``rt_priority`` where
        permitted, its GC frozen and off (:mod:`interfaces.can.pacing`; refusals in
        :attr:`realtime_notices`)."""
        deadline = time.monotonic() + self.start_timeout_s
        while self.last_tick < 0:  # wait for the plant's clock to start
            self.announce()
            msg = self.bus.recv(0.1)
            if msg is not None:
                self.handle(msg, run_on_tick=False)
            if time.monotonic() > deadline:
                raise PeerLost(f"no TICK from the plant within {self.start_timeout_s:g} s of start")
        self.realtime_notices = enter_realtime(cpu, rt_priority)
        period = self.app.period_s
        self._tick_arrivals(PHASE_PROBE_TICKS, PHASE_PROBE_TICKS * 2 * period)
        t0 = first_cycle_s(self.tick_grid_s, time.perf_counter(), period, RT_PHASE)
        where = trace_dir()
        flush = self._flush
        if where is not None:
            self.trace = CycleTrace("fsw", tuple(f"g_{g.name}" for g in self.app.executive.groups)
                                    + ("tx", "service"), period)
            if flush is not None:
                self._flush = self.trace.timed_flush(flush)
        try:
            self._realtime_loop(max_ticks, t0)
        finally:
            self.gc_cycle_garbage = leave_realtime()
            self._flush = flush
            if self.trace is not None:
                self.trace.write(where)

    def _tick_arrivals(self, n: int, limit_s: float) -> None:
        """Handle the frames of the next ``n`` TICKs, or of those within ``limit_s`` (as in the
        loop: :attr:`tick_grid_s` from their arrivals; no cycle is run), and at least of one:
        with none within ``limit_s`` (the plant's first steps stalled) until one comes, for at
        most ``tick_timeout_s`` (then :class:`PeerLost`, the liveness watchdog's)."""
        seen = 0
        start = time.perf_counter()
        until, give_up = start + limit_s, start + self.tick_timeout_s
        while seen < n:
            left = (until if seen else give_up) - time.perf_counter()
            if left <= 0:
                if not seen:
                    raise PeerLost(f"no new TICK from the plant within {self.tick_timeout_s:g} s "
                                   f"after tick {self.last_tick}")
                break
            msg = self.bus.recv(left)
            if msg is None:
                continue
            before = self.last_tick
            self._handle_rt(msg)
            seen += self.last_tick != before

    def _realtime_loop(self, max_ticks: int, t0: float) -> None:
        period = self.app.period_s
        lateness = self.realtime_lateness_us
        last_heard = time.monotonic()
        clock = time.perf_counter
        service = self._service
        tr = self.trace
        if tr is not None:
            tr.t0 = t0
            groups = self.app.executive.groups
        phase = t0 - self.tick_grid_s  # the cycles' place after the plant's grid, kept as it moves
        k = 0
        while not self.stopped and k < max_ticks:
            target = self.tick_grid_s + phase + k * period
            if wait_for(self.bus, target, self._handle_rt, tr):  # drains the bus every cycle, even when late
                last_heard = time.monotonic()
            start = clock()
            late = start - target
            self.run_tick(k)
            sent = clock()
            if service is not None:
                service()
            end = clock()
            if end - target > period:
                self.app.executive.cycle_overruns += 1
            if tr is not None:
                run = [g.last_ns * 1e-9 if k % g.divisor == g.offset else 0.0 for g in groups]
                tr.cycle(target, start, end, (*run, sent - start - sum(run) - tr.flush_s,
                                               end - sent if service is not None else 0.0))
            lateness.append(int(late * 1e6))
            k += 1
            if time.monotonic() - last_heard > self.tick_timeout_s:
                raise PeerLost(f"plant silent for {self.tick_timeout_s:g} s at fsw cycle {k}")
        if tr is not None:  # cycle 0's place on the grid as it ended (the cycles' own targets are traced)
            tr.t0 = self.tick_grid_s + phase
