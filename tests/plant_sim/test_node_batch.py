"""Lockstep over localbus sends a tick in one datagram per side (plant_sim/node.py
``_begin_batched``, fsw/node.py ``_handle_batched``, ``LocalBus.send_batch``).

The plant's sensor frames and TICK(k) go as one datagram, the fsw's commands and ACK(k) as
another, and the run computes exactly what it computed frame by frame: the digests of the
plant and fsw nodes (every frame's bytes, in order, and the plant's state) equal those of the
same scenario in process (tools.inprocess, no bus: tests/tools/test_digest.py's oracle).
Before the batching each frame was its own datagram: 2 to 3 a tick from each side for rv_roll.
"""

from __future__ import annotations

import threading

from fsw import main as fsw_main
from fsw.node import FswNode
from interfaces.can.localbus import LocalBus
from plant_sim import main as plant_main
from plant_sim.node import PlantNode
from tools import apps, scenario
from tools.inprocess import InProcessRun


class CountingBus(LocalBus):
    """A LocalBus that counts the datagrams it sends and the frames in them."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.datagrams = 0

    def _deliver(self, datagram: bytes) -> None:
        self.datagrams += 1
        super()._deliver(datagram)


def test_a_tick_is_one_datagram_each_way_and_the_digests_are_the_in_process_ones(tmp_path):
    sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.2"})
    channel = str(tmp_path / "bus")
    model, pcodec = plant_main.build("rv_roll", sc.plant, None)
    plant = PlantNode(model, pcodec, CountingBus(channel), plant_main.BASE_PERIOD_S)
    table = apps.get("rv_roll").fsw.new_param_table()
    app, fcodec = fsw_main.build("rv_roll", table, None)
    fsw = FswNode(app, fcodec, CountingBus(channel))
    thread = threading.Thread(target=fsw.run_lockstep)
    thread.start()
    try:
        plant.run_lockstep()
    finally:
        thread.join(30)
        plant.bus.shutdown()
        fsw.bus.shutdown()
    ticks = plant.ticks
    assert ticks == model.n_ticks == 200
    # one datagram a tick from the plant; from the fsw one a tick plus its READY announcements
    # (one per 0.1 s until the first TICK: at least one) - frame by frame it was >= 2 a tick each
    assert plant.bus.datagrams == ticks
    assert ticks < fsw.bus.datagrams <= ticks + 3
    ref = InProcessRun(sc)
    ref.run()
    assert plant.digest.hexdigest == ref.digest_plant.hexdigest
    assert fsw.digest.hexdigest == ref.digest_fsw.hexdigest
