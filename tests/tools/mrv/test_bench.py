"""Integration: the seed 003 mrv app flown by ``hil run`` as two processes over localbus, the
short level-flight scenarios (``mrv_roll90``, ``mrv_sideslip``, ``mrv_imu_loss``): the issue's
summary keys, the truth-log columns and plots, every scenario's criteria (from the design
notes' table, calibrated on the first runs: see the TOML comments), and the FAILSAFE episode
of the IMU silence with its recovery. The runs start once per module, two at a time."""

from __future__ import annotations

import concurrent.futures

import pytest

from tests.tools.test_run_bench import hil_subprocess, summary

SCENARIOS = ("mrv_roll90", "mrv_sideslip", "mrv_imu_loss")
SUMMARY_KEYS = ("completed", "diverged", "h_min_ft", "t_level_s", "alt_err_max_ft", "alt_err_final_ft",
                "qbar_max_psf", "alpha_max_deg", "alpha_track_rms_deg", "alpha_track_max_deg",
                "beta_track_rms_deg", "phi_track_max_deg", "roll_steps", "beta_steps",
                "elevon_max_abs_deg", "elevon_sat_fraction", "elevon_sat_longest_s", "inv_det_min",
                "table_clamp_count", "ticks", "frames_lost", "integrity_errors", "deadline_misses",
                "criteria_passed")
COLUMNS = ("t_s", "h_ft", "v_fps", "qbar_psf", "alpha_deg", "beta_deg", "phi_deg", "d_r_deg",
           "d_b_deg", "fsw_mode", "fsw_sat")
PLOTS = ("trajectory.png", "attitude.png", "elevons_wn.png")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("mrv")
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=2)

    def one(name):
        out = base / name
        return hil_subprocess(["run", name, "--out", str(out), "--mavlink", "none"], timeout=300), out

    futures = {name: pool.submit(one, name) for name in SCENARIOS}
    yield {name: f.result() for name, f in futures.items()}
    pool.shutdown()


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_passes_its_criteria(runs, name):
    proc, out = runs[name]
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    s = summary(out)
    assert s["criteria_passed"] and s["completed"] and not s["diverged"]
    for key in SUMMARY_KEYS:
        assert key in s, key
    assert s["integrity_errors"] == 0
    # the IMU silence of mrv_imu_loss shows as 20 frames missing = 4 modulo the 4-bit alive counter
    assert s["frames_lost"] == (4 if name == "mrv_imu_loss" else 0)
    header = (out / "timeseries.csv").read_text().split("\n", 1)[0].split(",")
    for col in COLUMNS:
        assert col in header
    for png in PLOTS:
        assert (out / png).stat().st_size > 10_000


def test_roll_steps_follow_the_model(runs):
    s = summary(runs["mrv_roll90"][1])
    # section 7: roll to 90 deg then -45 deg; notes: t90 within 0.8-1.3 x the model's 3.89/wn
    assert [st["to_deg"] for st in s["roll_steps"]] == [90.0, -45.0, 0.0]
    for st in s["roll_steps"]:
        assert 0.8 <= st["t90_s"] / st["t90_model_s"] <= 1.3 and st["overshoot_deg"] <= 3.0


def test_imu_silence_goes_failsafe_and_recovers(runs):
    proc, out = runs["mrv_imu_loss"]
    s = summary(out)
    events = [e["text"] for e in s["fsw_events"]]
    assert any(t.startswith("FAILSAFE") for t in events) and events[-1].startswith("GUIDE")
    assert s["faults_injected"]["silenced"] > 0
    # FAILSAFE while the 0.1 s silence lasts (less the 12 ms deadline), logged every 10 ms
    assert 5 <= s["fsw_failsafe_samples"] <= 12 and s["final_mode"] == 2
