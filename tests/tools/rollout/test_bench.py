"""Integration: the seed 001 roll-out app flown by ``hil run`` as two processes over localbus.

The issue's scenario contract (summary keys, timeseries columns, plots), the chapter-5 test
campaign (normal operation, gusts, each axis failed, wet runway, puddle) against the
MIL-HDBK-1797 corridors, and the safe states on sensor loss (never a locked wheel). All runs
start once per module, two at a time in background threads; the assertions wait for them.
"""

from __future__ import annotations

import concurrent.futures
import io
import json
from pathlib import Path

import numpy as np
import pytest

from tests.tools.test_run_bench import hil_subprocess, summary
from tools import scenario as scenarios
from tools.inprocess import InProcessRun

DESIRED_M = 10 * 0.3048  # MIL-HDBK-1797 desired nose-wheel corridor (chapter 5)

SUMMARY_KEYS = ("completed", "criteria_passed", "max_nose_wheel_deviation_m", "max_cg_deviation_m",
                "final_heading_deg", "stop_distance_m", "stop_time_s", "max_slip_ratio",
                "wheel_lock_events", "max_brake_pressure_bar", "ticks", "frames_lost",
                "integrity_errors", "deadline_misses", "tick_gaps", "wall_time_s", "sim_time_s")
COLUMNS = ("t_s", "x_m", "y_m", "psi_deg", "v_mps", "p_brake_left_bar", "p_brake_right_bar",
           "delta_r_deg", "delta_s_deg")
PLOTS = ("trajectory.png", "heading_commands.png", "brakes.png", "speeds_slip.png", "loads_attitude.png")

SCENARIOS = ("rollout_normal", "rollout_gust", "rollout_no_steering", "rollout_no_rudder",
             "rollout_no_diff_brakes", "rollout_wet", "rollout_puddle")
#: sensor-loss runs: name -> --set overrides (frame silent from 5.0 s for 0.5 s, mid-braking)
SENSOR_LOSS = {
    "wheels_lost": ["fault.sensor_frame=WHEEL_SPEED", "fault.silence_from_s=5", "fault.silence_for_s=0.5"],
    "pressure_lost": ["fault.sensor_frame=BRAKE_PRESS", "fault.silence_from_s=5", "fault.silence_for_s=0.5"],
    "ins_lost": ["fault.sensor_frame=INS_NAV", "fault.silence_from_s=5", "fault.silence_for_s=0.5"],
}
#: the nose-wheel speed sensor reads 0 from 5 s (frames still valid), on the wet runway
NOSE_ZERO = ("rollout_wet", ["fault.nose_speed_zero_s=5"])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("rollout")
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=2)

    def one(name, scenario, sets):
        out = base / name
        args = ["run", scenario, "--out", str(out), "--mavlink", "none"]
        for s in sets:
            args += ["--set", s]
        return hil_subprocess(args, timeout=300), out

    jobs = {name: (name, []) for name in SCENARIOS}
    jobs.update({name: ("rollout_normal", sets) for name, sets in SENSOR_LOSS.items()})
    jobs["nose_zero"] = NOSE_ZERO
    futures = {name: pool.submit(one, name, sc, sets) for name, (sc, sets) in jobs.items()}
    yield futures
    pool.shutdown(wait=True, cancel_futures=True)


def result(runs, name):
    proc, out = runs[name].result(timeout=600)
    assert (out / "summary.json").exists(), proc.stdout + proc.stderr
    return proc, out, summary(out)


def series(out: Path) -> np.ndarray:
    return np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)


# -- the contract ----------------------------------------------------------------------------

def test_normal_run_contract(runs):
    proc, out, s = result(runs, "rollout_normal")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for key in SUMMARY_KEYS:
        assert key in s, key
    assert s["transport"].endswith("(two processes)")
    assert s["frames_lost"] == 0 and s["integrity_errors"] == 0 and s["tick_gaps"] == 0
    names = series(out).dtype.names
    for col in COLUMNS:
        assert col in names, col
    for png in PLOTS + ("gust.png",):
        assert (out / png).stat().st_size > 10_000, png
    groups = s["fsw_rate_groups"]
    assert groups["control"]["divisor"] == 1 and groups["guidance"]["divisor"] == 10  # Table 4.1
    assert groups["control"]["runs"] == s["ticks"]


