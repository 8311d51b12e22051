"""The fsw restart over two processes for rollout, spin and mrv (seed 000's is
``test_faults_fsw_restart.py``): ``hil run`` kills the fsw before tick 203 and starts a new one,
which joins at tick 223 (``fault.fsw_down_s`` = 20 ms), off the 10 ms grid of the roll-out's and
mrv's INS frames on purpose.

The documented rule each new fsw must follow: it comes up in its start-up mode (INIT; mrv COAST,
its phase latches cleared) and enters its active mode (rollout and spin ACTIVE, mrv GUIDE: its
altitude latches pass COAST -> INNER -> GUIDE on the first fresh INS altitude below 125 kft) at
the first tick by which every sensor frame of the app has arrived again: rollout ACTIVE needs
every input fresh (fsw/apps/rollout/app.py), spin its IMU and roll angle, mrv GUIDE its IMU, INS
and air data (fsw/apps/mrv/modes.py). That tick is derived here from the frames' DBC cycle
times, not from the fsw. Each run also keeps the criteria a 0.5 s run can judge, a clean wire
(nothing counted lost: the plant resynchronised its receive counters) and the restart's own
summary keys, and is the in-process run bit for bit (a campaign's row).
"""

from __future__ import annotations

import json
import math

import pytest

from plant_sim import main as plant_main
from tools import apps, scenario
from tools.inprocess import InProcessRun

from tests.tools.test_run_bench import hil_subprocess, read_csv, summary

RESTART_TICK, DOWN_TICKS = 203, 20
SETS = {"fault.fsw_restart_s": "0.203", "fault.fsw_down_s": "0.02", "fault.silence_from_s": "-1"}
#: app -> (scenario, duration, active mode, the scenario criteria a run this short can judge:
#: the others need the whole roll-out, spin-up or entry)
CASES = {
    "rollout": ("rollout_normal", "0.6", "ACTIVE",
                ("completed", "within_desired", "wheel_lock_events", "plant_wheel_lock_events",
                 "failures_declared", "fsw_degraded_ticks", "fsw_safe_ticks", "wire_clean")),
    "spin": ("spin_2hz", "0.5", "ACTIVE", ("completed", "fsw_failsafe_ticks", "wire_clean")),
    "mrv": ("mrv_imu_loss", "0.5", "GUIDE",
            ("completed", "final_mode", "alpha_max_deg", "h_min_ft", "inv_refusal_count", "wire_clean")),
}


def _settings(app: str) -> dict:
    return {"run.duration_s": CASES[app][1], **SETS}


def _first_tick_with_every_frame(app: str, rejoin: int) -> int:
    """The first tick >= ``rejoin`` by which every sensor frame of ``app`` has been sent since
    ``rejoin``: frame f goes at the multiples of its DBC cycle time (1 ms ticks)."""
    sc = scenario.load(CASES[app][0], _settings(app))
    model, codec = plant_main.build(app, sc.plant, None)
    frames = {name for k in range(200) for name, _ in model.sensor_frames(k)}
    every = [max(1, round(codec.cycle_time_s(f) / plant_main.BASE_PERIOD_S)) for f in frames]
    return max(math.ceil(rejoin / n) * n for n in every)


@pytest.fixture(scope="module", params=sorted(CASES))
def bus_run(request, tmp_path_factory):
    app = request.param
    out = tmp_path_factory.mktemp(f"restart_{app}") / "run"
    sets = [a for k, v in _settings(app).items() for a in ("--set", f"{k}={v}")]
    proc = hil_subprocess(["run", CASES[app][0], "--out", str(out), "--mavlink", "none", "--no-plots", *sets],
                          timeout=180)
    # exit 1: criteria of the whole run (stop distance, final spin, tracking) fail at 0.5 s
    assert proc.returncode in (0, 1) and (out / "summary.json").exists(), proc.stdout + proc.stderr
    return app, out


def test_the_new_fsw_enters_its_active_mode_once_every_input_has_arrived(bus_run):
    app, out = bus_run
    rejoin = RESTART_TICK + DOWN_TICKS
    fsw = json.loads((out / "fsw_stats.json").read_text())
    first = fsw["app"]["events"][0]
    expected = _first_tick_with_every_frame(app, rejoin)
    assert (first["tick"], first["text"].split(":")[0]) == (expected, CASES[app][2])
    assert len(fsw["app"]["events"]) == 1  # and stays there: nothing stale, nothing lost
    # the new process ran from the rejoin only, without a gap
    s = summary(out)
    assert fsw["ticks"] == s["ticks"] - rejoin and fsw["tick_gaps"] == 0
    if app == "rollout":  # 1 ms truth log: the down ticks hold the old fsw's mode, INIT until all is fresh
        head, rows = read_csv(out)
        col = head.index("fsw_mode") if "fsw_mode" in head else head.index("mode")
        modes = apps.get(app).fsw.MODES
        seen = [modes[int(r[col])] for r in rows[RESTART_TICK - 1:expected + 1]]
        assert seen == ["ACTIVE"] * (rejoin - RESTART_TICK + 1) + ["INIT"] * (expected - rejoin) + ["ACTIVE"]


def test_the_restarted_run_keeps_its_criteria_and_reports_the_restart(bus_run):
    app, out = bus_run
    s = summary(out)
    assert "two processes" in s["transport"]
    assert s["faults_injected"]["fsw_restarts"] == 1 and sum(s["faults_injected"].values()) == 1
    assert s["frames_lost"] == 0 and s["settings"]["fault.fsw_restart_s"] == 0.203
    failed = [k for k in CASES[app][3] if not s["criteria"][k]["ok"]]
    assert failed == []


def test_the_restart_over_two_processes_is_the_in_process_row_bit_for_bit(bus_run):
    app, out = bus_run
    s = summary(out)
    run = InProcessRun(scenario.load(CASES[app][0], _settings(app)))
    run.run()
    assert (run.digest_fsw.hexdigest, run.digest_plant.hexdigest) == (s["digest_fsw"], s["digest_plant"])
    assert run.fsw_rejoins == 1 and dict(run.faults.injected) == s["faults_injected"]
