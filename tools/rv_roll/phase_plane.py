"""Thrust-roll-rate phase plane of the RV roll control loop (seed 000, eq 38, Figures 18-21).

The loop with thruster lag and constant q' (eqs 2 and 35, the ``N_th y0 theta sin(phi)``
term averaged out as in the document):

    Ix p' = 2 rm f + A_s,    A_s = -N_th y0 alpha_t     (A_s > 0 for spin-up, alpha_t < 0)
    tau f' + f = F0 u(t - TD)

with the three-level switching function of Figure 15b on p: from u = 0, u = -1 when p rises
to pd and u = +1 when p falls to pa; from u = -1, u = 0 when p falls to pc; from u = +1,
u = 0 when p rises to pb. Between switchings the system is linear, so each segment is solved
in closed form and the switching instants are found by root bracketing (no step-size error);
the total dead time TD delays the applied u behind the switching command.

The isocline field is eq 38, ``df/dp = Ix (u F0 - f) / (tau (2 rm f - N_th y0 alpha_t))``,
drawn for the thrusters-off branch (filled arrows, as the document's closed arrows) and for
the thrusters-on branches (open arrows). The analytic limit cycle is the simulated cycle after
the start-up transient; :func:`cycle_times` measures its on and off times (command to
command), to be compared with eqs 40/41 and 42-44.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from scipy.optimize import brentq

from tools.rv_roll import analysis as ra


@dataclass(frozen=True)
class LoopParams:
    """Constant-q' loop parameters in the document's units (see the module docstring)."""
    ix: float
    rm: float
    f0: float
    tau: float
    a_s: float  # signed aerodynamic roll torque -N_th y0 alpha_t [lb ft]
    pa: float
    pb: float
    pc: float
    pd: float
    td: float = 0.0

    @property
    def a(self) -> float:
        return abs(self.a_s)


def loop_params(params: Mapping[str, float]) -> LoopParams:
    """Build :class:`LoopParams` from calculator inputs (the keys of ``hil analyze roll
    --set``); needs q_psf, y0_ft, alpha_t and F0_lbf. Raises ``ra.RollInputError``."""
    v = ra.resolve_inputs(params)
    lacking = [k for k in ("q_psf", "y0_ft", "alpha_t_rad", "F0_lbf") if v[k] is None]
    if lacking:
        names = ["alpha_t_deg" if k == "alpha_t_rad" else k for k in lacking]
        raise ra.RollInputError("the phase plane needs " + ", ".join(names))
    n = ra.normal_force_slope(v["CN_theta_per_rad"], v["S_ft2"], v["q_psf"])
    return LoopParams(ix=v["Ix_slugft2"], rm=v["rm_ft"], f0=v["F0_lbf"], tau=v["tau_s"],
                      a_s=ra.dc_roll_torque(n, v["y0_ft"], v["alpha_t_rad"]),
                      pa=v["pa"], pb=v["pb"], pc=v["pc"], pd=v["pd"], td=v["TD_s"])


def isocline_slope(p: np.ndarray | float, f: np.ndarray | float, u: int,
                   lp: LoopParams) -> np.ndarray | float:
    """Eq 38: ``df/dp = Ix (u F0 - f) / (tau (2 rm f + A_s))`` [lbf per rad/s] (``p``
    enters only through the branch u)."""
    del p
    return lp.ix * (u * lp.f0 - np.asarray(f)) / (lp.tau * (2.0 * lp.rm * np.asarray(f)
                                                            + lp.a_s))


def _state_at(lp: LoopParams, p0: float, f0: float, u: int, s: np.ndarray | float):
    """Closed-form solution of a constant-u segment after time ``s`` from (p0, f0)."""
    e = np.exp(-np.asarray(s) / lp.tau)
    fu = u * lp.f0
    f = fu + (f0 - fu) * e
    p = p0 + ((2.0 * lp.rm * fu + lp.a_s) * s + 2.0 * lp.rm * (f0 - fu) * lp.tau * (1 - e)) / lp.ix
    return p, f


def _next_command(sw: int, lp: LoopParams) -> tuple[tuple[float, int, int], ...]:
    """(level, crossing direction, new command) pairs watched in switching state ``sw``."""
    if sw == 0:
        return ((lp.pd, +1, -1), (lp.pa, -1, +1))
    if sw == -1:
        return ((lp.pc, -1, 0),)
    return ((lp.pb, +1, 0),)


@dataclass
class Trajectory:
    """Simulated loop: samples ``t`` [s], ``p`` [rad/s], ``f`` [lbf], applied ``u``; and
    ``commands``, the switching-function changes as (time, new command, p)."""
    t: np.ndarray
    p: np.ndarray
    f: np.ndarray
    u: np.ndarray
    commands: list[tuple[float, int, float]]


def simulate(lp: LoopParams, t_end: float, p0: float | None = None, f0: float = 0.0,
             dt_out: float = 1e-3, max_commands: int = 10_000) -> Trajectory:
    """Integrate the switched loop from (p0, f0), switch state 0, for ``t_end`` seconds.

    ``p0`` defaults to pc for spin-up (A_s >= 0) and pb for roll reversal: the start of an
    off phase inside the band. Switching instants are bracketed on a grid of ``dt_out`` and
    refined with brentq to 1e-12 s.
    """
    if p0 is None:
        p0 = lp.pc if lp.a_s >= 0 else lp.pb
    t, p, f = 0.0, float(p0), float(f0)
    sw = 0           # switching-function command
    u = 0            # applied (TD later)
    pending: list[tuple[float, int]] = []
    ts, ps, fs, us = [t], [p], [f], [u]
    commands: list[tuple[float, int, float]] = []
    while t < t_end and len(commands) < max_commands:
        horizon = min(t_end, pending[0][0]) if pending else t_end
        span = horizon - t
        n = max(int(math.ceil(span / dt_out)), 1)
        s_grid = np.linspace(0.0, span, n + 1)
        p_grid, f_grid = _state_at(lp, p, f, u, s_grid)
        hit_s, hit_cmd = None, None
        for level, direction, cmd in _next_command(sw, lp):
            crossed = (p_grid - level) * direction >= 0
            crossed[0] = False  # a crossing needs time to pass
            idx = np.flatnonzero(crossed)
            if idx.size:
                i = idx[0]
                def g(s, level=level):
                    return float(_state_at(lp, p, f, u, s)[0]) - level
                lo = s_grid[i - 1]
                s_hit = brentq(g, lo, s_grid[i], xtol=1e-12) if g(lo) * g(s_grid[i]) < 0 \
                    else s_grid[i]
                if hit_s is None or s_hit < hit_s:
                    hit_s, hit_cmd = s_hit, cmd
        s_end = hit_s if hit_s is not None else span
        keep = s_grid < s_end
        ts.extend(t + s_grid[keep][1:])
        ps.extend(p_grid[keep][1:])
        fs.extend(f_grid[keep][1:])
        us.extend([u] * (int(keep.sum()) - 1))
        p_new, f_new = _state_at(lp, p, f, u, s_end)
        t, p, f = t + s_end, float(p_new), float(f_new)
        if hit_s is not None:
            sw = hit_cmd
            commands.append((t, sw, p))
            if lp.td > 0:
                pending.append((t + lp.td, sw))
            else:
                u = sw
        elif pending and t >= pending[0][0]:
            u = pending.pop(0)[1]
        ts.append(t)
        ps.append(p)
        fs.append(f)
        us.append(u)
    return Trajectory(np.array(ts), np.array(ps), np.array(fs), np.array(us), commands)


def limit_cycle(lp: LoopParams, n_commands: int = 24, t_max: float = 120.0) -> Trajectory:
    """Simulate until ``n_commands`` switching commands (about n/2 cycles) or ``t_max``:
    the last cycles are the analytic limit cycle."""
    t_guess = 2.0 * (ra.off_time_lag(lp.ix, lp.pc, lp.pd, 2 * lp.rm * lp.f0, lp.a, lp.tau)
                     if lp.a > 0 else t_max)
    t_end = min(t_max, max(1.0, n_commands * min(t_guess, t_max)))
    return simulate(lp, t_end=t_end, max_commands=n_commands)


def cycle_times(traj: Trajectory, on_command: int = -1) -> tuple[float, float]:
    """(T_on, T_off) [s] of the last complete cycle: from a switching command to
    ``on_command`` (-1 at pd for spin-up, +1 at pa for roll reversal) to the next 0 command,
    and from that 0 command to the next ``on_command``. Raises ValueError when fewer than
    two cycles were simulated."""
    cmds = traj.commands
    ons = [i for i, c in enumerate(cmds) if c[1] == on_command]
    for k in range(len(ons) - 1, 0, -1):
        i0, i1 = ons[k - 1], ons[k]
        offs = [j for j in range(i0 + 1, i1) if cmds[j][1] == 0]
        if len(offs) == 1 and i1 - i0 == 2:
            j = offs[0]
            return cmds[j][0] - cmds[i0][0], cmds[i1][0] - cmds[j][0]
    raise ValueError("no complete on/off cycle in the trajectory")


def plot_phase_plane(params: Mapping[str, float], out_png: str | Path,
                     trajectory: Sequence[np.ndarray] | None = None,
                     title: str | None = None,
                     note: str | None = None) -> dict[str, float | None]:
    """Write the f-versus-p phase plane of ``params`` (calculator inputs, e.g.
    ``{"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1, "F0_lbf": 10}``) to ``out_png``.

    Draws the eq 38 isocline field (filled arrows: thrusters off; open arrows: on), the
    switching levels pa..pd, the zero-acceleration line ``2 rm f = -A_s``, the analytic limit
    cycle and, if given, ``trajectory = (p_rad_s, f_lbf)`` from a bench run; ``note`` is a
    line added under the title (e.g. which part of a run the trajectory is). Returns a
    summary: the cycle's ``T_on_s``/``T_off_s`` (None if no regular cycle), eq 41/44
    predictions, and whether the cycle spans the whole band (undesirable, Figure 21).
    Raises ``ra.RollInputError`` for bad parameters.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    lp = loop_params(params)
    traj = limit_cycle(lp)
    on_cmd = -1 if lp.a_s >= 0 else +1
    try:
        t_on, t_off = cycle_times(traj, on_cmd)
    except ValueError:
        t_on = t_off = None
    l0 = 2.0 * lp.rm * lp.f0
    wrong = +1 if on_cmd == -1 else -1
    undesirable = any(c[1] == wrong for c in traj.commands)
    summary = {
        "T_on_s": t_on, "T_off_s": t_off,
        "T_on_eq41_s": ra.on_time_lag(lp.ix, lp.pc, lp.pd, l0, lp.a),
        "T_off_eq44_s": ra.off_time_lag(lp.ix, lp.pc, lp.pd, l0, lp.a, lp.tau),
        "undesirable": undesirable,
    }

    # The settled part of the cycle: the last few commands.
    if len(traj.commands) >= 6:
        t0 = traj.commands[-5][0]
    else:
        t0 = traj.t[0]
    sel = traj.t >= t0
    cyc_p, cyc_f = traj.p[sel], traj.f[sel]

    p_lo = min(lp.pa, float(cyc_p.min()))
    p_hi = max(lp.pd, float(cyc_p.max()))
    margin = 0.15 * (p_hi - p_lo)
    p_lo, p_hi = p_lo - margin, p_hi + margin
    both = undesirable or (trajectory is not None and np.any(np.asarray(trajectory[1]) *
                                                             on_cmd < 0))
    f_lo, f_hi = (-1.1 * lp.f0, 1.1 * lp.f0) if both else \
        ((-1.1 * lp.f0, 0.15 * lp.f0) if on_cmd == -1 else (-0.15 * lp.f0, 1.1 * lp.f0))

    fig = Figure(figsize=(9, 6), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    pg, fg = np.meshgrid(np.linspace(p_lo, p_hi, 25), np.linspace(f_lo, f_hi, 17))
    sx, sy = (p_hi - p_lo), (f_hi - f_lo)

    def field(u: int, mask_fn, shift: float = 0.0, **style) -> None:
        # thrusters-on arrows sit half a cell off the thrusters-off ones so both show
        px = pg + shift * sx / 24.0
        fy = fg + shift * sy / 16.0
        mask = mask_fn(px)
        dp = (2.0 * lp.rm * fy + lp.a_s) / lp.ix        # p'
        df = (u * lp.f0 - fy) / lp.tau                  # f'; df/dp is eq 38
        vx, vy = dp / sx, df / sy
        norm = np.hypot(vx, vy)
        norm[norm == 0] = 1.0
        ax.quiver(px[mask], fy[mask], (vx / norm)[mask], (vy / norm)[mask], angles="xy",
                  pivot="mid", scale=40, width=0.0025, headwidth=4, **style)

    ax.set_xlim(p_lo, p_hi)
    ax.set_ylim(f_lo, f_hi)
    field(0, lambda x: (x > lp.pa) & (x < lp.pd), color="0.25",
          label="u = 0 (thrusters off)")
    on_dirs = (-1, +1) if both else (on_cmd,)
    for u in on_dirs:
        field(u, (lambda x: x > lp.pc) if u == -1 else (lambda x: x < lp.pb), shift=0.5,
              facecolor="white", edgecolor="tab:blue" if u == -1 else "tab:red",
              linewidth=0.6, label=f"u = {u:+d} (thrusters on)")
    for name, level in (("pa", lp.pa), ("pb", lp.pb), ("pc", lp.pc), ("pd", lp.pd)):
        ax.axvline(level, color="0.6", linestyle=":", linewidth=1)
        ax.text(level, f_hi, f" {name}", va="top", ha="left", fontsize=8, color="0.3")
    f_zero = -lp.a_s / (2.0 * lp.rm)
    if f_lo < f_zero < f_hi:
        ax.axhline(f_zero, color="tab:green", linestyle="--", linewidth=1,
                   label="p' = 0 (2 rm f = -A_s)")
    ax.plot(cyc_p, cyc_f, color="black", linewidth=2.0, label="analytic limit cycle")
    if trajectory is not None:
        tp, tf = (np.asarray(x, dtype=float) for x in trajectory)
        ax.plot(tp, tf, color="tab:orange", linewidth=1.0, alpha=0.9, label="trajectory")
    ax.set_xlabel("roll rate p [rad/s]")
    ax.set_ylabel("thrust f [lbf]")
    v = ra.resolve_inputs(params)
    timing = (f"cycle T_on = {t_on:.3f} s (eq 41: {summary['T_on_eq41_s']:.3f}), "
              f"T_off = {t_off:.3f} s (eq 44: {summary['T_off_eq44_s']:.3f})"
              if t_on is not None else "undesirable limit cycle (eq 54)" if undesirable
              else "no regular cycle")
    ax.set_title(title or (f"Phase plane, eq 38: q' = {v['q_psf']:.0f} lb/ft², "
                           f"F0 = {lp.f0:g} lb, y0 = {v['y0_ft']:g} ft, "
                           f"alpha_t = {math.degrees(v['alpha_t_rad']):g}°, "
                           f"tau = {lp.tau:g} s\n{timing}")
                 + (f"\n{note}" if note else ""), fontsize=9)
    ax.legend(loc="lower left" if on_cmd == -1 else "upper left", fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(str(out_png))
    return summary