def test_normal_operation_against_chapter_5(runs):
    """5.3.1: three axes, CS-23 gust of 50 ft/s at 3 s, dry runway, touchdown at 50 m/s.

    The thesis reports about 0.6 m lateral excursion over about 400 m and a final heading of
    -0.05 deg. Our plant and its calibration differ (README: brake gain, roll pair), so we ask
    for the same kind of result rather than the same digits: inside the 10 ft corridor, an
    excursion the gust visibly causes and no more than twice the thesis', a stop between 300
    and 450 m, a final heading within 0.25 deg of the centre line, and no wheel lock."""
    proc, out, s = result(runs, "rollout_normal")
    assert s["criteria_passed"], proc.stdout
    assert [e["text"] for e in s["fsw_events"]] == ["ACTIVE: all inputs and axes"]  # no false alarm
    assert s["max_nose_wheel_deviation_m"] < DESIRED_M
    assert 0.05 < s["max_cg_deviation_m"] < 2 * 0.6
    assert 300.0 < s["stop_distance_m"] < 450.0   # measured 324.8 m (README)
    assert abs(s["final_heading_deg"]) < 0.25
    assert s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    # antiskid (slip target 0.1, chapter 5): the slip stays near its target, never towards lock;
    # on the speed reference of the INS (fsw.apps.rollout.wheel_reference) the TRUE slip is held, a
    # little below 0.1 (the loaded-radius constant and the 100 Hz INS: README)
    assert s["max_slip_ratio"] < 0.3
    ts = series(out)
    mid = (ts["t_s"] > 3.0) & (ts["v_mps"] > 5.0) & (ts["torque_left_nm"] < 3990.0)
    assert 0.06 < np.median(ts["slip_left"][mid]) < 0.11
    # command quality: the rudder command's content above 5 Hz (sensor quantization through the
    # improper heading controllers, whose high-frequency gain is K times the 200 Hz roll-off).
    # Raw 100 Hz INS heading and command: several deg rms; with the heading estimate, the
    # command ramp and its 50 ms lag (fsw.apps.rollout.heading_estimate): rudder 0.73, steering 0.17
    # deg rms (at a 20 Hz roll-off 0.30 / 0.07, at 2 deg less steering margin: README)
    from scipy.signal import butter, sosfiltfilt
    hp = butter(2, 5.0, "high", fs=1000.0, output="sos")
    after = ts["t_s"] > 3.0
    assert np.std(sosfiltfilt(hp, ts["delta_r_cmd_deg"][after])) < 1.0
    assert np.std(sosfiltfilt(hp, ts["delta_s_cmd_deg"][after])) < 0.25
    assert np.std(sosfiltfilt(hp, ts["delta_r_deg"][after])) < 0.2   # the surface itself
    # the pressure loop works at the 210 bar supply (Table 4.3 read as 210, README)
    assert 100.0 < s["max_brake_pressure_bar"] <= 210.0


@pytest.mark.parametrize("name", SCENARIOS[1:])
def test_campaign_case(runs, name):
    """Each chapter-5 case meets its scenario criteria (README: every case inside the desired
    10 ft corridor, the failures and the low-friction runways included), stopped, no wheel
    lock by either count, CG excursion, heading and stop distance in the scenario's ranges."""
    proc, out, s = result(runs, name)
    assert s["completed"], proc.stdout + proc.stderr
    assert s["criteria_passed"], proc.stdout
    assert s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    assert s["max_nose_wheel_deviation_m"] < DESIRED_M and s["within_desired"]
    for key in ("within_desired", "plant_wheel_lock_events", "max_cg_deviation_m", "final_heading_deg",
                "stop_distance_m"):
        assert s["criteria"][key]["ok"], key


