"""PNG plots of a roll-control run: roll rate in its band beside the coning rate, thrust and
q', the thrust / roll-rate phase plane, and the pitch response.

``phase_plane.png`` overlays the run's (p, f) trajectory on the eq-38 isoclines and the
analytic limit cycle of :mod:`tools.rv_roll.phase_plane` at one q': the run's own for constant-q'
runs (the whole run), the peak q' for entry runs (the trajectory over the window where q' is
within 3 % of its peak, about +-1 s around it). ``phase_plane_full.png`` is the whole run's
(p, f) path. Runs without a cycle to draw (no thrust, no lag, no asymmetry) get the plain
path as ``phase_plane.png``.
"""

from __future__ import annotations

import warnings

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tools.plotting import save  # noqa: E402


def run_plots(ts: dict, settings: dict, out_dir: Path, title: str) -> list[Path]:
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
    paths.append(save(fig, out_dir / "roll_rate.png"))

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
    paths.append(save(fig, out_dir / "thrust.png"))

    fig, ax = plt.subplots(figsize=(7, 5.5))
    ax.plot(p, ts["thrust_lbf"], lw=0.5)
    for value in band:
        ax.axvline(value, color="tab:red", lw=0.5, alpha=0.6)
    ax.set_xlabel("p (rad/s)")
    ax.set_ylabel("f (lbf)")
    ax.set_title(f"{title}: f-p phase plane, whole run")
    ax.grid(alpha=0.3)
    full = save(fig, out_dir / "phase_plane_full.png")
    paths.append(full)
    paths.append(_overlay_phase_plane(ts, settings, out_dir / "phase_plane.png", title, full))

    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.plot(t, np.degrees(ts["theta_rad"]), lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("theta (deg)")
    ax.set_title(f"{title}: pitch (angle of attack) response")
    ax.grid(alpha=0.3)
    paths.append(save(fig, out_dir / "pitch.png"))
    return paths


PEAK_WINDOW = 0.97  # entry runs: overlay the samples where q' >= 97 % of its peak


def phase_plane_inputs(ts: dict, settings: dict):
    """(calculator inputs, (p rad/s, f lbf) trajectory, note) for the overlay, or None when
    the run has no limit cycle to draw (F0 = 0, tau = 0, y0 = 0 or alpha_t = 0).

    q' is ``env.q_psf`` for constant-q' runs (trajectory: the whole run) and the peak of the
    logged q' otherwise (trajectory: the samples with q' >= ``PEAK_WINDOW`` of the peak).
    The total dead time T_D is the valve, switching and sensor dead times added."""
    y0, alpha = settings["vehicle.y0_ft"], settings["vehicle.alpha_t_rad"]
    f0, tau = settings["thruster.F0_lbf"], settings["thruster.tau_s"]
    if f0 <= 0 or tau <= 0 or y0 == 0 or alpha == 0:
        return None
    q = ts["q_psf"]
    if settings.get("env.profile") == "constant":
        q_rep = float(settings["env.q_psf"])
        sel = np.ones(len(q), dtype=bool)
        note = f"trajectory: the whole run at q' = {q_rep:.0f} lb/ft²"
    else:
        q_rep = float(np.max(q))
        sel = q >= PEAK_WINDOW * q_rep
        t = ts["t_s"][sel]
        note = (f"trajectory: t = {t[0]:.2f}..{t[-1]:.2f} s, where q' is within "
                f"{100 * (1 - PEAK_WINDOW):.0f} % of its peak {q_rep:.0f} lb/ft²")
    td = (settings.get("thruster.dead_time_s", 0.0) + settings.get("sensor.delay_s", 0.0)
          + settings.get("control.switch_dead_time_s", 0.0))
    params = {
        "q_psf": q_rep, "y0_ft": abs(y0), "alpha_t_rad": alpha * (1 if y0 > 0 else -1),
        "F0_lbf": f0, "rm_ft": settings["thruster.rm_ft"], "tau_s": tau, "TD_s": td,
        "Ix_slugft2": settings["vehicle.Ix_slugft2"], "S_ft2": settings["vehicle.S_ft2"],
        "CN_theta_per_rad": settings["vehicle.CN_theta_per_rad"],
        **{k: settings[f"control.{k}"] for k in ("pa", "pb", "pc", "pd")},
    }
    return params, (ts["p_rad_s"][sel], ts["thrust_lbf"][sel]), note


def _overlay_phase_plane(ts: dict, settings: dict, path: Path, title: str, plain: Path) -> Path:
    """``phase_plane.png``: the overlay, or a copy of the plain path when there is no cycle
    (or the calculator refuses the run's parameters)."""
    from tools.rv_roll import phase_plane
    from tools.rv_roll.analysis import RollInputError

    inputs = phase_plane_inputs(ts, settings)
    if inputs is not None:
        params, traj, note = inputs
        try:
            phase_plane.plot_phase_plane(params, path, trajectory=traj, note=f"{title}: {note}")
            return path
        except (RollInputError, ValueError) as exc:
            why = f"the eq-38 overlay was refused ({exc})"
    else:
        why = "the run has no limit cycle to overlay"
    warnings.warn(f"{path.name}: {why}; it shows the plain phase path instead", RuntimeWarning)
    path.write_bytes(plain.read_bytes())
    return path


def save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
