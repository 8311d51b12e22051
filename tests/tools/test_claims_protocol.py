"""README "The bench protocol (lockstep)": the frame order of a tick, the announcement, STOP,
the liveness watchdogs and dying with the parent, each checked on the wire or on the process.

The order is read by a third, passive node on python-can's virtual bus (it sees every frame
either side sends) and decoded with cantools from the DBC, not with the bench's codec.
"""

from __future__ import annotations

import gc
import itertools
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import can
import cantools
import pytest

from fsw import main as fsw_main
from fsw.node import FswNode, PeerLost
from plant_sim import main as plant_main
from plant_sim.node import PeerLost as PlantPeerLost
from plant_sim.node import PlantNode
from tools import apps, scenario

ROOT = Path(__file__).resolve().parents[2]
DBC = cantools.database.load_file(str(ROOT / "interfaces" / "can" / "rv_roll.dbc"))
READY = 0xFFFFFFFF  # README: "Before tick 0 the fsw announces itself (FSW_ACK 0xFFFFFFFF)"
_channels = itertools.count()


def _nodes(duration_s: str, channel: str, watchdog_s: float = 5.0):
    sc = scenario.load("rv_roll_const_q", {"run.duration_s": duration_s})
    table = apps.get("rv_roll").fsw.new_param_table()
    table.update(sc.fsw_params)
    app, fsw_codec = fsw_main.build("rv_roll", table, None)
    model, plant_codec = plant_main.build("rv_roll", sc.plant, None)
    plant = PlantNode(model, plant_codec, can.Bus(interface="virtual", channel=channel),
                      plant_main.BASE_PERIOD_S, ack_timeout_s=watchdog_s)
    fsw = FswNode(app, fsw_codec, can.Bus(interface="virtual", channel=channel), tick_timeout_s=watchdog_s)
    return sc, plant, fsw


@pytest.fixture(scope="module")
def wire():
    """Every frame of 0.1 s of rv_roll_const_q (100 ticks), in the order it was sent."""
    channel = f"claims-wire-{next(_channels)}"
    spy = can.Bus(interface="virtual", channel=channel)
    sc, plant, fsw = _nodes("0.1", channel)
    thread = threading.Thread(target=fsw.run_lockstep, daemon=True)
    thread.start()
    plant.run_lockstep()
    thread.join(10)
    frames = []
    while (msg := spy.recv(0)) is not None:
        m = DBC.get_message_by_frame_id(msg.arbitration_id)
        frames.append((m.name, DBC.decode_message(msg.arbitration_id, bytes(msg.data), scaling=False)))
    for bus in (spy, plant.bus, fsw.bus):
        bus.shutdown()
    assert plant.completed and not thread.is_alive()
    return sc, frames


def test_announcement_then_each_tick_in_the_protocols_order(wire):
    # README: each 1 ms tick the plant sends RATE_SENSOR, every 10th tick THRUST_AIR, then
    # TICK(k); the fsw answers VALVE_CMD then FSW_ACK(k); before tick 0 it announces itself
    _, frames = wire
    first = next(i for i, (name, _) in enumerate(frames) if name != "FSW_ACK")
    assert first >= 1 and all(s["TICK"] == READY for _, s in frames[:first])
    rest = [f for f in frames[first:] if not (f[0] == "FSW_ACK" and f[1]["TICK"] == READY)]
    ticks = [s["TICK"] for name, s in rest if name == "TICK"]
    assert ticks == list(range(100))
    with_thrust = []
    i = 0
    for k in ticks:
        assert rest[i][0] == "RATE_SENSOR", (k, rest[i])
        i += 1
        if rest[i][0] == "THRUST_AIR":
            with_thrust.append(k)
            i += 1
        assert rest[i][0] == "TICK" and rest[i][1]["TICK"] == k
        assert rest[i + 1][0] == "VALVE_CMD"
        assert rest[i + 2][0] == "FSW_ACK" and rest[i + 2][1]["TICK"] == k
        i += 3
    assert i == len(rest)
    # every 10th tick, starting with the first
    assert with_thrust == list(range(0, 100, 10))


def test_only_the_last_tick_carries_stop(wire):
    _, frames = wire
    flags = [s["FLAGS"] & 1 for name, s in frames if name == "TICK"]  # DBC: FLAGS bit 0 STOP
    assert flags == [0] * 99 + [1]


def test_roll_rate_is_raw_int16_at_1_128_rad_s(wire):
    # README: RATE_SENSOR carries the roll rate as raw int16 at 1/128 rad/s
    sig = DBC.get_message_by_name("RATE_SENSOR").get_signal_by_name("ROLL_RATE")
    assert sig.length == 16 and sig.is_signed and sig.scale == 1 / 128
    sc, frames = wire
    raw0 = next(s["ROLL_RATE"] for name, s in frames if name == "RATE_SENSOR")
    assert raw0 == round(sc.plant["vehicle.p0_rad_s"] * 128)  # p0 = 18.8 rad/s: 2406 LSB


# -- liveness watchdogs --------------------------------------------------------------------------

def _first_tick_then_silence(fsw: FswNode, plant_codec, bus: can.BusABC) -> None:
    """Wait for the fsw's announcement, send TICK(0), then nothing."""
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        msg = bus.recv(0.2)
        if msg is not None and msg.arbitration_id == DBC.get_message_by_name("FSW_ACK").frame_id:
            break
    bus.send(plant_codec.encode("TICK", {"FLAGS": 0, "TICK": 0, "BASE_US": 1000}))


