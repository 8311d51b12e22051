"""Robustness of the roll-out: the plant's brake, tyre and rolling-radius parameters off by +-10 %
(``plant.*_scale`` settings, ``plant_sim/rollout/io.py``) while the flight software keeps its
nominal constants (torque map, zero-torque pressure, loaded rolling radius of its speed
reference). Issue 9: the desired corridor and no wheel lock must hold.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import itertools

import pytest

from plant_sim.rollout import io as rollout_io
from plant_sim.rollout.brake import BrakeParams
from plant_sim.rollout.params import DEFAULT
from plant_sim.settings import resolve
from tests.tools.test_run_bench import hil_subprocess, summary
from tests.tools.rollout.flights import fly
from tools.rollout.summary import DESIRED_M


def test_scale_keys_scale_the_plant_and_only_it():
    values = resolve(rollout_io.SETTINGS, {"plant.brake_friction_scale": "0.9", "plant.brake_ztp_scale": "1.1",
                                           "plant.tyre_stiffness_scale": "1.1", "plant.wheel_radius_scale": "0.9"})
    vehicle, brake = rollout_io.plant_parameters(values)
    assert brake.friction == pytest.approx(0.9 * 0.35)          # Table 4.3 f
    assert brake.p_ztp_pa == pytest.approx(1.1 * 15e5)          # Table 4.3 P_ztp
    assert vehicle.wheel_radius_m == pytest.approx(0.9 * 0.275)  # Table 4.4 R_r
    for name in ("cx_main_n", "cy_main_n_rad", "cx_nose_n", "cy_nose_n_rad"):
        assert getattr(vehicle, name) == pytest.approx(1.1 * getattr(DEFAULT, name)), name
    # nothing else moved
    changed = {f.name for f in dataclasses.fields(vehicle) if getattr(vehicle, f.name) != getattr(DEFAULT, f.name)}
    assert changed == {"wheel_radius_m", "cx_main_n", "cy_main_n_rad", "cx_nose_n", "cy_nose_n_rad"}
    nominal = BrakeParams()
    changed = {f.name for f in dataclasses.fields(brake) if getattr(brake, f.name) != getattr(nominal, f.name)}
    assert changed == {"friction", "p_ztp_pa"}
    # the model flies them: both brakes and the wheels
    class _Codec:
        def scale(self, frame, sig):
            return 1.0

        def cycle_time_s(self, frame):
            return 0.01
    model = rollout_io.RolloutIO(values, 1e-3, _Codec())
    assert model.plant.prm.wheel_radius_m == pytest.approx(0.9 * 0.275)
    assert model.plant.brake_left.p.friction == pytest.approx(0.9 * 0.35)
    assert model.plant.brake_right.p.friction == pytest.approx(0.9 * 0.35)


def test_campaign_scale_keys_compose_and_reach_their_fields():
    # the dispersion campaign's brake and tyre keys (campaigns/rollout_dispersions.toml): cx and
    # cy apart, the servo valve's 60 Hz (params.py, fitted to the G_v G_p of 2.3.3); two factors
    # on one field multiply (tyre_stiffness_scale and tyre_cornering_scale both scale cy)
    values = resolve(rollout_io.SETTINGS, {"plant.tyre_stiffness_scale": "1.1", "plant.tyre_cornering_scale": "0.8",
                                           "plant.tyre_longitudinal_scale": "1.2", "plant.brake_valve_bw_scale": "0.9"})
    vehicle, brake = rollout_io.plant_parameters(values)
    for name in ("cy_main_n_rad", "cy_nose_n_rad"):
        assert getattr(vehicle, name) == pytest.approx(1.1 * 0.8 * getattr(DEFAULT, name)), name
    for name in ("cx_main_n", "cx_nose_n"):
        assert getattr(vehicle, name) == pytest.approx(1.1 * 1.2 * getattr(DEFAULT, name)), name
    assert brake.omega_v_rad_s == pytest.approx(0.9 * 2 * 3.141592653589793 * 60.0)
    nominal = BrakeParams()
    changed = {f.name for f in dataclasses.fields(brake) if getattr(brake, f.name) != getattr(nominal, f.name)}
    assert changed == {"omega_v_rad_s"}


def test_nominal_factors_are_the_nominal_plant():
    vehicle, brake = rollout_io.plant_parameters(resolve(rollout_io.SETTINGS, {}))
    assert vehicle == DEFAULT and brake == BrakeParams()


#: the 2^4 corners of issue 9's +-10 % on the plant's brake (disk friction f, zero-torque pressure
#: P_ztp), tyre (every Dugoff stiffness) and rolling-radius parameters
CORNERS = [{"plant.brake_friction_scale": f, "plant.brake_ztp_scale": z, "plant.tyre_stiffness_scale": t,
            "plant.wheel_radius_scale": r}
           for f, z, t, r in itertools.product((0.9, 1.1), repeat=4)]


@pytest.fixture(scope="module")
def corner_runs():
    # in process (tools.inprocess: bit-exact with two-process runs), two worker processes
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        return list(pool.map(_fly_corner, CORNERS))


def _fly_corner(sets):
    return fly("rollout_normal", **sets)


@pytest.mark.slow
def test_every_corner_stays_in_the_desired_corridor_without_a_lock(corner_runs):
    # Issue 9: every corner must keep the desired corridor, lock no wheel (either count), stop,
    # and declare no failure (nothing is injected: a declared failure is a false alarm).
    # Measured (16 corners): nose wheel 0.23-0.32 m, stop 303-338 m, 0 / 0 locks, 0 failures;
    # 247 s of wall time for all 16 on this shared machine under load (2 workers), about 14 s
    # at the 7x real time bench/bench_rollout.py measures in process on a quiet one.
    for sets, s in zip(CORNERS, corner_runs):
        assert s["max_nose_wheel_deviation_m"] < DESIRED_M, sets
        # and what the README reports of them (measured 0.23-0.32 m, 303-338 m; margins
        # 0.08 m and 12 m): a change that moved any corner out of it is a change to look at
        assert 0.15 <= s["max_nose_wheel_deviation_m"] <= 0.40, (sets, s["max_nose_wheel_deviation_m"])
        assert 290.0 <= s["stop_distance_m"] <= 350.0, (sets, s["stop_distance_m"])
        assert s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0, sets
        # with the rolling radius learned before brake-on (fsw/apps/rollout/wheel_reference.py)
        # every corner stops; before, the +10 % radius corners never did (27 m/s after 60 s)
        assert s["stopped"], sets
        assert s["failures_declared"] == 0 and s["fsw_degraded_ticks"] == 0 and s["fsw_safe_ticks"] == 0, sets


@pytest.mark.slow
def test_rollout_robust_scenario_passes(tmp_path):
    out = tmp_path / "robust"
    proc = hil_subprocess(["run", "rollout_robust", "--out", str(out), "--mavlink", "none", "--no-plots"],
                          timeout=300)
    s = summary(out)
    assert s["within_desired"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    assert proc.returncode == 0 and s["criteria_passed"], proc.stdout


#: touchdown offsets from the centre line (review finding: 0.2 m made the heading loop swing to
#: 26 deg and 6 m off the line before the heading reference was slewed at 1 deg/s)
OFFSETS = (0.2, -0.3, 1.0, -2.0)


@pytest.fixture(scope="module")
def offset_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("offsets")

    def one(y0):
        out = base / f"y0_{y0}"
        hil_subprocess(["run", "rollout_normal", "--out", str(out), "--mavlink", "none", "--no-plots",
                        "--set", f"vehicle.y0_m={y0}", "--set", "gust.ude_mps=0"], timeout=300)
        return summary(out)

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(OFFSETS, pool.map(one, OFFSETS)))


@pytest.mark.slow
@pytest.mark.parametrize("y0", OFFSETS)
def test_touchdown_offset_converges_without_a_heading_swing(offset_runs, y0):
    s = offset_runs[y0]
    # measured (1 deg/s slew): nose wheel 0.32 / 0.33 / 1.0 / 2.0 m, heading at most 1.24 deg
    assert s["stopped"] and s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0
    assert s["max_nose_wheel_deviation_m"] < abs(y0) + 0.2
    assert abs(s["max_heading_deg"]) < 1.5
