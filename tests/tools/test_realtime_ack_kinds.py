"""The plant tells its realtime ACK misses apart (plant_sim/node.py, module docstring).

README "Benchmarks" (realtime): an ACK miss is counted at the start of tick k when ACK(k-1) has
not come; ``ack_late`` counts the ACKs that came after that deadline, ``ack_skipped`` the ticks
never acknowledged because the next ACK was for a newer tick. Fed here by hand: ticks begun and
ACK frames encoded by the fsw's own codec, in the order the realtime loop meets them.
"""

from __future__ import annotations

import can

from fsw import main as fsw_main
from plant_sim import main as plant_main
from plant_sim.node import FLAG_REALTIME, PlantNode
from tools import apps, scenario


def _pair():
    sc = scenario.load("rv_roll_const_q")
    table = apps.get("rv_roll").fsw.new_param_table()
    _, fsw_codec = fsw_main.build("rv_roll", table, None)
    model, plant_codec = plant_main.build("rv_roll", sc.plant, None)
    bus = can.Bus(interface="virtual", channel="ack-kinds-test")
    plant = PlantNode(model, plant_codec, bus, plant_main.BASE_PERIOD_S)
    plant._flags = FLAG_REALTIME  # as run_realtime sets it
    return plant, fsw_codec, bus


def _ack(codec, tick: int) -> can.Message:
    msg = codec.encode("FSW_ACK", {"HEALTH": 0, "TICK": tick, "EXEC_US": 10}, 0.0)
    return can.Message(arbitration_id=msg.arbitration_id, data=bytearray(msg.data), is_extended_id=False)


def test_late_and_skipped_acks_are_counted_apart():
    plant, fsw, bus = _pair()
    try:
        plant.begin_tick(0)
        plant.handle(_ack(fsw, 0))        # ACK(0) while tick 0 is the newest: on time
        plant.begin_tick(1)
        plant.begin_tick(2)
        plant.handle(_ack(fsw, 1))        # ACK(1) after tick 2 began: late
        plant.begin_tick(3)
        plant.begin_tick(4)
        plant.handle(_ack(fsw, 4))        # ACK(4): on time, and ACK(2), ACK(3) never came
        assert (plant.acked, plant.ack_late, plant.ack_skipped) == (4, 1, 2)
    finally:
        bus.shutdown()