@pytest.mark.parametrize("watchdog_s", [0.3, 0.8])
def test_fsw_watchdog_ends_the_node_when_the_plant_falls_silent(watchdog_s):
    # README: both sides have a liveness watchdog (--timeout): the fsw gives up watchdog_s
    # after the plant's last frame, not before and not much later
    channel = f"claims-fsw-wd-{next(_channels)}"
    _, plant, fsw = _nodes("0.1", channel, watchdog_s)
    plant.bus.shutdown()
    plant_bus = can.Bus(interface="virtual", channel=channel)
    feeder = threading.Thread(target=_first_tick_then_silence, args=(fsw, plant.codec, plant_bus), daemon=True)
    feeder.start()
    t0 = None
    try:
        with pytest.raises(PeerLost, match="plant silent"):
            orig = fsw.handle

            def handle(msg, *a, **kw):
                nonlocal t0
                t0 = time.monotonic()
                return orig(msg, *a, **kw)
            fsw.handle = handle
            fsw.run_lockstep()
        waited = time.monotonic() - t0
    finally:
        feeder.join(5)
        plant_bus.shutdown()
        fsw.bus.shutdown()
    assert watchdog_s <= waited < watchdog_s + 0.5


@pytest.mark.parametrize("watchdog_s", [0.3, 0.8])
def test_plant_watchdog_ends_the_run_when_the_fsw_falls_silent(watchdog_s):
    channel = f"claims-plant-wd-{next(_channels)}"
    _, plant, fsw = _nodes("0.1", channel, watchdog_s)
    fsw.announce()  # the fsw says it is ready, then never answers a TICK
    # the loop's start-up collection (pacing.enter_lockstep) traverses every object not frozen:
    # in a node's own process a few ms, in this pytest process after 2,000 tests up to ~0.5 s,
    # which is not the watchdog's; frozen here as a node's start-up leaves its own heap
    gc.collect()
    gc.freeze()
    t0 = time.monotonic()
    try:
        with pytest.raises(PlantPeerLost, match="did not acknowledge tick 0"):
            plant.run_lockstep()
        waited = time.monotonic() - t0
    finally:
        gc.unfreeze()
        plant.bus.shutdown()
        fsw.bus.shutdown()
    assert watchdog_s <= waited < watchdog_s + 0.5


def test_watchdog_default_is_5_s_on_every_side():
    import argparse

    from tools import run_cmd

    assert fsw_main._parser().parse_args([]).tick_timeout == 5.0
    assert plant_main._parser().parse_args(["--out", "x"]).ack_timeout == 5.0
    p = argparse.ArgumentParser()
    run_cmd.register(p.add_subparsers())
    assert p.parse_args(["run", "rv_roll_const_q"]).timeout == 5.0


# -- die with the parent ---------------------------------------------------------------------------

PARENT = textwrap.dedent("""
    import os, subprocess, sys, time
    # as hil run does (interfaces.lifecycle.parent_env): the child learns who its parent is
    child = subprocess.Popen([sys.executable, "-m", sys.argv[2], *sys.argv[3:]],
                             env=dict(os.environ, HIL_PARENT_PID=str(os.getpid())))
    print(child.pid, flush=True)
    if sys.argv[1] == "exit-at-once":
        os._exit(0)
    time.sleep(60)
""")

CHILDREN = [("fsw.main", ["--mavlink", "none"]), ("plant_sim.main", ["--out", "{tmp}/out"])]


def _spawn(how: str, module: str, args: list[str], tmp_path: Path):
    """A parent process that starts ``module`` on its own localbus channel under ``tmp_path``."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), HIL_LOCALBUS_DIR=str(tmp_path / "bus"))
    argv = [sys.executable, "-c", PARENT, how, module, "--can", "localbus:orphan",
            *(a.format(tmp=tmp_path) for a in args)]
    parent = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True)
    return parent, int(parent.stdout.readline())


def _wait(cond, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while not cond() and time.monotonic() < end:
        time.sleep(0.05)
    return cond()


@pytest.mark.parametrize("module, args", CHILDREN)
def test_each_process_dies_with_its_parent(module, args, tmp_path):
    # README: both sides die with their parent (PR_SET_PDEATHSIG): SIGKILL the parent (no
    # chance to clean up) while the child waits for its peer, and the child is gone within 3 s,
    # long before its 30 s start-up wait would end it
    parent, child = _spawn("stay", module, args, tmp_path)
    try:
        # the child opens its bus (a member of the channel directory) after die_with_parent()
        assert _wait(lambda: any((tmp_path / "bus").glob("orphan/*")), 30), "the child never opened its bus"
        assert _alive(child), "the child ended by itself"
        parent.kill()
        parent.wait(5)
        assert _wait(lambda: not _alive(child), 3)
    finally:
        if _alive(child):
            os.kill(child, signal.SIGKILL)
        if parent.poll() is None:
            parent.kill()


# failed before interfaces.lifecycle checked the parent after arming PR_SET_PDEATHSIG
def test_a_child_whose_parent_died_during_its_start_up_ends_too(tmp_path):
    module, args = CHILDREN[0]
    parent, child = _spawn("exit-at-once", module, args, tmp_path)
    try:
        parent.wait(5)
        assert _wait(lambda: not _alive(child), 4)
    finally:
        if _alive(child):
            os.kill(child, signal.SIGKILL)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("app", ["rv_roll", "rollout", "spin", "mrv"])
def test_every_sensor_frame_carries_a_sample_tick(app):
    # README (bench protocol, health): every input is aged by its sample's own tick, not by its
    # arrival (issue 9): each frame the plant sends, but the bench's own TICK, has SAMPLE_TICK
    db = cantools.database.load_file(str(ROOT / "interfaces" / "can" / f"{app}.dbc"))
    sensors = [m for m in db.messages if m.senders == ["PLANT"] and m.name != "TICK"]
    assert sensors
    assert [m.name for m in sensors if "SAMPLE_TICK" not in [s.name for s in m.signals]] == []
