"""Integration: the seed 002 spin app flown by ``hil run`` as two processes over localbus.

The scenario contract (summary keys, timeseries columns, plots), the 2 Hz case of Figs 15-21
for three topologies against the DC responses of the design notes (002-design-notes.md
section 3), 2B = 2R on the bench, the unstable 3R at 20 Hz diverging at the LTI growth rate,
FAILSAFE on IMU silence, and the single-process run giving the same bytes. The runs start once
per module, two at a time in background threads; the assertions wait for them.
"""

from __future__ import annotations

import concurrent.futures
import json
import math

import numpy as np
import pytest

from fsw.apps.spin import coefficients as C
from fsw.apps.spin.laws import GAIN_NAMES
from tests.tools.test_run_bench import hil_subprocess, summary

SUMMARY_KEYS = ("completed", "criteria_passed", "topology", "roll_hz", "final_inplane_frac",
                "final_outofplane_frac", "max_outofplane_frac", "overshoot_frac", "rise_time_s",
                "ripple_pp_frac", "ripple_freq_hz", "max_fin_deg", "diverged", "growth_rate_per_s",
                "lti_max_real_per_s", "lti_dc_inplane", "lti_dc_outofplane", "ticks", "frames_lost",
                "integrity_errors")
COLUMNS = ("t_s", "phi_deg", "ay_body_g", "az_body_g", "ay_stab_g", "az_stab_g", "q_rad_s", "r_rad_s",
           "dp_deg", "dy_deg", "dp_cmd_deg", "dy_cmd_deg", "fsw_mode", "fsw_topology")
PLOTS = ("accel_inertial.png", "accel_time.png", "accel_end_zoom.png", "fins.png")
FIN_LSB_DEG = math.degrees(2.0 ** -13)  # FIN_CMD.DP/DY count

#: name -> (scenario, --set overrides, extra args)
RUNS = {
    "nonrolling_3R": ("spin_nonrolling", ["control.topology=3R"], []),
    "2hz_2B": ("spin_2hz", ["control.topology=2B"], []),
    "2hz_2R": ("spin_2hz", ["control.topology=2R"], []),
    "2hz_3B": ("spin_2hz", ["control.topology=3B"], []),
    "2hz_2R_virtual": ("spin_2hz", ["control.topology=2R"], ["--can", "virtual"]),
    "20hz_3R_linear": ("spin_20hz", ["control.topology=3R", "vehicle.aero=linear"], ["--duration", "3"]),
    "20hz_ixx_3R": ("spin_20hz_ixx", ["control.topology=3R"], ["--duration", "1.5"]),
    "imu_silence": ("spin_2hz", ["control.topology=3R", "fault.sensor_frame=IMU_ACC",
                                 "fault.silence_from_s=1.0", "fault.silence_for_s=0.2"], []),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("spin")
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=2)

    def one(name, scenario, sets, extra):
        out = base / name
        args = ["run", scenario, "--out", str(out), "--mavlink", "none", *extra]
        for s in sets:
            args += ["--set", s]
        return hil_subprocess(args, timeout=300), out

    futures = {name: pool.submit(one, name, *job) for name, job in RUNS.items()}
    yield futures
    pool.shutdown(wait=True, cancel_futures=True)


def result(runs, name):
    proc, out = runs[name].result(timeout=600)
    assert (out / "summary.json").exists(), proc.stdout + proc.stderr
    return proc, out, summary(out)


def series(out):
    return np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)


def test_contract(runs):
    proc, out, s = result(runs, "nonrolling_3R")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for key in SUMMARY_KEYS:
        assert key in s, key
    assert "two processes" in s["transport"]
    header = (out / "timeseries.csv").read_text().split("\n", 1)[0].split(",")
    for col in COLUMNS:
        assert col in header, col
    for png in PLOTS:
        assert (out / png).stat().st_size > 1000, png
    assert s["criteria_passed"] and s["frames_lost"] == 0 and s["integrity_errors"] == 0
    # Figs 3-6 [N]: three-loop overshoot 8.9 %, t90 0.278 s, fin peak 4.0 deg, no out-of-plane
    assert s["overshoot_frac"] == pytest.approx(0.089, abs=0.005)
    assert s["rise_time_s"] == pytest.approx(0.278, abs=0.005)
    assert s["max_fin_deg"] == pytest.approx(4.0, abs=0.2)
    assert s["max_outofplane_frac"] == 0.0
    # the fsw process reports the tables it flies (the summary's LTI prediction reads them:
    # tools/spin/flown.py); here the checked-in ones
    reported = json.loads((out / "fsw_stats.json").read_text())["app"]["gains"]
    assert reported == {n: list(getattr(C, n)) for n in GAIN_NAMES}


#: notes section 3, DC response at 1 kHz, Ixx 0, 2 Hz roll: (in-plane, out-of-plane)
NOTES_2HZ = {"2hz_2B": (0.9997, 0.0212), "2hz_2R": (0.9997, 0.0212), "2hz_3B": (0.7346, 0.4681)}
#: bench vs LTI DC: the atan aerodynamics at 0.5 G (alpha 0.048 rad: atan departs by alpha^2/3 =
#: 7.5e-4 relative) and the accelerometer's 2**-11 G count (1e-3 of the command, averaged over
#: the final window); the notes' numbers are rounded to 1e-4
DC_TOL = 2e-3


