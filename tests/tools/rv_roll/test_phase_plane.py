"""Phase plane of seed 000 (eq 38, Figures 18-21): the PNG, the eq 38 slope field, and the
simulated limit cycle against eqs 40-44 and eq 54.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tools.rv_roll import phase_plane as pp
from tools.rv_roll import analysis as ra

FIG18 = {"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1.0, "F0_lbf": 10.0}
FIG19 = {**FIG18, "q_psf": 20e3}
EX8 = {"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -0.5, "F0_lbf": 100.0}


def test_png_written_with_trajectory_overlay(tmp_path):
    out = tmp_path / "fig18.png"
    lp = pp.loop_params(FIG18)
    tr = pp.simulate(lp, t_end=2.0, p0=22.0)
    summary = pp.plot_phase_plane(FIG18, out, trajectory=(tr.p, tr.f))
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert summary["undesirable"] is False


@pytest.mark.parametrize("params", [FIG18, FIG19], ids=["fig18", "fig19"])
def test_cycle_times_match_eqs_40_to_44(params):
    # The simulated cycle (exact piecewise solution) against the document's formulas:
    #  - on time vs eq 40 solved exactly: 0.5 % (eq 40 starts the on phase at f = 0, the
    #    cycle at the residue of the previous decay, e^(-T_off/tau) <= 0.6 % of F0);
    #  - on time vs eq 41: eq 41 drops tau (1 - e^(-T/tau)) ~= tau from eq 40, so the cycle
    #    is longer by tau l0 / (l0 - A); asserted to 5 % after adding that term;
    #  - off time vs eq 44: 2 % (eq 44 starts the decay at -F0, the cycle at
    #    -F0 (1 - e^(-T_on/tau)), and takes 1 - e^(-T_off/tau) = 1).
    rep = ra.analyze(params)
    lp = pp.loop_params(params)
    t_on, t_off = pp.cycle_times(pp.limit_cycle(lp))
    assert t_on == pytest.approx(rep.value("T_on_exact_s"), rel=0.005)
    a, l0, tau = rep.value("aero_roll_torque_lbft"), 10.0, 0.05
    assert t_on == pytest.approx(rep.value("T_on_s") + tau * l0 / (l0 - a), rel=0.05)
    assert t_off == pytest.approx(rep.value("T_off_s"), rel=0.02)


def test_figure_18_on_time_eq41(tmp_path):
    # Figure 18 prints T_on = 0.31 s, which is eq 41; the plot summary reports it beside
    # the simulated cycle (2 %, the document's 2 significant figures).
    summary = pp.plot_phase_plane(FIG18, tmp_path / "f.png")
    assert summary["T_on_eq41_s"] == pytest.approx(0.31, rel=0.02)
    assert summary["T_on_s"] > summary["T_on_eq41_s"]


def test_cycle_stays_in_band_and_follows_eq38_slopes():
    # Every sample of the desirable cycle (Fig 18) obeys eq 38: the finite-difference slope
    # df/dp between consecutive 1 ms samples equals eq 38 at the midpoint, where the slope
    # is moderate (|df/dp| < 50 lbf per rad/s; elsewhere the chord is too coarse), to 2 %.
    lp = pp.loop_params(FIG18)
    tr = pp.limit_cycle(lp)
    keep = tr.t > tr.commands[4][0]
    t, p, f, u = tr.t[keep], tr.p[keep], tr.f[keep], tr.u[keep]
    assert p.min() > lp.pb and p.max() < lp.pd + 1.0   # never near the wrong thruster
    same = (u[1:] == u[:-1]) & (np.diff(t) > 0)
    dp, df = np.diff(p)[same], np.diff(f)[same]
    pm, fm = (p[1:] + p[:-1])[same] / 2, (f[1:] + f[:-1])[same] / 2
    slope_model = pp.isocline_slope(pm, fm, 0, lp) * (u[:-1][same] == 0) + \
        pp.isocline_slope(pm, fm, -1, lp) * (u[:-1][same] == -1)
    ok = (np.abs(dp) > 1e-4) & (np.abs(slope_model) < 50)
    assert ok.sum() > 100
    np.testing.assert_allclose((df / dp)[ok], slope_model[ok], rtol=0.02)


def test_figure_21_undesirable_cycle_example_8():
    # Example 8 / Figure 21 with the example's 5 rad/s band (pc - pa = 5): the wrong
    # thrusters fire (u = +1), as eq 54 predicts; the PNG says so.
    params = {**EX8, "pa": 15.0, "pb": 17.0}
    assert ra.analyze(params).value("undesirable_limit_cycle") is True
    tr = pp.limit_cycle(pp.loop_params(params))
    assert any(c[1] == +1 for c in tr.commands)


def test_example_8_analog_band_agrees_with_exact_boundary():
    # With the analog band pc - pa = 12 the exact thrust at pc (F_c = -55 lb, eqs 45-46)
    # gives a fall of 9.5 rad/s < 12: no wrong firing. limit_cycle_rhs_exact predicts this;
    # eq 54 (Tc < tau linearisation, F_c = -67 lb) is marginal at 2.708 vs 2.7.
    rep = ra.analyze(EX8)
    assert rep.value("undesirable_limit_cycle_exact") is False
    tr = pp.limit_cycle(pp.loop_params(EX8))
    assert not any(c[1] == +1 for c in tr.commands)


def test_roll_reversal_is_mirror_image():
    # alpha_t > 0 (Figure 26 kind): the cycle lives at pa/pb with u = +1, and its on time
    # equals that of the mirrored spin-up case with the band reflected about the middle.
    rev = {"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": 1.0, "F0_lbf": 10.0}
    lp = pp.loop_params(rev)
    t_on, t_off = pp.cycle_times(pp.limit_cycle(lp), on_command=+1)
    # the band widths are pb - pa = 5 = pd - pc, so eqs 40/44 give the same times
    rep = ra.analyze(FIG18)
    assert t_on == pytest.approx(rep.value("T_on_exact_s"), rel=0.005)
    assert t_off == pytest.approx(rep.value("T_off_s"), rel=0.02)


def test_dead_time_delays_the_applied_command():
    # TD = 0.02 s: the applied u changes exactly TD after each switching command.
    lp = pp.loop_params({**FIG18, "TD_s": 0.02})
    tr = pp.simulate(lp, t_end=3.0)
    t_cmd = tr.commands[0][0]
    changes = tr.t[1:][np.diff(tr.u) != 0]
    assert changes[0] == pytest.approx(t_cmd + 0.02, abs=1e-9)


def test_missing_inputs_for_phase_plane():
    with pytest.raises(ra.RollInputError, match="F0_lbf"):
        pp.loop_params({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1.0})


def test_isocline_slope_is_eq38():
    lp = pp.loop_params(FIG18)
    f, u = -4.0, -1
    expected = 0.225 * (u * 10.0 - f) / (0.05 * (2 * 0.5 * f + lp.a_s))
    assert pp.isocline_slope(0.0, f, u, lp) == pytest.approx(expected)
    assert lp.a_s == pytest.approx(1.433 * 0.852 * 60e3 * 0.005 * math.radians(1.0))


# ---- the bench run's overlay (tools/plots.py run_plots) ------------------------------

def _bench_like(run, settings):
    """A ``timeseries.csv``-shaped dict from an in-process run (the bench's columns)."""
    from tools.rv_roll import sim as rs
    return {"t_s": run.t, "p_rad_s": run.p, "u_cmd": run.u_cmd, "u": run.u_applied,
            "thrust_lbf": run.f, "q_psf": run.q, "impulse_lbf_s": run.impulse,
            "theta_rad": run.theta,
            "psi_dot_rad_s": np.array([rs.coning_rate(run.params, q) for q in run.q])}


def _settings(**over):
    from plant_sim.rv_roll.io import SETTINGS
    s = {st.key: st.default for st in SETTINGS}
    s.update({"control.pa": 8.0, "control.pb": 13.0, "control.pc": 20.0, "control.pd": 25.0,
              "control.switch_dead_time_s": 0.0})
    s.update(over)
    return s


def _overlay_run(monkeypatch, tmp_path, settings, run):
    from tools.rv_roll import plots
    calls = []
    real = pp.plot_phase_plane

    def spy(params, out_png, trajectory=None, **kw):
        calls.append((params, trajectory))
        return real(params, out_png, trajectory=trajectory, **kw)

    monkeypatch.setattr(pp, "plot_phase_plane", spy)
    ts = _bench_like(run, settings)
    paths = plots.run_plots(ts, settings, tmp_path, "test run")
    return ts, paths, calls


def test_run_plots_overlay_constant_q_trajectory_is_the_runs(monkeypatch, tmp_path):
    from fsw.apps.rv_roll.switching import RollSwitchingConfig
    from plant_sim.rv_roll.io import plant_params
    from tools.rv_roll import sim as rs
    settings = _settings(**{"env.profile": "constant", "env.q_psf": 60e3, "vehicle.y0_ft": 0.005,
                            "vehicle.alpha_t_rad": -0.01745, "vehicle.p0_rad_s": 20.0})
    run = rs.run_closed_loop(plant_params(settings, 1e-3), RollSwitchingConfig(), 3000,
                             q_psf=60e3)
    ts, paths, calls = _overlay_run(monkeypatch, tmp_path, settings, run)
    png = tmp_path / "phase_plane.png"
    assert png in paths and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(calls) == 1
    params, (p, f) = calls[0]
    assert params["q_psf"] == 60e3 and params["F0_lbf"] == 10.0
    np.testing.assert_array_equal(p, ts["p_rad_s"])      # the whole run, unaltered
    np.testing.assert_array_equal(f, ts["thrust_lbf"])


def test_run_plots_overlay_entry_uses_peak_window(monkeypatch, tmp_path):
    from fsw.apps.rv_roll.switching import RollSwitchingConfig
    from plant_sim.rv_roll.entry_trajectory import default_profile
    from plant_sim.rv_roll.io import plant_params
    from tools.rv_roll import plots
    from tools.rv_roll import sim as rs
    settings = _settings(**{"env.profile": "ballistic", "vehicle.y0_ft": 0.002,
                            "vehicle.alpha_t_rad": -0.0087})
    prof = default_profile()
    k0 = round((prof.t_peak_s - 3.0) / 1e-3)             # 6 s around the peak: fast
    run = rs.run_closed_loop(plant_params(settings, 1e-3), RollSwitchingConfig(), 6000,
                             profile=prof, start_tick=k0)
    ts, _, calls = _overlay_run(monkeypatch, tmp_path, settings, run)
    assert (tmp_path / "phase_plane.png").stat().st_size > 20_000
    params, (p, f) = calls[0]
    assert params["q_psf"] == pytest.approx(run.q.max())
    sel = run.q >= plots.PEAK_WINDOW * run.q.max()
    assert 1500 < sel.sum() < 6000                          # about +-1 s of 1 ms samples
    np.testing.assert_array_equal(p, ts["p_rad_s"][sel])
    np.testing.assert_array_equal(f, ts["thrust_lbf"][sel])


def test_run_plots_without_cycle_fall_back_to_plain_path(monkeypatch, tmp_path):
    from fsw.apps.rv_roll.switching import RollSwitchingConfig
    from plant_sim.rv_roll.io import plant_params
    from tools.rv_roll import sim as rs
    settings = _settings(**{"env.profile": "constant", "thruster.F0_lbf": 0.0,
                            "vehicle.y0_ft": 0.005, "vehicle.alpha_t_rad": -0.01745})
    run = rs.run_closed_loop(plant_params(settings, 1e-3), RollSwitchingConfig(), 500,
                             q_psf=60e3)
    _, paths, calls = _overlay_run(monkeypatch, tmp_path, settings, run)
    assert calls == []                                      # uncontrolled: no cycle to draw
    assert (tmp_path / "phase_plane.png").read_bytes() == \
        (tmp_path / "phase_plane_full.png").read_bytes()
