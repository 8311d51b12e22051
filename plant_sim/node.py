"""The plant side of the bench protocol, for any plant model: the plant owns time.

Lockstep, per tick k: send the model's sensor frames, then TICK(k) (STOP on the last tick);
wait for FSW_ACK(k), handling the actuator frames that precede it; integrate the model over
the tick with the newest command. Before tick 0 it waits for the flight software's ready
announcement (FSW_ACK 0xFFFFFFFF). An ACK that is not awaited (not newer than the last one
taken, or for a tick not sent yet) is counted as a stale ack and ignored;
an fsw silent for ``ack_timeout_s`` ends the run with :class:`PeerLost`.

Realtime: the same frames on the monotonic clock at the base rate, never waiting for the
ACK; from the fsw's first ACK on (before it, the fsw is starting: ``ticks_before_first_ack``),
a tick whose ACK has not arrived by the next tick counts as an ack miss. After the STOP tick
the plant sends it again once a period for ``STOP_REPEAT_S`` (the lossy realtime bus may drop
one; the fsw takes STOP from whichever copy comes). Each miss is
then told apart: ``ack_late`` counts ACKs that did come, after that deadline; ``ack_skipped``
the ticks never acknowledged because the fsw's next ACK was for a newer tick (it never saw
that TICK, or saw two TICKs within one of its cycles and answers the newest only).

Resynchronisation (lockstep): an FSW_ACK that fails its E2E check while the plant waits for
ACK(k) (``ack_corrupt``), or the fsw's FSW_ACK(RESEND_TICK) (it dropped a corrupt TICK), makes
the plant send TICK(k) again at once (``tick_resends``); the fsw answers a repeated TICK with its
ACK without running the tick twice. The watchdog is only for a peer that has gone silent.

fsw restart (lockstep, ``fault.fsw_restart_s``, :mod:`plant_sim.faults`): before tick
``restart_tick`` the node calls ``on_restart(k)`` (``hil run``'s supervisor kills the fsw and
starts a new one), runs the ``down_ticks`` with no fsw (sensor frames made but not sent, the
model holding its last command), then forgets the fsw's alive counters and waits for the new
fsw's READY, and goes on with the sensor frames and TICK of ``rejoin_tick`` (``fsw_rejoins``).
A READY that arrives while the node waits for ACK(k), after an ACK of the fsw that joined
last (a running fsw never announces again: an fsw that restarted on its own), is a rejoin too:
the counters resynchronise and TICK(k) is sent again (the new fsw runs tick k on whatever
inputs it has, i.e. none: its start-up mode decides); the READY itself was decoded against the
old fsw's alive counter, so its jump is counted as lost FSW_ACKs (up to 15). ``hil run``
restarts the fsw only when planned.

Every ``flush_every`` ticks (100 ms of simulated time) ``flush()`` is called, so a killed run
leaves its truth log and CAN log complete up to then. In lockstep without frame faults the CAN
log entries of a tick's frames and the digest of its sensor frames are written after its TICK
is sent, while the fsw works (:meth:`PlantNode.log_held`: the same entries in the same order). A :class:`RunDigest` is kept over every
data frame sent and received and the model's float64 state after every tick
(``model.digest_state()``, see :mod:`interfaces.can.digest`).

A run ends after ``model.n_ticks`` ticks, or earlier at the first tick after which the model
says ``finished`` (e.g. the aircraft has stopped): that tick carries STOP.

Faults (for tests of the flight software's health monitoring and fault campaigns) are
applied here by :class:`plant_sim.faults.FrameFaults`, as the model's ``frame_faults`` (its
``fault.*`` settings) ask: to every sensor frame before it is sent, to the extra frames of each
tick (held-back frames, babbling) and to every command frame received.
"""

from __future__ import annotations

import time

import can

from interfaces.can.codec import E2ECodec
from interfaces.can.cycle_trace import CycleTrace, trace_dir
from interfaces.can.digest import RunDigest
from plant_sim.faults import FrameFaults
from interfaces.can.pacing import (enter_lockstep, enter_realtime, leave_lockstep, leave_realtime, recv_lockstep,
                                   wait_for)

