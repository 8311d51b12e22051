"""PNG plots of a seed 003 run, as the document's section 7 figures: altitude, velocity and
Mach, dynamic pressure, alpha and beta (actual, the fsw's command, the ideal second-order
model of that command, of ``control.outer_order``: Figures 7-7/7-8) and total alpha, Euler angles (phi with its command
and model), body rates, elevons with their limits, and wn of (7-1). Commands and wn are the
fsw's own record (``fsw_stats.json`` beside the plots, ``app.command_log``); without it the
commands are left out and wn is the schedule at the truth qbar."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fsw.apps.mrv.modes import GUIDE  # noqa: E402
from tools.plotting import panel, save  # noqa: E402

from tools.mrv.summary import _recorded, _wn, command_model  # noqa: E402


def _command_log(out: Path) -> dict | None:
    try:
        return (json.loads((out / "fsw_stats.json").read_text()).get("app") or {}).get("command_log")
    except (OSError, ValueError):
        return None


def _with_command(t, x, name, log, key, zeta, guide, unwrap=False, order=2) -> list:
    """Lines of ``x``, labelled "``name`` actual" (flown), and over the GUIDE window
    "``name`` command" (the fsw's record) and "``name`` model" (the ideal model of that
    command, the desired dynamics of ``control.outer_order`` = ``order``: Figures 7-7/7-8,
    7-15 for the first order); without the record the actual only."""
    lines = [(x, f"{name} actual", "-")]
    got = None if guide.size < 2 else command_model(t, x, guide, log, key, zeta, unwrap, order)
    if got is not None:
        _, cmd, model = got
        if unwrap:       # back into (-180, 180] beside the measured angle
            cmd, model = (cmd + 180.0) % 360.0 - 180.0, (model + 180.0) % 360.0 - 180.0
        lines += [(_pad(t, guide, cmd), f"{name} command", "k--"), (_pad(t, guide, model), f"{name} model", ":")]
    return lines


def _pad(t, k, y):
    out = np.full(t.size, np.nan)
    out[k] = y
    return out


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
    log = _command_log(out)
    zeta = settings.get("control.zeta", 1.0)
    order = int(settings.get("control.outer_order", 2))
    guide = np.flatnonzero(ts["fsw_mode"] == GUIDE)
    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    panel(ax[0], t, _with_command(t, ts["alpha_deg"], "alpha", log, "alpha_c_deg", zeta, guide, order=order)
          + [(ts["alpha_t_deg"], "total alpha", ":")], "alpha (deg)")
    panel(ax[1], t, _with_command(t, ts["beta_deg"], "beta", log, "beta_c_deg", zeta, guide, order=order), "beta (deg)")
    panel(ax[2], t, _with_command(t, ts["phi_deg"], "phi", log, "phi_c_deg", zeta, guide, unwrap=True, order=order)
          + [(ts["theta_deg"], "theta", "-")], "Euler (deg)")
    panel(ax[3], t, [(ts["p_deg_s"], "p", "-"), (ts["q_deg_s"], "q", "-"), (ts["r_deg_s"], "r", "-")],
           "rates (deg/s)")
    ax[0].set_title(f"{title}: attitude (Figures 7-7..7-10)")
    ax[-1].set_xlabel("t (s)")
    paths.append(save(fig, out / "attitude.png"))
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    lim = settings.get("actuator.limit_deg", 20.0)
    panel(ax[0], t, [(ts[c], c[:3], "-") for c in ("d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg")]
           + [(np.full_like(t, lim), "limit", "k--"), (np.full_like(t, -lim), "", "k--")], "elevons (deg)")
    wn = _recorded(t, log, "wn_rad_s") if log and log.get("wn_rad_s") else _wn(ts["qbar_psf"], settings)
    panel(ax[1], t, [(wn, "wn", "-")], "wn (rad/s)")
    ax[0].set_title(f"{title}: elevons and the (7-1) schedule")
    ax[-1].set_xlabel("t (s)")
    paths.append(save(fig, out / "elevons_wn.png"))
    return paths
