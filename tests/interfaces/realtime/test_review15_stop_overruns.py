"""Review 15 (issue 15, "STOP repeats" and the realtime counters): the plant's ``bus_tx_overruns``
(README and bench/bench_bench.py: "frames the plant's lossy realtime bus dropped on a full fsw
queue", the figure the README uses for TICKs lost in a run) also counts the STOP copies.

After its last tick the plant sends the STOP tick again once a period for 50 ms
(``_linger_stop``), whether or not the fsw has already taken STOP and acknowledged it. An fsw
that took STOP from the first copy stops reading but keeps its socket while it writes its
stats and closes; the copies then fill its 10-datagram queue (``net.unix.max_dgram_qlen``) and
each further one is counted as an overrun: 39 of 50 measured with a peer that stopped
reading. A 0.5 s realtime run here: plant ``bus_tx_overruns`` 66 while the fsw counted 3 lost
frames and 1 tick gap. Here the fsw's side (its own process) reads every frame up to the STOP
tick, acknowledges every tick including STOP's, then stops reading (what fsw/node.py does): the
overruns may count the frames it lost before STOP (0 on a quiet machine), not more.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import can

from plant_sim import main as plant_main
from plant_sim.node import PlantNode
from tools import scenario

ROOT = Path(__file__).resolve().parents[3]
N_TICKS = 20

#: the fsw's side of the bus, in its own process: every TICK acknowledged, STOP's too, then
#: no more reading for 0.2 s (stats, tlog, shutdown) before its socket goes; prints the ticks seen
FSW_SIDE = """
import sys, time, can
from fsw import main as fsw_main
from fsw.node import FLAG_STOP
from tools import apps
_, codec = fsw_main.build("rv_roll", apps.get("rv_roll").fsw.new_param_table(), None)
bus = can.Bus(interface="localbus", channel=sys.argv[1])
print("ready", flush=True)
seen = []
while True:
    msg = bus.recv(3.0)
    if msg is None:
        break
    d = codec.decode(msg)
    if d is None or d[0] != "TICK":
        continue
    tick, flags = d[1]["TICK"], d[1]["FLAGS"]
    seen.append(tick)
    bus.send(codec.encode("FSW_ACK", {"HEALTH": 0, "TICK": tick, "EXEC_US": 1}, tick * 1e-3))
    if flags & FLAG_STOP:
        time.sleep(0.2)
        break
print(" ".join(map(str, seen)), codec.counters().lost, flush=True)
bus.shutdown()
"""


def test_stop_copies_to_an_fsw_that_took_stop_are_not_counted_as_overruns():
    sc = scenario.load("rv_roll_const_q")
    model, plant_codec = plant_main.build("rv_roll", sc.plant, None)
    base = tempfile.mkdtemp()
    os.chmod(base, 0o700)
    channel = os.path.join(base, "bus")
    fsw = subprocess.Popen([sys.executable, "-c", FSW_SIDE, channel], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    pbus = None
    try:
        assert fsw.stdout.readline().strip() == "ready"
        pbus = can.Bus(interface="localbus", channel=channel, send_timeout=0)   # the realtime plant's lossy bus
        time.sleep(0.3)   # each side sees the other's socket (peer list re-read on a change)
        plant = PlantNode(model, plant_codec, pbus, plant_main.BASE_PERIOD_S)
        plant.model.n_ticks = N_TICKS
        plant._flags = 2   # FLAG_REALTIME, as run_realtime sets it
        plant.ready = True
        plant._realtime_loop(None)
        out, _ = fsw.communicate(timeout=10)
        ticks, lost = [int(t) for t in out.split()[:-1]], int(out.split()[-1])
        assert ticks and ticks[-1] == N_TICKS - 1, f"premise: the fsw side took STOP (ticks {ticks})"
        assert plant.stop_repeats > 0   # premise: the copies were sent
        # every frame the fsw side missed before STOP is one it lost (its E2E counters: ``lost``;
        # on a quiet machine 0): the overruns may count those, and no more
        assert pbus.tx_overruns <= lost, \
            f"{pbus.tx_overruns} overruns counted, the fsw lost {lost} frames (STOP copies after its ACK)"
    finally:
        if fsw.poll() is None:
            fsw.kill()
            fsw.wait()
        if pbus is not None:
            pbus.shutdown()