@pytest.mark.parametrize("name", list(NOTES_2HZ))
def test_2hz_settles_to_the_lti_dc(runs, name):
    proc, out, s = result(runs, name)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    inpl, outpl = NOTES_2HZ[name]
    assert s["lti_dc_inplane"] == pytest.approx(inpl, abs=1e-4)      # the summary's LTI vs the notes
    assert s["lti_dc_outofplane"] == pytest.approx(outpl, abs=1e-4)
    assert s["final_inplane_frac"] == pytest.approx(inpl, abs=DC_TOL)
    assert s["final_outofplane_frac"] == pytest.approx(outpl, abs=DC_TOL)
    assert not s["diverged"]


def test_2b_and_2r_agree_on_the_bench(runs):
    # issue 13: 2B and 2R are the same autopilot; closed loop over the bus, fixed point, atan
    # plant, their fin commands agree within 2 counts of FIN_CMD at every tick
    a, b = series(result(runs, "2hz_2B")[1]), series(result(runs, "2hz_2R")[1])
    for col in ("dp_cmd_deg", "dy_cmd_deg"):
        assert np.abs(a[col] - b[col]).max() <= 2 * FIN_LSB_DEG + 1e-6
    assert np.abs(a[col]).max() > 1.0  # the fins did move
    assert set(np.unique(a["fsw_topology"])) == {0} and set(np.unique(b["fsw_topology"])) == {1}


def test_unstable_3r_diverges_at_the_lti_growth_rate(runs):
    proc, out, s = result(runs, "20hz_3R_linear")
    # notes section 3: 3R at 20 Hz (Ixx 0) diverges at +1.65 /s; issue 13: the bench within 10 %
    assert s["lti_max_real_per_s"] == pytest.approx(1.65, abs=0.01)
    assert s["diverged"]
    assert s["growth_rate_per_s"] == pytest.approx(s["lti_max_real_per_s"], rel=0.10)
    assert s["lti_dc_inplane"] is None
    assert s["criteria_passed"], s["criteria"]


def test_3b_is_judged_by_the_3b_windows(runs):
    # issue 13: criteria per topology ([criteria.topology.3B] of spin_2hz): the run's criteria
    # hold 3B's final-fraction windows, around the notes' 3B DC (0.7346, 0.4681), away from the
    # two-loop's (0.9997, 0.0212) that a flat table for the default topology would ask
    proc, out, s = result(runs, "2hz_3B")
    for key, (mine, other) in {"final_inplane_frac": (0.7346, 0.9997),
                               "final_outofplane_frac": (0.4681, 0.0212)}.items():
        lo, hi = s["criteria"][key]["required"]
        assert lo <= mine <= hi and not lo <= other <= hi, (key, lo, hi)
        assert s["criteria"][key]["ok"]
    assert s["criteria_passed"] and proc.returncode == 0


def test_3r_growth_at_20hz_ixx5_agrees_with_the_lti(runs):
    # issue 13 item 3: 3R, Ixx 5, 20 Hz (atan aero): LTI at 1 kHz +4.233 /s; the bench's fit
    # within the 10 % (the single log slope read 3.63 /s, 14 % low), judged by the
    # scenario's 3R table (diverged, growth window, agreement with the LTI)
    proc, out, s = result(runs, "20hz_ixx_3R")
    assert s["lti_max_real_per_s"] == pytest.approx(4.233, abs=0.001)
    assert s["diverged"] and s["growth_rate_per_s"] == pytest.approx(4.233, rel=0.10)
    assert s["agrees_with_lti"]
    assert {"diverged", "growth_rate_per_s", "agrees_with_lti"} <= set(s["criteria"])
    assert s["criteria_passed"], s["criteria"]


def test_failsafe_on_imu_silence(runs):
    proc, out, s = result(runs, "imu_silence")
    ts = series(out)
    t = ts["t_s"]
    silent = (t >= 1.0 + 0.004) & (t < 1.2)        # the 3-tick deadline, then FAILSAFE
    assert np.all(ts["fsw_mode"][silent] == 2)
    assert np.all(ts["dp_cmd_deg"][silent] == 0.0) and np.all(ts["dy_cmd_deg"][silent] == 0.0)
    assert np.all(ts["fsw_mode"][(t > 0.01) & (t < 1.0)] == 1)
    assert np.all(ts["fsw_mode"][t >= 1.202] == 1)   # resumes on the next good sample
    assert 190 <= s["fsw_failsafe_ticks"] <= 200
    assert any(e["text"].startswith("FAILSAFE: IMU accelerations") for e in s["fsw_events"])
    assert s["faults_injected"]["silenced"] == 200
    assert not s["criteria_passed"]  # the scenario's fsw_failsafe_ticks = [0, 0] says so


def test_in_process_run_is_bit_exact(runs):
    two, one = result(runs, "2hz_2R")[1], result(runs, "2hz_2R_virtual")[1]
    assert (two / "timeseries.csv").read_bytes() == (one / "timeseries.csv").read_bytes()
    s2, s1 = summary(two), summary(one)
    for key in SUMMARY_KEYS:
        if key not in ("ticks",):
            assert s2[key] == s1[key], key
    assert "single process" in s1["transport"]
