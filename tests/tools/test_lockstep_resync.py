"""Lockstep protocol: a corrupt TICK or FSW_ACK is counted and the run goes on at once.

README "The bench protocol": bad frames are counted and dropped. A TICK or FSW_ACK is a round
trip of its own: before the fix one corrupt TICK (or ACK) left the plant waiting for an ACK
that never came, and the run stalled until the liveness watchdog ended it. Now the fsw answers
a corrupt TICK with FSW_ACK(RESEND_TICK), the plant re-sends TICK(k) on that or on a corrupt
ACK, and the fsw answers a repeated TICK with its ACK without running the tick twice: the run
computes exactly what an undisturbed run computes (same digests, see interfaces.can.digest).
"""

from __future__ import annotations

import itertools
import threading
import time

import can
import pytest

from fsw import main as fsw_main
from fsw.node import FswNode
from plant_sim import main as plant_main
from plant_sim.node import PlantNode
from tools import apps, scenario

WATCHDOG_S = 3.0  # both sides; a stalled run would take at least this long
_channels = itertools.count()


class CorruptingBus:
    """A bus that flips bits in the CRC byte of the first transmission of one frame id whose
    TICK signal (bytes 2-5, little-endian, in TICK and FSW_ACK alike) is one of ``ticks``."""

    def __init__(self, bus: can.BusABC, frame_id: int, ticks: set[int]) -> None:
        self.bus, self.frame_id, self.ticks = bus, frame_id, set(ticks)

    def send(self, msg: can.Message, timeout=None) -> None:
        if msg.arbitration_id == self.frame_id:
            tick = int.from_bytes(msg.data[2:6], "little")
            if tick in self.ticks:
                self.ticks.discard(tick)
                msg.data[0] ^= 0x5A
        self.bus.send(msg)

    def recv(self, timeout=None):
        return self.bus.recv(timeout)

    def shutdown(self) -> None:
        self.bus.shutdown()


def _lockstep(corrupt_tick: set[int] = frozenset(), corrupt_ack: set[int] = frozenset()):
    """0.2 s of rv_roll_const_q, plant and fsw in two threads over python-can's virtual bus."""
    sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.2"})
    table = apps.get("rv_roll").fsw.new_param_table()
    table.update(sc.fsw_params)
    app, fsw_codec = fsw_main.build("rv_roll", table, None)
    model, plant_codec = plant_main.build("rv_roll", sc.plant, None)
    channel = f"resync-{next(_channels)}"
    plant_bus = CorruptingBus(can.Bus(interface="virtual", channel=channel), plant_codec.frame_id("TICK"),
                              set(corrupt_tick))
    fsw_bus = CorruptingBus(can.Bus(interface="virtual", channel=channel), fsw_codec.frame_id("FSW_ACK"),
                            set(corrupt_ack))
    plant = PlantNode(model, plant_codec, plant_bus, plant_main.BASE_PERIOD_S, ack_timeout_s=WATCHDOG_S)
    fsw = FswNode(app, fsw_codec, fsw_bus, tick_timeout_s=WATCHDOG_S)
    errors = []

    def serve():
        try:
            fsw.run_lockstep()
        except Exception as exc:  # reported by the assertion below
            errors.append(exc)

    t0 = time.monotonic()
    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        plant.run_lockstep()
    finally:
        thread.join(WATCHDOG_S + 2)
        plant_bus.shutdown()
        fsw_bus.shutdown()
    assert not errors, errors
    return plant, fsw, time.monotonic() - t0


@pytest.fixture(scope="module")
def clean():
    return _lockstep()


def test_corrupt_tick_is_counted_and_the_run_goes_on(clean):
    # TICK(0) and TICK(50) corrupted once each
    plant, fsw, wall = _lockstep(corrupt_tick={0, 50})
    assert plant.completed and plant.ticks == 200
    assert wall < WATCHDOG_S, "the run stalled until the watchdog"
    assert fsw.tick_corrupt == 2 and plant.tick_resends == 2
    assert fsw.codec.counters("TICK").crc_errors == 2
    assert fsw.tick_gaps == 0 and fsw.ticks == 200  # every tick run exactly once
    # the corrupt frame is one integrity error, not also a lost frame
    assert fsw.codec.counters().lost == 0
    # and the run computed exactly what the undisturbed one did
    assert (fsw.digest.hexdigest, plant.digest.hexdigest) == (clean[1].digest.hexdigest,
                                                             clean[0].digest.hexdigest)


def test_corrupt_ack_is_counted_and_the_run_goes_on(clean):
    # ACK(0), ACK(98) and ACK(199), the last tick's (STOP), after which the fsw would stop
    # listening, corrupted once each
    plant, fsw, wall = _lockstep(corrupt_ack={0, 98, 199})
    assert plant.completed and plant.ticks == 200
    assert wall < WATCHDOG_S, "the run stalled until the watchdog"
    assert plant.ack_corrupt == 3 and plant.tick_resends == 3
    assert fsw.tick_repeats == 3 and fsw.ticks == 200 and fsw.tick_gaps == 0
    assert plant.codec.counters().lost == 0
    assert (fsw.digest.hexdigest, plant.digest.hexdigest) == (clean[1].digest.hexdigest,
                                                             clean[0].digest.hexdigest)


def test_undisturbed_run_has_no_resends(clean):
    plant, fsw, _ = clean
    assert plant.completed and plant.tick_resends == 0 and plant.ack_corrupt == 0
    assert fsw.tick_corrupt == 0 and fsw.tick_repeats == 0
    assert plant.digest.states == 200 and fsw.digest.ticks == 200
