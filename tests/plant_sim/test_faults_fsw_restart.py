"""An fsw killed mid-run and restarted (``fault.fsw_restart_s``) rejoins the lockstep run.

Over two processes (``hil run``: the plant asks its supervisor, which SIGKILLs the fsw and starts
a new one) and in process (:class:`tools.inprocess.InProcessRun`, a campaign's row) the same
run, bit for bit; the new fsw comes up in its start-up mode (seed 000: INIT, thrusters off) and
its health monitor decides from there (fsw/apps/rv_roll/app.py: from INIT, a roll rate not yet
seen once the HLTH_RATE_TMO = 5 ms deadline has passed is FAILSAFE; a fresh one is ACTIVE). And
the plant node's rule for an unplanned rejoin: a READY after an ACK of the fsw that joined
last is a new fsw (TICK(k) sent again), a READY still in flight from the fsw just joined is not.
"""

from __future__ import annotations

import json

import can
import pytest

from fsw import main as fsw_main
from fsw.node import FswNode
from plant_sim import main as plant_main
from plant_sim.node import PlantNode
from tools import apps, scenario
from tools.inprocess import InProcessRun

from tests.tools.test_run_bench import hil_subprocess, read_csv, summary

# restart before tick 300, 20 ticks without an fsw, the new one's first tick is 320; the roll
# rate silent over [250, 450): the old fsw went FAILSAFE at 255, the new one starts without it
RESTART = {"run.duration_s": "0.5", "fault.fsw_restart_s": "0.3", "fault.fsw_down_s": "0.02",
           "fault.silence_from_s": "0.25", "fault.silence_for_s": "0.2"}


@pytest.fixture(scope="module")
def bus_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("fsw_restart") / "run"
    sets = [a for k, v in RESTART.items() for a in ("--set", f"{k}={v}")]
    proc = hil_subprocess(["run", "rv_roll_const_q", "--out", str(out), "--mavlink", "none", "--no-plots", *sets],
                          timeout=180)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


def test_a_restarted_fsw_rejoins_over_two_processes_in_its_start_up_mode_and_failsafes(bus_run):
    s = summary(bus_run)
    assert "two processes" in s["transport"] and s["faults_injected"]["fsw_restarts"] == 1
    fsw = json.loads((bus_run / "fsw_stats.json").read_text())
    # the new process ran ticks 320..499 only, INIT -> FAILSAFE at its first tick (no roll rate
    # seen, the deadline long past), ACTIVE at the first fresh sample after the silence (450)
    assert fsw["ticks"] == 180 and fsw["tick_gaps"] == 0
    assert [(e["tick"], e["text"].split(":")[0]) for e in fsw["app"]["events"]] == [(320, "FAILSAFE"), (450, "ACTIVE")]
    head, rows = read_csv(bus_run)
    mode, u_cmd = head.index("mode"), head.index("u_cmd")
    modes = [int(r[mode]) for r in rows]
    assert len(rows) == 500 and modes[254] == 1 and set(modes[255:450]) == {2} and set(modes[450:]) == {1}
    assert {int(r[u_cmd]) for r in rows[255:450]} == {0}  # thrusters off throughout, restart included
    # a new stream: the plant resynchronised its alive counters, nothing counted lost
    assert s["criteria"]["wire_clean"]["ok"] and s["frames_lost"] == 0


def test_the_restart_in_process_is_the_two_process_run_bit_for_bit(bus_run):
    s = summary(bus_run)
    run = InProcessRun(scenario.load("rv_roll_const_q", RESTART))
    assert run.run() == 500
    assert (run.digest_fsw.hexdigest, run.digest_plant.hexdigest) == (s["digest_fsw"], s["digest_plant"])
    assert dict(run.faults.injected) == s["faults_injected"] and run.fsw_rejoins == 1
    assert [(k, t.split(":")[0]) for k, t in run.app.events] == [(320, "FAILSAFE"), (450, "ACTIVE")]


def test_without_the_silence_the_new_fsw_goes_from_init_to_active_on_its_first_fresh_sample():
    run = InProcessRun(scenario.load("rv_roll_const_q", {"run.duration_s": "0.4", "fault.fsw_restart_s": "0.2"}))
    run.run()
    assert run.app.mode_changes == 1 and [(k, t.split(":")[0]) for k, t in run.app.events] == [(200, "ACTIVE")]


@pytest.mark.parametrize("extra", [["--can", "virtual"], ["--mode", "realtime"]])
def test_a_restart_is_refused_in_one_process_or_in_realtime(tmp_path, extra):
    proc = hil_subprocess(["run", "rv_roll_const_q", "--out", str(tmp_path / "r"), "--mavlink", "none",
                           "--set", "fault.fsw_restart_s=0.1", *extra], timeout=60)
    assert proc.returncode == 2 and "fault.fsw_restart_s" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "r").exists()


def _drain(bus, handle):
    while (msg := bus.recv(0.0)) is not None:
        handle(msg)


def _fsw(channel):
    module = apps.get("rv_roll").fsw
    app, codec = fsw_main.build("rv_roll", module.new_param_table(), None)
    return FswNode(app, codec, can.Bus(interface="virtual", channel=channel))


def test_plant_takes_a_mid_run_ready_as_a_rejoin_and_sends_the_tick_again():
    sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.1"})
    model, codec = plant_main.build("rv_roll", sc.plant, None)
    pbus = can.Bus(interface="virtual", channel="rejoin-test")
    plant = PlantNode(model, codec, pbus, plant_main.BASE_PERIOD_S)
    old = _fsw("rejoin-test")
    old.announce()
    _drain(pbus, plant.handle)
    old.announce()  # a second announcement before the first tick: not a rejoin
    _drain(pbus, plant.handle)
    for k in range(10):
        plant.begin_tick(k)
        _drain(old.bus, old.handle)
        _drain(pbus, plant.handle)
        assert plant.acked == k
        plant.finish_tick(k)
    assert plant.fsw_rejoins == 0
    plant.begin_tick(10)
    plant._waiting = True  # as run_lockstep, waiting for ACK(10); the old fsw died before reading it
    old.bus.shutdown()
    new = _fsw("rejoin-test")
    new.announce()
    _drain(pbus, plant.handle)  # a READY after ACKs of the old fsw: a new one, TICK(10) again
    assert plant.fsw_rejoins == 1 and plant.acked == 9
    new.announce()  # its next announcement, still in flight: not another rejoin
    _drain(pbus, plant.handle)
    assert plant.fsw_rejoins == 1
    _drain(new.bus, new.handle)  # TICK(10) only (the sensor frames went before it listened)
    _drain(pbus, plant.handle)
    assert plant.acked == 10 and new.ticks == 1 and new.last_tick == 10
    assert [t.split(":")[0] for _, t in new.app.events] == ["FAILSAFE"]  # from INIT, no roll rate
    # the new fsw's counters start anew: resynchronised once its READY was seen. That READY
    # itself was decoded against the old fsw's counter (12 FSW_ACKs: alive 12; the new one's
    # first: 1, a step of 5): 4 counted lost, the plant cannot know before decoding it
    assert codec.counters("VALVE_CMD").lost == 0 and codec.counters("FSW_ACK").lost == 4
    new.bus.shutdown()
    pbus.shutdown()