def test_failed_axes_are_off(runs):
    """Fail-operative: the failed or disabled axis does nothing, the other two carry on."""
    _, out, s = result(runs, "rollout_no_steering")
    ts = series(out)
    lost = s["steer_axis_lost_at_s"]
    # detected by the steering monitor itself (its latched failure event), 3.93 s after the
    # 1 s castoring failure once the gust makes the heading loop ask for more than 1 deg
    # (README: 4.93 s; 4.55 s before the axis share), and the axis leaves STEER_CMD at that tick
    assert s["steer_failure_detected_at_s"] == pytest.approx(4.927, abs=0.1)
    assert lost == pytest.approx(s["steer_failure_detected_at_s"], abs=2e-3)
    assert any("steering axis FAILED" in e["text"] for e in s["fsw_events"])
    after = (ts["t_s"] > lost) & (ts["t_s"] < lost + 3.0)
    assert np.all(ts["delta_s_cmd_deg"][after] == 0.0)           # steering command dropped
    assert np.abs(ts["delta_r_cmd_deg"][after]).max() > 0.5       # rudder carries on
    assert np.abs(ts["p_brake_left_bar"] - ts["p_brake_right_bar"])[after].max() > 5.0  # and the brakes
    _, out, s = result(runs, "rollout_no_rudder")
    assert np.all(series(out)["delta_r_deg"] == 0.0) and s["max_delta_s_deg"] > 0.1
    _, out, s = result(runs, "rollout_no_diff_brakes")
    ts = series(out)
    braking = ts["t_s"] > 2.5
    assert np.array_equal(ts["p_brake_left_bar"][braking], ts["p_brake_right_bar"][braking])
    assert s["max_delta_r_deg"] > 0.5


def test_wet_runway_stops_longer(runs):
    """Lower friction (0.4 against 0.8) stops later: the antiskid holds the slip, not the torque."""
    _, _, dry = result(runs, "rollout_normal")
    _, _, wet = result(runs, "rollout_wet")
    assert wet["stop_distance_m"] > dry["stop_distance_m"] + 50.0
    assert wet["max_brake_torque_nm"] < dry["max_brake_torque_nm"]


def test_puddle_asymmetric_friction(runs):
    """The puddle (mu 0.1) under the left main wheel: the antiskid works select-low (both wheels'
    base demand is the lower of the two, so the friction split makes no yaw moment of its own;
    fsw.apps.rollout.antiskid), so both brakes ease off while the left wheel is in the water, the left
    wheel never locks, and the heading loop keeps the nose wheel in the 10 ft corridor."""
    _, out, s = result(runs, "rollout_puddle")
    ts = series(out)
    inside = ts["mu_left"] < 0.2
    assert inside.sum() > 100
    first = int(np.flatnonzero(inside)[0])
    before = slice(max(0, first - 1000), first)  # the second before the wheel reaches the water
    for side in ("left", "right"):
        p = ts[f"p_brake_{side}_bar"]
        assert np.mean(p[inside]) < 0.6 * np.mean(p[before]), side
    assert ts["slip_left"][inside].max() < 0.5
    assert s["wheel_lock_events"] == 0 and s["within_desired"]


# -- safe states on sensor loss ----------------------------------------------------------------

def test_wheel_speed_loss_releases_brakes(runs):
    """Wheel speeds lost 5.0-5.5 s: antiskid blind, SAFE, both spools to return, no lock;
    braking resumes when the frames come back."""
    _, out, s = result(runs, "wheels_lost")
    ts = series(out)
    assert s["fsw_safe_ticks"] > 400 and s["wheel_lock_events"] == 0
    assert s["faults_injected"]["silenced"] == 500
    late = (ts["t_s"] > 5.2) & (ts["t_s"] < 5.5)
    assert ts["p_brake_left_bar"][late].max() < 20.0 and ts["p_brake_right_bar"][late].max() < 20.0
    assert s["stopped"] and any("SAFE" in e["text"] for e in s["fsw_events"])
    back = (ts["t_s"] > 6.0) & (ts["t_s"] < 6.5)
    assert ts["p_brake_left_bar"][back].min() > 50.0  # braking resumed with the frames


