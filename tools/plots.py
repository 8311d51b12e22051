"""PNG plots of a roll-control run: roll rate in its band beside the coning rate, thrust and
q', the thrust / roll-rate phase plane, and the pitch response."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def roll_run_plots(ts: dict, settings: dict, out_dir: Path, title: str) -> list[Path]:
    """Write the run's plots into ``out_dir``; returns their paths."""
    t, p = ts["t_s"], ts["p_rad_s"]
    band = [settings[f"control.{k}"] for k in ("pa", "pb", "pc", "pd")]
    paths = []

    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(t, p, lw=0.7, label="roll rate p")
    ax.plot(t, ts["psi_dot_rad_s"], "k--", lw=0.8, label="coning rate psi' (eq 10)")
    ax.plot(t, -ts["psi_dot_rad_s"], "k:", lw=0.8, label="-psi'")
    for value, name in zip(band, ("pa", "pb", "pc", "pd")):
        ax.axhline(value, color="tab:red" if name in ("pa", "pd") else "tab:orange", lw=0.6, alpha=0.7)
        ax.annotate(name, (t[-1], value), fontsize=7, va="center")
    span = max(abs(p).max(), band[-1]) * 1.2
    ax.set_ylim(min(-5.0, p.min() * 1.2), span)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("rad/s")
    ax.set_title(f"{title}: roll rate, switching band and coning rate")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out_dir / "roll_rate.png"))

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    ax1.plot(t, ts["thrust_lbf"], lw=0.7, label="thrust f (per nozzle)")
    ax1.plot(t, ts["u_cmd"] * settings["thruster.F0_lbf"], lw=0.5, alpha=0.5, label="F0 u (command)")
    ax1.set_ylabel("lbf")
    ax1.legend(loc="upper left", fontsize=8)
    ax1.grid(alpha=0.3)
    ax1.set_title(f"{title}: thrust, impulse and dynamic pressure")
    ax2.plot(t, ts["q_psf"] / 1e3, color="tab:green", lw=0.8, label="q' (10^3 lbf/ft^2)")
    ax2.plot(t, ts["impulse_lbf_s"], color="tab:purple", lw=0.8, label="total impulse (lbf s)")
    ax2.set_xlabel("t (s)")
    ax2.legend(loc="upper left", fontsize=8)
    ax2.grid(alpha=0.3)
    paths.append(_save(fig, out_dir / "thrust.png"))

    fig, ax = plt.subplots(figsize=(7, 5.5))
    ax.plot(p, ts["thrust_lbf"], lw=0.5)
    for value in band:
        ax.axvline(value, color="tab:red", lw=0.5, alpha=0.6)
    ax.set_xlabel("p (rad/s)")
    ax.set_ylabel("f (lbf)")
    ax.set_title(f"{title}: f-p phase plane")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out_dir / "phase_plane.png"))

    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.plot(t, np.degrees(ts["theta_rad"]), lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("theta (deg)")
    ax.set_title(f"{title}: pitch (angle of attack) response")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out_dir / "pitch.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
