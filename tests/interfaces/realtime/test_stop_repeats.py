"""Realtime STOP survives a dropped frame (plant_sim/node.py ``_linger_stop``, fsw/node.py ``handle``).

The realtime bus is lossy (a frame to a full fsw queue is dropped and counted). A dropped STOP
tick left the fsw running until its 5 s watchdog ended it with exit status 3 and the run
failed. The plant now sends
its STOP tick again once a period for STOP_REPEAT_S = 50 ms; the fsw takes STOP from whichever
copy arrives and counts the others as repeats, not as gaps in the TICK counter.
"""

from __future__ import annotations

import can

from fsw import main as fsw_main
from fsw.node import FLAG_STOP, FswNode
from plant_sim.node import STOP_REPEAT_S
from tests.tools.test_realtime_ack_kinds import _pair
from tools import apps


def _fsw():
    table = apps.get("rv_roll").fsw.new_param_table()
    app, codec = fsw_main.build("rv_roll", table, None)
    bus = can.Bus(interface="virtual", channel="stop-repeats-fsw")
    return FswNode(app, codec, bus), bus


def _tick(plant_codec, k: int, flags: int) -> can.Message:
    msg = plant_codec.encode("TICK", {"FLAGS": flags, "TICK": k, "BASE_US": 1000}, k * 1e-3)
    return can.Message(arbitration_id=msg.arbitration_id, data=bytearray(msg.data), is_extended_id=False)


def test_the_plant_repeats_its_stop_tick_once_a_period_after_the_last_tick():
    plant, fsw_codec, bus = _pair()
    listener = can.Bus(interface="virtual", channel="ack-kinds-test")  # the fsw's end of _pair's bus
    try:
        plant.model.n_ticks = 3
        plant._flags = 2  # FLAG_REALTIME, as run_realtime sets it
        plant._realtime_loop(None)
        ticks = []
        while (msg := listener.recv(0.0)) is not None:
            decoded = fsw_codec.decode(msg)  # (each copy is a new frame: its own E2E counter)
            if decoded is not None and decoded[0] == "TICK":
                ticks.append(dict(decoded[1]))  # (the codec reuses its dict)
        stops = [t for t in ticks if t["FLAGS"] & FLAG_STOP]
        assert [t["TICK"] for t in ticks[:3]] == [0, 1, 2]
        # the STOP tick (2) and then its copies, one per 1 ms period for 50 ms
        assert len(stops) == 1 + round(STOP_REPEAT_S / 1e-3) == 1 + plant.stop_repeats
        assert {t["TICK"] for t in stops} == {2}
    finally:
        listener.shutdown()
        bus.shutdown()


def test_the_fsw_takes_stop_from_a_copy_and_counts_copies_as_repeats_not_gaps():
    plant, _, pbus = _pair()
    node, bus = _fsw()
    try:
        codec = plant.codec
        node.handle(_tick(codec, 0, 2), run_on_tick=False)
        node.handle(_tick(codec, 1, 2), run_on_tick=False)
        # the STOP tick 2 was dropped: its first copy stops the fsw, the next is a repeat
        node.handle(_tick(codec, 2, 2 | FLAG_STOP), run_on_tick=False)
        assert node.stopped and node.last_tick == 2
        node.handle(_tick(codec, 2, 2 | FLAG_STOP), run_on_tick=False)
        assert (node.tick_gaps, node.tick_repeats) == (0, 1)
    finally:
        bus.shutdown()
        pbus.shutdown()
