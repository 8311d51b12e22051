"""PNG plots of a spinning-airframe run, as the document's figures: the inertial acceleration
(A_y against A_z, Figs 4, 8, 16, ...), in-plane and out-of-plane acceleration against time,
the end of the run zoomed (the ripple), and the fins in the roll-stabilized and in the body frame."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tools.plotting import save  # noqa: E402

from tools.spin.summary import FINAL_FRACTION, topology_name  # noqa: E402


def run_plots(ts: dict, settings: dict, out_dir: Path, title: str) -> list[Path]:
    """Write the run's plots into ``out_dir``; returns their paths."""
    t = ts["t_s"]
    top = topology_name(settings)
    label = f"{title} ({top}, {settings['vehicle.roll_hz']:g} Hz roll)"
    cmd = float(settings["control.cmd_g"]) or 1.0
    paths = []

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(ts["ay_stab_g"], ts["az_stab_g"], lw=0.8)
    ax.plot([0.0], [cmd], "k+", ms=12, label="command")
    ax.set_xlabel("inertial A_y (G)")
    ax.set_ylabel("inertial A_z (G)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{label}: inertial acceleration")
    paths.append(save(fig, out_dir / "accel_inertial.png"))

    inpl, outpl = ts["az_stab_g"] / cmd, -ts["ay_stab_g"] / cmd
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    axes[0].plot(t, inpl, lw=0.8)
    axes[0].set_ylabel("in-plane A / A_c")
    axes[1].plot(t, outpl, lw=0.8)
    axes[1].set_ylabel("out-of-plane A / A_c")
    for a in axes:
        a.grid(alpha=0.3)
    axes[0].set_title(f"{label}: acceleration, roll-stabilized frame")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "accel_time.png"))

    n = max(2, int(round(FINAL_FRACTION * len(t))))
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    axes[0].plot(t[-n:], inpl[-n:], lw=0.8)
    axes[0].set_ylabel("in-plane A / A_c")
    axes[1].plot(t[-n:], outpl[-n:], lw=0.8)
    axes[1].set_ylabel("out-of-plane A / A_c")
    for a in axes:
        a.grid(alpha=0.3)
        a.ticklabel_format(axis="y", useOffset=False)
    axes[0].set_title(f"{label}: end of the run (ripple)")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "accel_end_zoom.png"))

    phi = np.radians(ts["phi_deg"])
    body = np.radians(ts["dp_deg"]) + 1j * np.radians(ts["dy_deg"])
    stab = np.exp(1j * phi) * body  # body -> roll-stabilized: (c y - s z, s y + c z)
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    axes[0].plot(t, np.degrees(stab.real), lw=0.8, label="dP^ (pitch)")
    axes[0].plot(t, np.degrees(stab.imag), lw=0.8, ls="--", label="dY^ (yaw)")
    axes[0].set_ylabel("fins, roll-stabilized (deg)")
    axes[1].plot(t, ts["dp_deg"], lw=0.8, label="dP")
    axes[1].plot(t, ts["dy_deg"], lw=0.8, ls="--", label="dY")
    axes[1].set_ylabel("fins, body (deg)")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    axes[0].set_title(f"{label}: fin positions")
    axes[-1].set_xlabel("t (s)")
    paths.append(save(fig, out_dir / "fins.png"))
    return paths