def test_pressure_loss_releases_brakes(runs):
    _, out, s = result(runs, "pressure_lost")
    ts = series(out)
    late = (ts["t_s"] > 5.2) & (ts["t_s"] < 5.5)
    assert s["fsw_safe_ticks"] > 400 and s["wheel_lock_events"] == 0
    assert ts["p_brake_left_bar"][late].max() < 20.0
    assert s["stopped"]


def test_ins_loss_centres_surfaces_and_keeps_braking(runs):
    """INS lost: heading and ground path blind, steering and rudder commands to neutral,
    differential braking off, symmetric antiskid braking continues (DEGRADED)."""
    _, out, s = result(runs, "ins_lost")
    ts = series(out)
    late = (ts["t_s"] > 5.1) & (ts["t_s"] < 5.5)
    assert s["fsw_degraded_ticks"] > 300 and s["fsw_safe_ticks"] == 0
    assert np.all(ts["delta_s_cmd_deg"][late] == 0.0) and np.all(ts["delta_r_cmd_deg"][late] == 0.0)
    assert np.allclose(ts["xv_left_cmd_um"][late], ts["xv_right_cmd_um"][late], atol=5.0)
    assert ts["p_brake_left_bar"][late].min() > 50.0  # still braking
    assert s["within_desired"] and s["stopped"]


def test_nose_wheel_sensor_failing_to_zero_is_caught(runs):
    """The nose-wheel speed reads 0 from 5 s with valid frames (wet runway): the speed reference
    disagrees with the INS ground speed, the nose wheel is declared failed (DEGRADED), the
    antiskid goes on with the INS reference, and no wheel locks (before the speed reference it
    locked both main wheels)."""
    _, out, s = result(runs, "nose_zero")
    assert any("nose-wheel speed FAILED" in e["text"] for e in s["fsw_events"])
    fail_tick = next(e["tick"] for e in s["fsw_events"] if "nose-wheel speed FAILED" in e["text"])
    assert 5000 < fail_tick < 5200
    assert s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0 and s["stopped"]
    assert s["fsw_degraded_ticks"] > 1000


def test_brakes_released_until_brake_on(runs):
    """Before brake-on (2 s) the spools stay at return: no pressure pulse while the wheels
    spin up at touchdown (a held zero-torque pressure overshot to 86 bar for 40 ms)."""
    _, out, _ = result(runs, "rollout_normal")
    ts = series(out)
    before = ts["t_s"] < 2.0
    assert ts["p_brake_left_bar"][before].max() < 6.0 and ts["torque_left_nm"][before].max() == 0.0


# -- determinism: the bus adds nothing ------------------------------------------------------------

def test_in_process_loop_is_bit_exact_with_the_two_process_run(runs):
    """tools.inprocess couples the same app and plant through the same codecs without a bus;
    its truth log must equal the two-process lockstep run's, byte for byte (lockstep is
    deterministic, and nothing on the wire changes a value)."""
    _, out, _ = result(runs, "rollout_normal")
    buf = io.StringIO()
    InProcessRun(scenarios.load("rollout_normal"), buf).run()
    assert buf.getvalue() == (out / "timeseries.csv").read_text()


def test_settings_recorded(runs):
    _, out, s = result(runs, "rollout_normal")
    cfg = json.loads((out / "plant_config.json").read_text())
    assert cfg["gust.ude_mps"] == pytest.approx(15.24) and s["settings"]["control.slip_target"] == 0.1


def test_contradictory_puddle_is_a_usage_error():
    proc = hil_subprocess(["run", "rollout_puddle", "--set", "runway.puddle_x1_m=10", "--can", "virtual",
                           "--mavlink", "none"])
    assert proc.returncode == 2
    assert "runway.puddle_x1_m=10 must be beyond runway.puddle_x0_m=150" in proc.stderr
    assert "Traceback" not in proc.stderr
