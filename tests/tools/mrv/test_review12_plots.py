"""Review of issue 12 (plots of an mrv run): "Plots: ... alpha/beta (command, model, actual)".

The issue asks the alpha / beta plot to show, for each angle, the command, the ideal
second-order model it should follow, and the flown value: the figure a GNC engineer reads to
judge the tracking numbers of the summary (``alpha_track_*``, ``beta_track_rms_deg``).

The plots are drawn from a short synthetic truth log (the columns of ``plant_sim.mrv.io``'s
timeseries) and the fsw's command record beside it (``fsw_stats.json`` ``app.command_log`` of
``fsw.apps.mrv.recorder``), with ``save`` replaced by a hook that keeps each figure; the lines
of the alpha and beta panels are read by their labels. Before the fix the lines were labelled
"alpha", "alpha_c", "alpha model" (and without a record: "alpha" alone), so nothing said
which line was the flown one; the test failed on the missing "alpha actual".
"""

from __future__ import annotations

import json
import math

import numpy as np

from tools.mrv import plots

COLUMNS = ("h_ft", "v_fps", "mach", "qbar_psf", "gamma_deg", "alpha_t_deg", "alpha_deg",
           "beta_deg", "phi_deg", "theta_deg", "psi_deg", "p_deg_s", "q_deg_s", "r_deg_s",
           "d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg", "d_r_cmd_deg", "d_l_cmd_deg",
           "d_t_cmd_deg", "d_b_cmd_deg", "fsw_mode", "fsw_sat")
WN = 3.0          # rad/s, the (7-1) schedule below 1000 psf (reading A)
T_STEP = 0.5      # s, the alpha command steps from 2 to 5 deg, beta from 0 to -4 deg
PERIOD = 0.05     # s, one record per guidance tick (20 Hz)


def _panels(tmp_path, monkeypatch, with_record: bool,
            settings: dict | None = None) -> dict[str, dict[str, np.ndarray]]:
    """{panel's first label: {label: y}} of the attitude figure."""
    figs = []
    monkeypatch.setattr(plots, "save", lambda fig, path: figs.append(fig) or path)
    t = np.round(np.arange(0.0, 3.0, 0.01), 6)
    ts = {"t_s": t, **{c: np.zeros_like(t) for c in COLUMNS}}
    ts["h_ft"] += 80_000.0
    ts["v_fps"] += 9000.0
    ts["qbar_psf"] += 800.0
    ts["alpha_deg"] += 2.0
    ts["alpha_t_deg"] = ts["alpha_deg"].copy()
    ts["fsw_mode"] += 2.0     # GUIDE throughout
    if with_record:
        tr = np.arange(0.0, 3.0, PERIOD)
        log = {"period_s": PERIOD, "dropped": 0,
               "alpha_c_deg": list(np.where(tr < T_STEP - 1e-9, 2.0, 5.0)),
               "beta_c_deg": list(np.where(tr < T_STEP - 1e-9, 0.0, -4.0)),
               "phi_c_deg": [0.0] * tr.size, "wn_rad_s": [WN] * tr.size}
        (tmp_path / "fsw_stats.json").write_text(json.dumps({"app": {"command_log": log}}))
    plots.run_plots(ts, settings or {"control.zeta": 1.0}, tmp_path, "review12")
    out = {}
    for fig in figs:
        for ax in fig.axes:
            lines = {ln.get_label(): np.asarray(ln.get_ydata(), float) for ln in ax.get_lines()}
            if lines:
                out[next(iter(lines))] = lines
    return out


def _critically_damped(t, x0, x_c):
    """Step response of wn^2 / (s + wn)^2 (zeta = 1) from x0 to x_c at T_STEP, closed form."""
    tau = np.maximum(t - T_STEP, 0.0)
    return x_c - (x_c - x0) * (1.0 + WN * tau) * np.exp(-WN * tau)


def test_alpha_beta_plot_has_command_model_and_actual(tmp_path, monkeypatch):
    panels = _panels(tmp_path, monkeypatch, with_record=True)
    t = np.round(np.arange(0.0, 3.0, 0.01), 6)
    for name, x0, x_c in (("alpha", 2.0, 5.0), ("beta", 0.0, -4.0)):
        lines = panels[f"{name} actual"]
        assert {f"{name} actual", f"{name} command", f"{name} model"} <= set(lines), lines.keys()
        np.testing.assert_allclose(lines[f"{name} actual"], x0)
        np.testing.assert_allclose(lines[f"{name} command"], np.where(t < T_STEP, x0, x_c))
        # the model line is the ideal second-order model of the command (Figures 7-7/7-8):
        # the closed-form critically damped step, within the model integrator's error (RK4,
        # 10 ms steps at wn = 3 rad/s: ~1e-6 deg)
        np.testing.assert_allclose(lines[f"{name} model"], _critically_damped(t, x0, x_c), atol=1e-4)
        assert abs(lines[f"{name} model"][-1] - x_c) < 0.01 * abs(x_c - x0)   # 7.5 / wn: settled


def test_without_a_command_record_the_plot_shows_the_actual_only(tmp_path, monkeypatch):
    panels = _panels(tmp_path, monkeypatch, with_record=False)
    assert set(panels["alpha actual"]) == {"alpha actual", "total alpha"}
    assert set(panels["beta actual"]) == {"beta actual"}
    assert math.isclose(float(panels["alpha actual"]["alpha actual"][0]), 2.0)


def test_a_first_order_run_plots_the_first_order_model(tmp_path, monkeypatch):
    # review 12c: control.outer_order = 1 (mrv_first_order, Figure 7-15) flies
    # x' = wn / (2 zeta) (x_c - x) (fsw.apps.mrv.slow_loop), so its "model" line is that first
    # order's step, x_c - (x_c - x0) exp(-wn tau / 2) at zeta = 1 (closed form; the model is
    # exact per held sample, 1e-6 deg); it was the second-order one (0.24 deg off at 0.5 s after the step)
    panels = _panels(tmp_path, monkeypatch, with_record=True,
                     settings={"control.zeta": 1.0, "control.outer_order": 1})
    t = np.round(np.arange(0.0, 3.0, 0.01), 6)
    tau = np.maximum(t - T_STEP, 0.0)
    for name, x0, x_c in (("alpha", 2.0, 5.0), ("beta", 0.0, -4.0)):
        first = x_c - (x_c - x0) * np.exp(-0.5 * WN * tau)
        np.testing.assert_allclose(panels[f"{name} actual"][f"{name} model"], first, atol=1e-6)