READY_TICK = 0xFFFFFFFF
RESEND_TICK = 0xFFFFFFFE  #: FSW_ACK.TICK: the fsw dropped a corrupt TICK, send it again
FLAG_STOP, FLAG_REALTIME = 1, 2
FLUSH_PERIOD_S = 0.1  #: logs are flushed at least this often, in simulated time
STOP_REPEAT_S = 0.05  #: realtime: the STOP tick is sent again once a period for this long (s)


class PeerLost(RuntimeError):
    """The flight software stopped answering."""


class PlantNode:
    """Connects a plant model (``sensor_frames``, ``on_input``, ``advance``, ``n_ticks``,
    ``finished``, ``fault_frame``, ``frame_faults``) to a bus."""

    def __init__(self, model, codec: E2ECodec, bus: can.BusABC, period_s: float,
                 can_log: can.Listener | None = None, ack_timeout_s: float = 5.0,
                 start_timeout_s: float = 30.0, flush=None, on_restart=None) -> None:
        self.model = model
        self.codec = codec
        self.bus = bus
        self.period_s = period_s
        self.base_us = round(period_s * 1e6)
        self.can_log = can_log
        self.ack_timeout_s = ack_timeout_s
        self.start_timeout_s = start_timeout_s
        self.acked = -1
        self.ready = False
        self.stale_acks = 0
        self.ack_misses = 0
        self.ack_late = 0  # realtime: ACKs taken after their deadline (the next tick's start)
        self.ack_skipped = 0  # realtime: ticks whose ACK never came (a newer one was acked)
        self.ticks_before_first_ack = 0  # realtime: ticks begun before the fsw's first ACK (not misses)
        self.stop_repeats = 0  # realtime: copies of the STOP tick sent after it
        self.stop_repeat_overruns = 0  # realtime: of those, dropped by the bus on a full fsw queue
        self.ack_corrupt = 0
        self.tick_resends = 0
        self.digest = RunDigest()
        self._ack_id = codec.frame_id("FSW_ACK")
        self._tick_msg: can.Message | None = None
        self._tick_id = codec.frame_id("TICK")
        #: lockstep without frame faults: frames received and sent whose CAN log entry (and, sent
        #: ones, run digest) waits for :meth:`log_held`; None: written as each frame goes
        self._held: list[can.Message] | None = None
        self._k = -1
        self._waiting = False  # lockstep: waiting for the ACK of tick self._k (no ACK beyond it is taken)
        self._flush = flush
        self.flush_every = max(1, round(FLUSH_PERIOD_S / period_s))
        self._state = getattr(model, "digest_state", None)
        self.fsw_exec_us_max = 0
        self.fsw_health_ticks = 0
        self.ticks = 0
        self.completed = False  # the last tick (STOP) has been run
        self._last = False
        self.loop_s = 0.0  # wall time from tick 0 to the last tick (excludes start-up)
        self.realtime_notices: list[str] = []
        self.gc_cycle_garbage = None  #: objects the loop left in reference cycles (pacing.leave_realtime)
        self.trace = None  #: realtime: a CycleTrace when HIL_CYCLE_TRACE names a directory
        self._flags = 0
        self._tick_signals = {"FLAGS": 0, "TICK": 0, "BASE_US": self.base_us}  # TICK's, rewritten per tick
        self.faults = FrameFaults(model.frame_faults, codec, period_s)
        self.faults_injected = self.faults.injected
        self._faulty = self.faults.active
        self.on_restart = on_restart  #: called with k before a planned fsw restart at tick k
        self.fsw_rejoins = 0
        self._running = False  # an ACK has been taken from the fsw since it (re)joined

    # -- frames -------------------------------------------------------------------------

    def _emit(self, msg: can.Message) -> None:
        self.bus.send(msg)
        if self._held is not None:  # lockstep: a TICK sent again while waiting; the log in order
            self.log_held()
        if self.can_log is not None:
            msg.is_rx = False  # the log is the plant's view: what it sent is Tx
            self.can_log.on_message_received(msg)

    def _send_data(self, msg: can.Message) -> None:
        self.digest.frame(msg.arbitration_id, msg.data)
        self._emit(msg)

    def _send_held(self, msg: can.Message) -> None:
        """Lockstep: send ``msg`` now; its digest and log entry wait for :meth:`log_held`."""
        self.bus.send(msg)
        msg.is_rx = False  # the log is the plant's view: what it sent is Tx
        self._held.append(msg)

    def log_held(self) -> None:
        """Lockstep bookkeeping the fsw does not wait for, done after TICK(k) is sent (while the
        fsw runs tick k): the run digest of tick k's sensor frames and the CAN log of the frames
        held since the last call (the commands and ACK of tick k-1, then tick k's sensor frames
        and TICK), in the order they were received and sent. Their digest and log entries are
        the same, in the same order, as if each had been written at once (the received commands
        were digested as they came, before the state of tick k-1; the sensor frames of tick k
        come after it)."""
        held, log, tick_id = self._held, self.can_log, self._tick_id
        digest = self.digest
        for msg in held:
            if msg.is_rx:
                if log is not None:
                    log.on_message_received(msg)
                continue
            if msg.arbitration_id != tick_id:
                digest.frame(msg.arbitration_id, msg.data)
            if log is not None:
                log.on_message_received(msg)
        held.clear()

    def begin_tick(self, k: int) -> None:
        """Sensor frames of tick ``k``, then TICK(k)."""
        stamp = k * self.period_s
        faults = self.faults
        if self._faulty:
            for name, signals in self.model.sensor_frames(k):
                for msg in faults.sensor_frames(name, signals, k, stamp):
                    self._send_data(msg)
            for msg in faults.tick_frames(k, stamp):
                self._send_data(msg)
        else:  # FrameFaults would pass every frame through unchanged
            encode = self.codec.encode
            send = self._send_data if self._held is None else self._send_held
            for name, signals in self.model.sensor_frames(k):
                send(encode(name, signals, stamp))
        last = self._last = k == self.model.n_ticks - 1 or self.model.finished
        self._k = k
        if self._held is None:
            self._send_tick()
        else:
            self._send_held(self._encode_tick())

    def _encode_tick(self) -> can.Message:
        k = self._k
        tick = self._tick_signals
        tick["FLAGS"] = self._flags | (FLAG_STOP if self._last else 0)
        tick["TICK"] = k
        return self.codec.encode("TICK", tick, k * self.period_s)

    def _send_tick(self) -> None:
        self._emit(self._encode_tick())

    def _resend_tick(self) -> None:
        if self._waiting and self.acked < self._k:
            self.tick_resends += 1
            self._send_tick()

    def handle(self, msg: can.Message) -> None:
        if self._held is not None:
            self._held.append(msg)  # logged after the next TICK is sent (log_held)
        elif self.can_log is not None:
            self.can_log.on_message_received(msg)
        decoded = self.codec.decode(msg)
        if decoded is None:
            if msg.arbitration_id == self._ack_id and self.codec.last_error in ("crc", "malformed"):
                self.ack_corrupt += 1
                self._resend_tick()
            return
        name, signals = decoded
        if name != "FSW_ACK":
            self.digest.frame(msg.arbitration_id, msg.data)
            self.model.on_input(name, self.faults.command(name, signals, self._k) if self._faulty else signals)
            return
        tick = signals["TICK"]
        if tick == READY_TICK:
            # a running fsw never announces again: after an ACK of it, a READY is a new process
            # (before one, it is an announcement still in flight from the fsw just joined)
            if self._running and self._waiting and self.acked < self._k:
                self._rejoin()
                self._send_tick()
            self.ready = True
            return
        if tick == RESEND_TICK:
            self._resend_tick()
            return
        if tick <= self.acked or tick > self._k:
            self.stale_acks += 1
            return
        if self._flags & FLAG_REALTIME and self._running:  # (before its first ACK the fsw was starting)
            if tick < self._k:  # on time only while its tick is the newest sent (before tick + 1 began)
                self.ack_late += 1
            self.ack_skipped += tick - self.acked - 1
        self.acked = tick
        self._running = True
        if signals["HEALTH"]:
            self.fsw_health_ticks += 1
        self.fsw_exec_us_max = max(self.fsw_exec_us_max, signals["EXEC_US"])

    def _linger_stop(self, target: float, tr) -> None:
        """Realtime, after the STOP tick: send it again once a period for ``STOP_REPEAT_S``, from
        ``target`` on. The lossy realtime bus drops a frame to a full fsw queue; a dropped STOP
        left the fsw running until its 5 s watchdog ended it with an error (a failed run). The
        fsw counts the copies in ``tick_repeats``. A copy the bus drops (the fsw, done with STOP,
        has stopped reading its queue) is not a lost frame of the run: those drops are kept out of
        the bus's ``tx_overruns`` and counted in :attr:`stop_repeat_overruns`."""
        period = self.period_s
        overruns = getattr(self.bus, "tx_overruns", None)
        for n in range(round(STOP_REPEAT_S / period)):
            wait_for(self.bus, target + n * period, self.handle, tr)
            self._send_tick()
            self.stop_repeats += 1
        if overruns is not None:
            self.stop_repeat_overruns = self.bus.tx_overruns - overruns
            self.bus.tx_overruns = overruns

    def ack_missed(self, k: int) -> bool:
        """Realtime, at the start of tick ``k``: True (and counted in ``ack_misses``) when ACK(k-1)
        has not come. Not before the fsw's first ACK: until then it is starting up (it times some
        TICKs to find the plant's tick grid, then freezes its GC) and acknowledges nothing; its
        first ACK is for the newest TICK it has seen (counted in ``ticks_before_first_ack``)."""
        if not self._running:
            self.ticks_before_first_ack = k + 1  # tick k begins now, still before it
            return False
        if self.acked < k - 1:
            self.ack_misses += 1
            return True
        return False

    def _rejoin(self) -> None:
        self.fsw_rejoins += 1
        self._running = False
        self.codec.resync_rx()

    def _restart_fsw(self, k: int) -> int:
        """The planned fsw restart at tick ``k`` (module docstring); returns the rejoin tick."""
        if self.on_restart is None:
            raise PeerLost("fault.fsw_restart_s: nobody to restart the flight software (hil run, two processes)")
        self.on_restart(k)
        faults = self.faults
        for j in range(k, faults.rejoin_tick):  # no fsw: the sensors sample, nobody hears
            for name, signals in self.model.sensor_frames(j):
                faults.sensor_frames(name, signals, j, j * self.period_s)
            faults.tick_frames(j, j * self.period_s)
            self._last = j == self.model.n_ticks - 1 or self.model.finished
            if self.finish_tick(j):
                return -1
        self.faults_injected["fsw_restarts"] += 1
        self.ready = False
        self.acked = faults.rejoin_tick - 1
        self._rejoin()
        self.wait_ready()
        return faults.rejoin_tick

    def finish_tick(self, k: int) -> bool:
        """Integrate over tick ``k``; True when it was the run's last tick."""
        self.model.advance(k)
        if self._state is not None:
            self.digest.state(self._state())
        self.ticks += 1
        self.completed = self._last
        if self._flush is not None and self.ticks % self.flush_every == 0:
            if self._held:
                self.log_held()  # a flushed log is complete up to this tick
            self._flush()
        return self._last

    # -- loops --------------------------------------------------------------------------

    def wait_ready(self) -> None:
        deadline = time.monotonic() + self.start_timeout_s
        while not self.ready:
            left = deadline - time.monotonic()
            if left <= 0:
                raise PeerLost(f"flight software not ready within {self.start_timeout_s:g} s")
            msg = self.bus.recv(min(left, 0.5))
            if msg is not None:
                self.handle(msg)

    def run_lockstep(self, progress=None) -> None:
        """The lockstep loop (module docstring). Without frame faults, each tick's CAN log
        entries and the digest of its sensor frames are written after its TICK is sent, while the
        fsw runs the tick (:meth:`log_held`), and so is the model's truth-log row where it can be
        formatted before the command comes (``prepare_row``): the tick is shorter by that work.
        The garbage collector is frozen and off for the loop
        (:func:`interfaces.can.pacing.enter_lockstep`)."""
        enter_lockstep()  # before the wait for the fsw: the collection delays nobody
        bus, handle, timeout = self.bus, self.handle, self.ack_timeout_s
        try:
            self.wait_ready()
            if not self._faulty:
                self._held = []
            self._lockstep_loop(bus, handle, timeout, progress)
        finally:
            if self._held is not None:
                self.log_held()
                self._held = None
            self.gc_cycle_garbage = leave_lockstep()

    def _lockstep_loop(self, bus, handle, timeout: float, progress) -> None:
        t0 = time.perf_counter()
        restart = self.faults.restart_tick
        held = self._held is not None
        #: the model's truth-log row of tick k, but for the command, formatted while the fsw runs
        #: tick k (optional: plant_sim.rv_roll.io.RvRollIO.prepare_row)
        prepare = getattr(self.model, "prepare_row", None)
        k = 0
        while k < self.model.n_ticks:
            if k == restart:
                k = self._restart_fsw(k)
                if k < 0:
                    break
            self.begin_tick(k)
            if held:
                self.log_held()
                if prepare is not None:
                    prepare(k)
            self._waiting = True
            while self.acked < k:
                msg = recv_lockstep(bus, timeout)
                if msg is None:
                    raise PeerLost(f"flight software did not acknowledge tick {k} within {timeout:g} s")
                handle(msg)
            self._waiting = False
            last = self.finish_tick(k)
            self.loop_s = time.perf_counter() - t0
            if progress is not None and k % 1000 == 0:
                progress(k)
            if last:
                break
            k += 1

    def run_realtime(self, progress=None, cpu: int | None = None, rt_priority: int | None = None) -> None:
        """The wall-clock loop; after start-up pinned to ``cpu`` at SCHED_FIFO ``rt_priority``
        where permitted, GC frozen and off (:mod:`interfaces.can.pacing`; refusals in
        :attr:`realtime_notices`)."""
        self._flags = FLAG_REALTIME
        self.wait_ready()
        self.realtime_notices = enter_realtime(cpu, rt_priority)
        where = trace_dir()
        flush = self._flush
        if where is not None:
            self.trace = CycleTrace("plant", ("begin", "advance", "progress", "ack_miss"), self.period_s)
            if flush is not None:
                self._flush = self.trace.timed_flush(flush)
        try:
            self._realtime_loop(progress)
        finally:
            self.gc_cycle_garbage = leave_realtime()
            self._flush = flush
            if self.trace is not None:
                self.trace.write(where)

    def _realtime_loop(self, progress) -> None:
        period = self.period_s
        clock = time.perf_counter
        t0 = clock()
        tr = self.trace
        if tr is not None:
            tr.t0 = t0
        last_heard = time.monotonic()
        for k in range(self.model.n_ticks):
            target = t0 + k * period
            if wait_for(self.bus, target, self.handle, tr):
                last_heard = time.monotonic()
            start = clock()
            missed = self.ack_missed(k)
            self.begin_tick(k)
            begun = clock()
            last = self.finish_tick(k)
            finished = clock()
            self.loop_s = finished - t0
            if time.monotonic() - last_heard > self.ack_timeout_s:
                raise PeerLost(f"flight software silent for {self.ack_timeout_s:g} s at tick {k}")
            if progress is not None and k % 1000 == 0:
                progress(k)
            if tr is not None:
                end = clock()
                told = end - finished if progress is not None and k % 1000 == 0 else 0.0
                tr.cycle(target, start, end, (begun - start, finished - begun - tr.flush_s, told,
                                              1 if missed else 0))
            if last:
                self._linger_stop(t0 + (k + 1) * period, tr)
                break
