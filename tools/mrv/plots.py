"""PNG plots of a seed 003 run, as the document's section 7 figures: altitude, velocity and
Mach, dynamic pressure, alpha / beta / total alpha, Euler angles, body rates, elevons with
their limits, and the scheduled wn of (7-1)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tools.plotting import panel, save  # noqa: E402

from tools.mrv.summary import _wn  # noqa: E402


def run_plots(ts: dict[str, np.ndarray], settings: dict, out_dir, title: str) -> list[Path]:
    """Write the plots into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    t = ts["t_s"]
    paths = []
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    panel(ax[0], t, [(ts["h_ft"] / 1e3, "h", "-"),
                      (np.full_like(t, settings.get("guidance.h_cmd_ft", 8e4) / 1e3), "h_cmd", "k--")], "altitude (kft)")
    panel(ax[1], t, [(ts["v_fps"] / 1e3, "V (kft/s)", "-"), (ts["mach"], "Mach", "-")], "speed")
    panel(ax[2], t, [(ts["qbar_psf"], "qbar", "-")], "qbar (psf)")
    ax[0].set_title(f"{title}: trajectory (Figures 7-2..7-6)")
    ax[-1].set_xlabel("t (s)")
    paths.append(save(fig, out / "trajectory.png"))
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    panel(ax[0], t, [(ts["alpha_deg"], "alpha", "-"), (ts["beta_deg"], "beta", "-"),
                      (ts["alpha_t_deg"], "total alpha", ":")], "angles (deg)")
    panel(ax[1], t, [(ts["phi_deg"], "phi", "-"), (ts["theta_deg"], "theta", "-")], "Euler (deg)")
    panel(ax[2], t, [(ts["p_deg_s"], "p", "-"), (ts["q_deg_s"], "q", "-"), (ts["r_deg_s"], "r", "-")],
           "rates (deg/s)")
    ax[0].set_title(f"{title}: attitude (Figures 7-7..7-10)")
    ax[-1].set_xlabel("t (s)")
    paths.append(save(fig, out / "attitude.png"))
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    lim = settings.get("actuator.limit_deg", 20.0)
    panel(ax[0], t, [(ts[c], c[:3], "-") for c in ("d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg")]
           + [(np.full_like(t, lim), "limit", "k--"), (np.full_like(t, -lim), "", "k--")], "elevons (deg)")
    panel(ax[1], t, [(_wn(ts["qbar_psf"], settings), "wn", "-")], "wn (rad/s)")
    ax[0].set_title(f"{title}: elevons and the (7-1) schedule")
    ax[-1].set_xlabel("t (s)")
    paths.append(save(fig, out / "elevons_wn.png"))
    return paths
