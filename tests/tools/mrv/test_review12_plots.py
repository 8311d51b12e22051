"""Review of issue 12 (plots of an mrv run): "Plots: ... alpha/beta (command, model, actual)".

The issue asks the alpha / beta plot to show, for each angle, the command, the ideal
second-order model it should follow, and the flown value: the figure a GNC engineer reads to
judge the tracking numbers of the summary (``alpha_track_*``, ``beta_track_rms_deg``). The
plots of ``tools/mrv/plots.py`` draw only the flown alpha, beta and total alpha.

The plots are drawn from a short synthetic truth log (the columns of ``plant_sim.mrv.io``'s
timeseries) with ``save`` replaced by a hook that keeps each figure, and the line labels of
the panel that holds alpha are read.
"""

from __future__ import annotations

import pytest

import numpy as np

from tools.mrv import plots

COLUMNS = ("h_ft", "v_fps", "mach", "qbar_psf", "gamma_deg", "alpha_t_deg", "alpha_deg",
           "beta_deg", "phi_deg", "theta_deg", "psi_deg", "p_deg_s", "q_deg_s", "r_deg_s",
           "d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg", "d_r_cmd_deg", "d_l_cmd_deg",
           "d_t_cmd_deg", "d_b_cmd_deg", "fsw_mode", "fsw_sat")


def _labels_of_alpha_panel(tmp_path, monkeypatch) -> list[str]:
    figs = []
    monkeypatch.setattr(plots, "save", lambda fig, path: figs.append(fig) or path)
    t = np.arange(0.0, 2.0, 0.01)
    ts = {"t_s": t, **{c: np.zeros_like(t) for c in COLUMNS}}
    ts["h_ft"] += 80_000.0
    ts["v_fps"] += 9000.0
    ts["qbar_psf"] += 3400.0
    ts["alpha_deg"] = 2.0 + np.minimum(t, 1.0)
    ts["alpha_t_deg"] = ts["alpha_deg"].copy()
    ts["fsw_mode"] += 2.0
    plots.run_plots(ts, {"manoeuvre.kind": 2, "manoeuvre.t0_s": 0.5, "manoeuvre.dt_s": 0.5},
                    tmp_path, "review12")
    for fig in figs:
        for ax in fig.axes:
            labels = [ln.get_label() for ln in ax.get_lines()]
            if "alpha" in labels:
                return labels
    raise AssertionError("no panel with alpha")


@pytest.mark.xfail(strict=True, reason="issue 12 open: the alpha/beta plot's labels are not yet command / model / actual as the review asks")
def test_alpha_beta_plot_has_command_model_and_actual(tmp_path, monkeypatch):
    labels = [s.lower() for s in _labels_of_alpha_panel(tmp_path, monkeypatch)]
    # before: ['alpha', 'beta', 'total alpha']: no command, no model
    assert any("cmd" in s or "command" in s or s.endswith("_c") for s in labels), labels
    assert any("model" in s for s in labels), labels
