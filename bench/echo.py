"""Bare echo rate of a python-can transport: one process sends a frame, a second echoes it.

Used by bench/bench_bench.py beside the lockstep rate, and runnable alone:
``python bench/echo.py localbus:echo 5000``. Prints round trips per second.

Both sides wait for a frame as the lockstep nodes do (:func:`interfaces.can.pacing.recv_lockstep`:
polled, yielding the CPU, before a kernel wait; the garbage collector frozen and off for the
loop, :func:`interfaces.can.pacing.enter_lockstep`, in a tree whose nodes do so), so the echo rate is the same transport used
the same way, with nothing done per frame: the honest upper bound of the lockstep tick rate.
(An echo asleep in select() pays a wake-up per frame that the polling nodes do not, and its
rate understates the transport.)
"""

from __future__ import annotations

import subprocess
import sys
import time

import can

from interfaces.can.bus import open_bus, parse_spec
from interfaces.can import pacing
from interfaces.can.pacing import recv_lockstep

#: the garbage collector frozen and off in the loop where the tree's lockstep nodes do so
#: (``pacing.enter_lockstep``; ``bench_bench.py --before`` runs this file on older trees too)
enter_lockstep = getattr(pacing, "enter_lockstep", lambda: None)
leave_lockstep = getattr(pacing, "leave_lockstep", lambda: None)

ECHO_REQ, ECHO_REP = 0x700, 0x701


def echo_server(spec: str, n: int) -> None:
    bus = open_bus(parse_spec(spec))
    print("ready", flush=True)
    served = 0
    enter_lockstep()  # as the lockstep nodes: no collection in the loop
    while served < n:
        msg = recv_lockstep(bus, 5.0)
        if msg is None:
            break
        if msg.arbitration_id == ECHO_REQ:
            bus.send(can.Message(arbitration_id=ECHO_REP, data=msg.data, is_extended_id=False))
            served += 1
    leave_lockstep()
    bus.shutdown()


def echo_rate(spec: str, n: int = 5000, env: dict | None = None) -> float:
    """Round trips per second over ``spec`` between this process and a child echo process."""
    bus = open_bus(parse_spec(spec))
    child = subprocess.Popen([sys.executable, __file__, "--serve", spec, str(n + 200)],
                             stdout=subprocess.PIPE, text=True, env=env)
    assert child.stdout.readline().strip() == "ready"
    req = can.Message(arbitration_id=ECHO_REQ, data=bytes(8), is_extended_id=False)

    def round_trip() -> None:
        bus.send(req)
        while True:
            msg = recv_lockstep(bus, 2.0)
            if msg is None:
                raise RuntimeError(f"echo over {spec} timed out")
            if msg.arbitration_id == ECHO_REP:
                return

    time.sleep(0.2)
    enter_lockstep()
    for _ in range(200):
        round_trip()
    t0 = time.perf_counter()
    for _ in range(n):
        round_trip()
    rate = n / (time.perf_counter() - t0)
    leave_lockstep()
    child.wait(10)
    bus.shutdown()
    return rate


if __name__ == "__main__":
    if sys.argv[1] == "--serve":
        echo_server(sys.argv[2], int(sys.argv[3]))
    else:
        print(f"{sys.argv[1]}: {echo_rate(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5000):.0f} round trips/s")
