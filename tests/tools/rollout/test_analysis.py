"""Seed 001 loop analysis (:mod:`tools.rollout.analysis`) and ``hil analyze rollout``.

The document's numbers are printed to 3-4 digits and read off Bode editors; tolerances are
stated per test. The brake's missing parameters were chosen as round values near the fit
(see :mod:`plant_sim.rollout.brake`), which leaves the linearization within 0.5 % of the print.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from plant_sim.rollout.brake import BrakeParams
from tools.rollout import analysis as ra
from tools.cli import main


@pytest.fixture(scope="module")
def loop():
    return ra.pressure_loop()


@pytest.fixture(scope="module")
def step():
    return ra.step_responses()


def test_design_torque_sec_2_3_1():
    # mu = a/(0.85 g) = 0.36; T = mu 0.85 m g / 2 * 0.275 = m a Re / 2 = 4536 * 3 * 0.275 / 2
    assert ra.design_torque_nm() == pytest.approx(4536 * 3 * 0.275 / 2, rel=1e-12)


def test_linearization_matches_printed_gvgp(loop):
    # sec 2.3.3 GvGp: every printed root within 0.5 % (our round parameter values: the fit residual
    # is 0.25 % on the 137.9 pole), the gain 2.5075e19 within 1 %
    for kind, printed, model, rel in loop.root_table:
        assert rel < 0.005, (kind, printed, model)
    assert loop.gain_model == pytest.approx(loop.gain_printed, rel=0.01)


def test_numerical_jacobian_agrees_with_eq_2_13(loop):
    # the model's rhs linearized numerically = Gv * Gp built from K_v, K_c, Delta(s): 1e-6 relative
    assert loop.jacobian_err < 1e-6


def test_kc_sign_from_partial_derivatives(loop):
    # K_c = -dq_a/dP_a > 0 (the printed sqrt(Pr - Paeq) would be imaginary); the slow pole of Delta
    # is then -k K_c / (...) < 0, i.e. stable: the 137.9 rad/s pole
    pl = loop.plant
    assert pl.kc > 0
    p = BrakeParams()
    ds, dr = p.p_supply_pa - pl.pa_eq_pa, pl.pa_eq_pa - p.p_return_pa
    a_s, a_r = p.w_m * (pl.xv_eq_m + p.r_cover_m), p.w_m * (p.r_cover_m - pl.xv_eq_m)
    thesis = p.cd / 2 * math.sqrt(2 / p.rho_oil_kg_m3) * (a_s / math.sqrt(ds) + a_r / math.sqrt(dr))
    assert pl.kc == pytest.approx(thesis, rel=1e-6)       # 0.1 bar laminar region: < 1e-8 here
    kv = p.cd * math.sqrt(2 / p.rho_oil_kg_m3) * p.w_m * (math.sqrt(ds) + math.sqrt(dr))
    assert pl.kv == pytest.approx(kv, rel=1e-6)


def test_pressure_loop_margins_table_2_1(loop):
    # thesis Fig 2.9 (C without roll-off): PM 98.6 deg at 67.6 rad/s, GM inf; bandwidth 86 rad/s by
    # footnote 1 (closed-loop phase -45 deg). Tolerances: 0.5 deg, 1 % (read off a Bode editor).
    m = loop.margins_no_rolloff
    assert m.pm_deg == pytest.approx(98.6, abs=0.5)
    assert m.wc_rad_s == pytest.approx(67.6, rel=0.01)
    assert math.isinf(m.gm_db)
    assert loop.bw45_no_rolloff == pytest.approx(86.0, rel=0.01)
    # Table 2.1: PM > 60 deg holds with the roll-off and digitized too
    assert loop.margins_rolloff.pm_deg > 60 and loop.margins_digital.pm_deg > 60
    # the 200 Hz roll-off costs bandwidth: by footnote 1 it drops below the 80 rad/s of Table 2.1
    # (the thesis' 86 rad/s and GM inf are those of C without it)
    assert loop.bw45_rolloff < loop.bw45_no_rolloff
    assert math.isfinite(loop.margins_rolloff.gm_db)


def test_closed_pressure_loop_is_the_printed_h_brake(loop):
    # sec 3.3 H_brake = 47260 (s+250)(s+100) / ((s+157)(s+46.8)(s^2 + 2 0.577 401 s + 401^2)) is the
    # closed pressure loop: its four slow poles within 1 % (printed to 3 digits)
    slow, fast, wn, zeta = ra._hbrake_modes(loop.closed_poles_no_rolloff)
    assert slow == pytest.approx(46.8, rel=0.01)
    assert fast == pytest.approx(157.0, rel=0.01)
    assert wn == pytest.approx(401.0, rel=0.01)
    assert zeta == pytest.approx(0.577, rel=0.01)


def test_pressure_controller_tustin(loop):
    # sec 2.3.3: 2.7349e-12 (z - 0.7778)(z - 0.9048) / ((z - 1)(z - 0.2283)), to the printed digits
    d = loop.digital
    assert d.k == pytest.approx(2.7349e-12, abs=0.00005e-12)
    assert sorted(z.real for z in d.zeros) == pytest.approx([0.7778, 0.9048], abs=5e-5)
    assert sorted(p.real for p in d.poles) == pytest.approx([0.2283, 1.0], abs=5e-5)


@pytest.fixture(scope="module")
def axes():
    return {a.name: a for a in ra.heading_axes()}


@pytest.mark.parametrize("name", ["steering", "brake", "rudder"])
def test_heading_axis_margins_sec_3(axes, name):
    # Figs 3.5-3.7: PM 45.4 / 55.2 / 49.5 deg at 4.12 / 4.18 / 4.15 rad/s: 0.3 deg and 1 % (Bode
    # editor readings); requirement PM >= 45 deg (the steering axis sits on it: 45.36)
    a = axes[name]
    assert a.continuous.pm_deg == pytest.approx(a.doc_pm_deg, abs=0.3)
    assert a.continuous.wc_rad_s == pytest.approx(a.doc_wc_rad_s, rel=0.01)
    assert a.continuous.pm_deg >= 45.0
    # digitized with a 200 Hz roll-off, Tustin 1 kHz, ZOH plant: costs 0.2-0.5 deg (roll-off
    # atan(4.1/1257) = 0.19 deg plus half a sample of delay 0.12 deg)
    cost = a.continuous.pm_deg - a.digital.pm_deg
    assert 0.2 < cost < 0.5


def test_heading_gm_steering_and_brake(axes):
    # Fig 3.5 GM 31.3 dB at 48.1 rad/s; Fig 3.6 GM 48.1 dB at 321 rad/s: 0.3 dB, 2 %
    s, b = axes["steering"].continuous, axes["brake"].continuous
    assert s.gm_db == pytest.approx(31.3, abs=0.3) and s.wg_rad_s == pytest.approx(48.1, rel=0.02)
    assert b.gm_db == pytest.approx(48.1, abs=0.3) and b.wg_rad_s == pytest.approx(321, rel=0.02)


def test_ground_path_sec_4_2():
    # Fig 4.23: PM 67.7 deg at 1.23 rad/s (0.3 deg, 1 %) with the gain read as 2/17; the literal
    # "172" crosses over near 76 rad/s with ~2 deg: it cannot be the printed design
    cont, dig, lit = ra.ground_path()
    assert cont.pm_deg == pytest.approx(67.7, abs=0.3)
    assert cont.wc_rad_s == pytest.approx(1.23, rel=0.01)
    assert dig.pm_deg > 60                                 # sec 4.2 requirement, at 100 Hz
    assert lit.pm_deg < 10 and lit.wc_rad_s > 50


def test_margins_from_response_agrees_with_python_control():
    # the grid/brentq margin finder used for the digitized loops, on a continuous loop: 0.05 deg
    import control
    loop = control.tf([3.6, 9.0], [1, 0, 0]) * control.tf([2700], [1, 155, 2700])
    ref = ra.margins(loop)
    got = ra.margins_from_response(lambda w: loop(1j * w), 0.05, 3000)
    assert got.pm_deg == pytest.approx(ref.pm_deg, abs=0.05)
    assert got.wc_rad_s == pytest.approx(ref.wc_rad_s, rel=1e-4)
    assert got.gm_db == pytest.approx(ref.gm_db, abs=0.05)


def test_figure_2_13_errors(step):
    # Fig 2.13, 21 bar step: the thesis' max error (discrete vs linear) is 0.4 bar. Ours: continuous
    # nonlinear within 0.1 bar (the 21 bar step moves K_v, K_c by ~1 %); fixed-point 1 kHz within 0.6
    # bar: half a sample of ZOH delay on a ~300 bar/s initial slope is 0.15 bar, plus the 0.05 bar
    # sensor count and its limit cycle, plus the 1 ms phase lag while the response is fast
    assert step.step_pa == 21e5
    assert step.err_cont_pa < 0.1e5
    assert step.err_disc_pa < 0.6e5
    # all three settle on the demand: the integrator removes the error (one sensor count)
    for tr in (step.linear_pa, step.nonlinear_cont_pa, step.nonlinear_disc_pa):
        assert tr[-1] == pytest.approx(step.pa_eq_pa + 21e5, abs=0.1e5)
    # 21 bar is ~440 N m of torque (Figure 2.13 axis, 2200 -> 2650)
    dt = step.torque(np.array([step.linear_pa[-1]]))[0] - step.torque(np.array([step.pa_eq_pa]))[0]
    assert dt == pytest.approx(440, rel=0.05)


def test_digital_controller_uses_the_kernel():
    cas, out_frac = ra.digital_pressure_controller()
    assert cas.table.sections[0].marginal                  # the integrator z = 1, exact section
    # a constant error of one count ramps the output by K_i T per sample (K_i = 3e-15 * 250 * 100
    # m/(Pa s), times 0.05 bar per count): over 2000 samples the output LSB (1.2e-10 m) is 1e-4 of
    # the ramp, so 1e-3 relative
    y = [cas.step(1 << 19) for _ in range(2100)]
    slope = (y[-1] - y[100]) / 2000 * 2.0 ** -out_frac * BrakeParams().xv_max_m
    ki = 3e-15 * 250 * 100 * ra.SENSOR_LSB_PA / ra.FS_HZ   # m per sample per count
    assert slope == pytest.approx(ki, rel=1e-3)
    assert cas.overflow_count == 0


# ---------------------------------------------------------------------------------- CLI


def test_cli_text(capsys):
    assert main(["analyze", "rollout"]) == 0
    out = capsys.readouterr().out
    assert "pressure_pm_deg" in out and "98.6" in out
    assert "fig213_err_disc_bar" in out
    assert "FAIL" in out                                  # the roll-off bandwidth row, honestly


def test_cli_json_and_plot(capsys, tmp_path):
    png = tmp_path / "fig213.png"
    assert main(["analyze", "rollout", "--json", "--step-plot", str(png)]) == 0
    obj = json.loads(capsys.readouterr().out)
    rows = {r["key"]: r for r in obj["checks"]}
    assert rows["pressure_pm_deg"]["doc"] == 98.6
    assert rows["pressure_gm_db"]["value"] is None        # inf -> null
    assert rows["steering_pm_deg"]["passed"] is True
    assert obj["step_plot"] == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_plot_path(capsys, tmp_path):
    rc = main(["analyze", "rollout", "--step-plot", str(tmp_path / "no" / "x.png")])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot write" in err and "Traceback" not in err


def test_cli_unknown_option(capsys):
    assert main(["analyze", "rollout", "--bogus"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_figure_2_13_from_the_figure_s_torque():
    # Figure 2.13's axis starts near 2200 N m (P_eq = 120.6 bar): same tolerances as above; the
    # continuous error grows (0.17 bar) as the step takes P_a nearer the supply (K_v, K_c move)
    res = ra.step_responses(torque_nm=2200.0)
    assert res.pa_eq_pa == pytest.approx(BrakeParams().zero_torque_pressure_pa
                                         + 2200.0 * BrakeParams().pressure_per_torque_pa_per_nm)
    assert res.err_cont_pa < 0.3e5
    assert res.err_disc_pa < 0.6e5


def test_heading_margins_as_flown_and_on_the_bench_plant():
    # The fsw flies a 200 Hz roll-off (tools.rollout.design.HEADING_ROLLOFF_HZ): on the
    # printed plants it costs 0.3 deg against the continuous loops (steering 45.36 -> 45.05, just
    # above chapter 3's 45 deg). On our own plant's linearization (plant_sim.rollout.linearize)
    # the steering axis has 44.9 deg continuous (README: steering TF within 3 %), so as flown on
    # the bench plant it is just below 45 (reported FAIL, explained in the README); the brake
    # axis crosses over near 11 rad/s instead of 4.2: its gain is 3.1 times the printed one
    # (half-track / (R_e Izz), see tests/plant_sim/test_rollout_calibration.py).
    from tools.rollout.design import HEADING_ROLLOFF_HZ

    rows = {c.key: c for c in ra.analyze(with_step=False)[0]}
    assert HEADING_ROLLOFF_HZ == 200.0
    assert rows["steering_pm_flying_deg"].value == pytest.approx(45.05, abs=0.1)
    assert rows["steering_pm_flying_deg"].passed
    assert rows["brake_pm_flying_deg"].value == pytest.approx(54.84, abs=0.1)
    assert rows["rudder_pm_flying_deg"].value == pytest.approx(49.08, abs=0.1)
    assert rows["brake_pm_bench_deg"].value > 55.0
    assert rows["steering_pm_bench_deg"].value == pytest.approx(44.6, abs=0.5)
    # ground path as flown: the 50 ms heading-command lag costs atan(1.23 * 0.05) = 3.5 deg
    assert rows["ground_pm_flying_deg"].value == pytest.approx(67.3 - 3.5, abs=0.3)
    assert rows["ground_pm_flying_deg"].passed
