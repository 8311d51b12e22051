"""PNG plots of a landing roll-out run, as the figures of thesis chapter 5: trajectory in the
MIL-HDBK-1797 corridors, heading, rudder and steering commands, brake pressures and torques,
speeds, slip ratios, vertical loads."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tools.plotting import panel, save  # noqa: E402

from tools.rollout.summary import ADEQUATE_M, DESIRED_M, WHEEL_RADIUS_M  # noqa: E402


def run_plots(ts: dict, settings: dict, out_dir: Path, title: str) -> list[Path]:
    """Write the run's plots into ``out_dir``; returns their paths."""
    t = ts["t_s"]
    paths = []

    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 8), sharey=True)  # Figure 5.5
    for a in (ax, zoom):
        a.plot(ts["y_m"], ts["x_m"], lw=1.0, label="CG")
        a.plot(ts["nose_y_m"], ts["x_m"], lw=0.8, ls="--", label="nose wheel")
        a.grid(alpha=0.3)
        a.set_xlabel("runway y (m, right of the centre line)")
    for lim, name, style in ((DESIRED_M, "desired 10 ft", ":"), (ADEQUATE_M, "adequate 25 ft", "-.")):
        for sign in (-1, 1):
            ax.axvline(sign * lim, color="gray", ls=style, lw=0.8, label=name if sign > 0 else None)
    ax.set_xlim(-1.2 * ADEQUATE_M, 1.2 * ADEQUATE_M)
    ax.set_ylabel("path x (m)")
    ax.set_title(f"{title}: trajectory in the MIL-HDBK-1797 corridors")
    ax.legend(fontsize=8)
    span = max(0.05, 1.2 * float(max(np.abs(ts["y_m"]).max(), np.abs(ts["nose_y_m"]).max())))
    zoom.set_xlim(-span, span)
    zoom.set_title("lateral offset, zoomed")
    paths.append(save(fig, out_dir / "trajectory.png"))

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)  # Figures 5.6-5.8
    panel(axes[0], t, [(ts["psi_deg"], "psi", "-")], "heading psi (deg)")
    panel(axes[1], t, [(ts["delta_r_deg"], "actual", "-"), (ts["delta_r_cmd_deg"], "command", "--")], "rudder (deg)")
    panel(axes[2], t, [(ts["delta_s_deg"], "actual", "-"), (ts["delta_s_cmd_deg"], "command", "--")], "steering (deg)")
    axes[0].set_title(f"{title}: heading and directional commands")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "heading_commands.png"))

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)  # Figures 5.9-5.10
    panel(axes[0], t, [(ts["p_brake_left_bar"], "left", "-"), (ts["p_brake_right_bar"], "right", "--")],
           "chamber pressure (bar)")
    panel(axes[1], t, [(ts["torque_left_nm"], "left", "-"), (ts["torque_right_nm"], "right", "--")],
           "brake torque (N m)")
    axes[0].set_title(f"{title}: brakes")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "brakes.png"))

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)  # Figures 5.11-5.12
    r = WHEEL_RADIUS_M
    panel(axes[0], t, [(ts["v_mps"], "aircraft", "-"), (ts["omega_left_rad_s"] * r, "left wheel R_r w", "--"),
                        (ts["omega_right_rad_s"] * r, "right wheel R_r w", ":"),
                        (ts["omega_nose_rad_s"] * r, "nose wheel R_r w", "-.")],
           "speed (m/s)\n(wheels at the unloaded R_r = 0.275 m)")
    panel(axes[1], t, [(ts["slip_left"], "left", "-"), (ts["slip_right"], "right", "--")], "slip ratio")
    axes[1].set_ylim(-0.05, 1.05)
    axes[0].set_title(f"{title}: speeds and slip ratios")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "speeds_slip.png"))

    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)  # Figures 5.13-5.16
    panel(axes[0], t, [(ts["fz_left_kn"], "left main", "-"), (ts["fz_right_kn"], "right main", "--"),
                        (ts["fz_nose_kn"], "nose", ":")], "vertical load (kN)")
    panel(axes[1], t, [(ts["phi_deg"], "phi", "-")], "roll Phi (deg)")
    panel(axes[2], t, [(ts["theta_deg"], "theta", "-")], "pitch Theta (deg)")
    axes[0].set_title(f"{title}: vertical loads and attitude")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "loads_attitude.png"))

    if np.any(ts["gust_mps"] != 0):
        fig, ax = plt.subplots(figsize=(10, 3))  # Figure 5.2
        panel(ax, t, [(ts["gust_mps"], "gust", "-")], "lateral gust (m/s)")
        ax.set_xlabel("t (s)")
        ax.set_title(f"{title}: gust")
        paths.append(save(fig, out_dir / "gust.png"))
    return paths
