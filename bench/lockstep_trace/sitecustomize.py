"""Timeline tracer of a two-process lockstep run, for ``bench/lockstep_timeline.py`` only.

Loaded by every Python process whose path holds this directory; active only in the fsw and plant
processes (``fsw.main``, ``plant_sim.main``) when ``HIL_LOCKSTEP_TIMELINE`` names a directory. It
wraps, from outside (no bench code is changed): ``LocalBus.send`` / ``_deliver`` (a datagram's
send: start and end), ``LocalBus._recv_internal`` (a frame taken from the socket), the kernel
waits (``select`` with a timeout), the nodes' lockstep waits (``recv_lockstep``), the plant's
``begin_tick`` / ``finish_tick``, the fsw's ``run_tick`` (with the CPU it runs on, ``sched_getcpu``)
and every garbage collection; each event a ``(perf_counter_ns, code, value)`` in a list, written
at exit as ``<side>.pkl`` with the process's CPU time (``os.times``). ``perf_counter`` is
CLOCK_MONOTONIC, shared by the two processes, so their events line up. With
``HIL_LOCKSTEP_PIN=1`` (``--pin``) the fsw is pinned to the first CPU this process may use, the
plant to the second (``os.sched_setaffinity``): the two sides on two CPUs for the whole run.
"""

import atexit
import os

_DIR = os.environ.get("HIL_LOCKSTEP_TIMELINE")
with open("/proc/self/cmdline", "rb") as _f:
    _CMD = _f.read()
_SIDE = "fsw" if b"fsw.main" in _CMD else "plant" if b"plant_sim.main" in _CMD else None

SEND, SENT, RECV, WAIT, WOKE, LS_WAIT, LS_GOT = 1, 2, 3, 4, 5, 6, 7
BEGIN, BEGUN, FINISH, FINISHED, RUN, RAN, GC = 10, 11, 12, 13, 20, 21, 30


def _install(directory: str, side: str) -> None:
    import ctypes
    import gc
    import pickle
    import select as select_module
    import struct
    import time

    import interfaces.can.localbus as lb
    import interfaces.can.pacing as pacing

    if os.environ.get("HIL_LOCKSTEP_PIN") == "1":
        cpus = sorted(os.sched_getaffinity(0))
        if len(cpus) >= 2:
            os.sched_setaffinity(0, {cpus[0] if side == "fsw" else cpus[1]})
    ns = time.perf_counter_ns
    events: list = []
    rec = events.append
    cpu = ctypes.CDLL(None).sched_getcpu

    if hasattr(lb.LocalBus, "_deliver"):  # a tree that sends batch datagrams (h-speed6)
        deliver = lb.LocalBus._deliver

        def traced_deliver(self, datagram):
            last_id = struct.unpack_from("<I", datagram, len(datagram) - 14)[0]  # 8-byte frames
            rec((ns(), SEND, last_id))
            deliver(self, datagram)
            rec((ns(), SENT, last_id))
        lb.LocalBus._deliver = traced_deliver
    else:
        send = lb.LocalBus.send

        def traced_send(self, msg, timeout=None):
            rec((ns(), SEND, msg.arbitration_id))
            send(self, msg, timeout)
            rec((ns(), SENT, msg.arbitration_id))
        lb.LocalBus.send = traced_send
    recv_internal = lb.LocalBus._recv_internal

    def traced_recv_internal(self, timeout):
        got = recv_internal(self, timeout)
        if got[0] is not None:
            rec((ns(), RECV, got[0].arbitration_id))
        return got
    lb.LocalBus._recv_internal = traced_recv_internal

    class _Select:  # localbus's module-level ``select``: only its kernel waits are recorded
        @staticmethod
        def select(r, w, x, timeout=None):
            if timeout == 0:
                return select_module.select(r, w, x, 0)
            rec((ns(), WAIT, 0))
            ready = select_module.select(r, w, x, timeout)
            rec((ns(), WOKE, len(ready[0])))
            return ready
    lb.select = _Select

    lockstep_wait = pacing.recv_lockstep

    def traced_wait(bus, timeout_s, poll_s=pacing.LOCKSTEP_POLL_S):
        rec((ns(), LS_WAIT, 0))
        msg = lockstep_wait(bus, timeout_s, poll_s)
        rec((ns(), LS_GOT, 0))
        return msg

    def mark(cls, name, code):
        inner = getattr(cls, name)

        def traced(self, *args):
            rec((ns(), code, cpu()))
            out = inner(self, *args)
            rec((ns(), code + 1, 0))
            return out
        setattr(cls, name, traced)

    if side == "plant":
        import plant_sim.node as node
        mark(node.PlantNode, "begin_tick", BEGIN)
        mark(node.PlantNode, "finish_tick", FINISH)
    else:
        import fsw.node as node
        mark(node.FswNode, "run_tick", RUN)
    node.recv_lockstep = traced_wait

    started = {}

    def on_gc(phase, info):
        if phase == "start":
            started["t"] = ns()
        else:
            rec((started["t"], GC + info["generation"], ns() - started["t"]))
    gc.callbacks.append(on_gc)

    def dump():
        t = os.times()
        with open(os.path.join(directory, f"{side}.pkl"), "wb") as f:
            pickle.dump({"events": events, "cpu_s": t.user + t.system}, f)
    atexit.register(dump)


if _DIR and _SIDE:
    _install(_DIR, _SIDE)
