"""Real-time pacing of a bench process on the wall clock (both sides' ``run_realtime``).

* Absolute deadlines: cycle k is due at ``t0 + k * period`` (no drift from late cycles); a node
  waits for it by receiving frames with a timeout that ends :data:`SPIN_S` before the deadline
  (the kernel wakes a sleeper some tens of microseconds late), then polls the bus without
  blocking until the deadline: :func:`wait_for`.
* :func:`enter_realtime` after start-up: the process pinned to one CPU (``os.sched_setaffinity``;
  ``hil run`` puts the fsw and the plant on different CPUs where there are two), real-time
  priority ``SCHED_FIFO`` when asked and permitted, and the garbage collector's start-up objects
  frozen (``gc.freeze``) and collection off for the loop (the per-tick paths build no cycles:
  tests/fsw/test_node_allocations.py); :func:`leave_realtime` turns collection back on.
* :func:`enter_lockstep` / :func:`leave_lockstep`: the same garbage-collector freeze for the
  lockstep loops (no pinning, no priority). Why: a collection is a pause of the whole side, and
  the other side, waiting for its frame, outlasts its poll window and sleeps in the kernel: in a
  traced 5,000-tick rv_roll run each side made ~130 young collections of ~28 us and one full
  one of 14-24 ms (the start-up's objects traversed), 4 % of the loop; frozen, the full
  collection has nothing to traverse, and off, none runs in the loop
  (``bench/lockstep_timeline.py`` counts them).
"""

from __future__ import annotations

import gc
import math
import os
import time

SPIN_S = 100e-6  #: the last part of each period is spent polling, not sleeping
#: lockstep: how long a node polls for the peer's next frame before it sleeps in the kernel
#: (see :func:`recv_lockstep`); the peer's answer takes some tens of microseconds
LOCKSTEP_POLL_S = 100e-6


def wait_for(bus, target: float, handle, trace=None) -> int:
    """Wait for the deadline ``target`` (``time.perf_counter`` s), handing every frame that comes
    meanwhile to ``handle`` as it arrives: receive with a timeout that ends :data:`SPIN_S`
    before the deadline, then poll the bus without blocking until it (at least one poll, also
    when late). Returns the frames handled. ``trace``: a
    :class:`interfaces.can.cycle_trace.CycleTrace` or None. A deadline that is not a finite
    number (NaN, inf: a clock grid never found) raises ValueError: the wait would never end
    (``left <= 0.0`` is never true for NaN), a core spinning for the rest of the run.

    Sleeping off the bus (``time.sleep``, the frames left queued until the spin, so that the
    peer's frames wake nobody) was tried: on the loaded machine (load 12-24) the two could not
    be told apart (medians of 43-1,512 us against 7-1,220 us at normal priority, the same
    within the noise at SCHED_FIFO, 5-10 s runs side by side), so the wait measured on the
    quiet machine was kept."""
    if not math.isfinite(target):
        raise ValueError(f"wait_for: deadline {target} is not a finite time")
    clock = time.perf_counter
    n = 0
    while True:
        left = target - clock()
        timeout = left - SPIN_S if left > SPIN_S else 0.0
        if trace is None:
            msg = bus.recv(timeout)
        else:
            t = clock()
            msg = bus.recv(timeout)
            back = clock()
            trace.waited(timeout, t, back)
        if msg is not None:
            handle(msg)
            n += 1
            if trace is not None:
                trace.handled(back, clock())
        elif left <= 0.0:
            return n


def recv_lockstep(bus, timeout_s: float, poll_s: float = LOCKSTEP_POLL_S):
    """The next frame for a lockstep wait (None after ``timeout_s``): polled without blocking,
    yielding the CPU between polls, for ``poll_s``, then waited for in the kernel.

    Why: a datagram to a process asleep in select() wakes it, and on a loaded machine the
    kernel often runs the woken receiver at once on the sender's CPU, so each frame of a tick
    costs the sender a context-switch pair inside its sendto() (the plant's sendto took 72 us
    on average, measured with cProfile in a 2-process run). A receiver that is polling is not
    asleep: the sender's frames go into its queue without a wake-up."""
    msg = bus.recv(0.0)
    if msg is not None:
        return msg
    until = time.perf_counter() + poll_s
    while time.perf_counter() < until:
        os.sched_yield()
        msg = bus.recv(0.0)
        if msg is not None:
            return msg
    return bus.recv(timeout_s)


def first_cycle_s(tick_seen_s: float, now_s: float, period_s: float, phase: float) -> float:
    """Time (s, ``time.perf_counter``) of a realtime node's first cycle: ``phase`` of a period
    after a tick of the peer's clock (one was seen at ``tick_seen_s``), the first such moment at
    or after ``now_s``. Both sides read the same monotonic clock, so the offset holds all run."""
    t0 = tick_seen_s + phase * period_s
    if t0 < now_s:
        t0 += math.ceil((now_s - t0) / period_s) * period_s
    return t0


def enter_realtime(cpu: int | None = None, rt_priority: int | None = None) -> list[str]:
    """Pin to ``cpu``, take SCHED_FIFO ``rt_priority`` (1-99), freeze and stop the GC.
    Returns one-line notices for what was refused (never raises)."""
    notices = []
    if cpu is not None and hasattr(os, "sched_setaffinity"):
        try:
            os.sched_setaffinity(0, {cpu})
        except OSError as exc:
            notices.append(f"CPU affinity {cpu} not set ({exc.strerror})")
    if rt_priority:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(rt_priority))
        except (OSError, AttributeError) as exc:
            notices.append(f"SCHED_FIFO priority {rt_priority} refused ({getattr(exc, 'strerror', exc)}): "
                           "normal priority (needs CAP_SYS_NICE or an rtprio limit)")
    enter_lockstep()
    return notices


def leave_realtime() -> int:
    """Collection back on (after the loop); returns what a collection then found unreachable:
    the objects the loop left in reference cycles, which nothing freed while collection was off
    (a loop that makes cycles per tick would grow without bound: the nodes report this count,
    ``gc_cycle_garbage``, and a test holds it independent of the run's length). The collection
    traverses the loop's objects only (the start-up's are still frozen: a whole-heap collection
    took up to 0.7 s in the plant, past the watchdogs' bounds of ``test_claims_protocol.py``); then
    the start-up's objects are unfrozen, so a process that goes on (a test, a tool that runs a
    node) sees every object again (``gc.get_referrers`` does not search frozen ones)."""
    found = gc.collect()
    gc.unfreeze()
    gc.enable()
    return found


def enter_lockstep() -> None:
    """Before a loop: the start-up's objects collected and frozen (``gc.freeze``: never traversed
    again), collection off; :func:`leave_lockstep` turns it back on."""
    gc.collect()
    gc.freeze()
    gc.disable()


leave_lockstep = leave_realtime  #: collection back on after a lockstep loop


def fifo_permitted(rt_priority: int) -> str | None:
    """None when this process may take SCHED_FIFO ``rt_priority`` (tried and undone), else why not."""
    try:
        before = os.sched_getscheduler(0), os.sched_getparam(0)
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(rt_priority))
        os.sched_setscheduler(0, before[0], before[1])
    except (OSError, AttributeError) as exc:
        return getattr(exc, "strerror", None) or str(exc)
    return None
