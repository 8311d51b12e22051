"""``hil analyze spin``: the four autopilots of seed 002 as LTI systems at constant roll rate.

For an airframe (the inputs of :data:`INPUTS`, SI units, defaults from
:mod:`plant_sim.spin.params`) and a gain set (``gains=document`` the printed gains, or
``design`` the LQR designs for that airframe, :mod:`tools.spin.design`), reports the gains, the
bandwidths (natural frequency of the design model's pole pair, and -3 dB of ``A/A_c`` of the
non-rolling loop with the CAS), and per topology the
lowest roll rate at which it goes unstable (continuous, and sampled at 1 kHz with the body ZOH;
None if stable up to 150 Hz) and, at each requested roll rate, the continuous ``max Re(lambda)``,
the sampled growth rate, the smallest damping ratio and the 1 kHz DC response (in-plane,
out-of-plane; None where unstable). All from :mod:`tools.spin.lti`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from plant_sim.spin.params import DEFAULT, SpinSettings
from tools.spin import lti
from tools.spin.design import gains as gain_set
from tools.spin.design import pitch_plant
from tools.spin.gains import TOPOLOGIES

#: input key -> (settings field path, unit)
INPUTS = {
    "U_mps": ("vehicle.U_mps", "m/s"), "Ixx_kgm2": ("vehicle.Ixx_kgm2", "kg m^2"),
    "actuator_hz": ("actuator.bw_hz", "Hz"), "m_kg": ("vehicle.m_kg", "kg"),
    "I_kgm2": ("vehicle.I_kgm2", "kg m^2"), "Z_alpha_n_rad": ("vehicle.Z_alpha_n_rad", "N/rad"),
    "M_alpha_nm_rad": ("vehicle.M_alpha_nm_rad", "N m/rad"),
    "M_delta_nm_rad": ("vehicle.M_delta_nm_rad", "N m/rad"),
}
DEFAULT_ROLL_HZ = (0.0, 0.2, 2.0, 10.0, 20.0, 50.0)
GAIN_CHOICES = ("document", "design")


def settings_for(values: dict[str, float]) -> SpinSettings:
    """The settings tree with the given ``INPUTS`` keys changed."""
    return DEFAULT.with_(**{INPUTS[k][0]: float(v) for k, v in values.items()})


def bandwidth_hz(s: SpinSettings, g, topology: str) -> float:
    """-3 dB frequency (Hz) of ``|A/A_c|`` of the continuous loop at the settings' roll rate
    (relative to its DC gain), found on a log grid and refined by bisection."""
    m = lti.complex_continuous(s, g, topology)
    n = m.A.shape[0]

    def mag(f):
        w = 2j * math.pi * f
        return abs((m.C @ np.linalg.solve(w * np.eye(n) - m.A, m.B)).item())

    dc = mag(0.0)
    grid = np.logspace(-2, 2, 400)
    above = [f for f in grid if mag(f) < dc / math.sqrt(2.0)]
    if not above:
        return math.inf
    hi = above[0]
    lo = grid[max(0, int(np.searchsorted(grid, hi)) - 1)]
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mag(mid) >= dc / math.sqrt(2.0) else (lo, mid)
    return float(0.5 * (lo + hi))


def design_model_hz(v, g) -> dict[str, float]:
    """Natural frequency (Hz) of the complex closed-loop pole pair of each design model: the
    non-rolling pitch plant ``(alpha, q)`` without the CAS (:func:`tools.spin.design.pitch_plant`)
    under the two-loop ``delta = -K_A A + K_q q`` and the three-loop
    ``xi' = -K_IA A + K_theta q, delta = xi + K_q q`` (the document's "bandwidth")."""
    a, b, c, ca = pitch_plant(v)
    two = np.array([[a, 1.0], [b - c * g.K_A * ca, c * g.K_q2]])
    three = np.array([[a, 1.0, 0.0], [b, c * g.K_q3, c], [-g.K_IA * ca, g.K_theta, 0.0]])
    out = {}
    for name, m in (("two_loop", two), ("three_loop", three)):
        ev = np.linalg.eigvals(m)
        pair = ev[np.abs(ev.imag) > 1e-9]
        out[name] = float(np.abs(pair[0]) / (2 * math.pi)) if pair.size else math.nan
    return out


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def analyze(values: dict[str, float] | None = None, roll_hz: tuple[float, ...] = DEFAULT_ROLL_HZ,
            gains: str = "document") -> dict:
    """The JSON object of ``hil analyze spin`` (see the module docstring)."""
    s = settings_for(values or {})
    v = s.vehicle
    g = gain_set(gains, v)
    still = s.with_(**{"vehicle.roll_hz": 0.0})
    out = {
        "airframe": {"m_kg": v.m_kg, "I_kgm2": v.I_kgm2, "Ixx_kgm2": v.Ixx_kgm2, "U_mps": v.U_mps,
                     "Z_alpha_n_rad": v.Z_alpha_n_rad, "M_alpha_nm_rad": v.M_alpha_nm_rad,
                     "M_delta_nm_rad": v.M_delta_nm_rad, "actuator_hz": s.actuator.bw_hz},
        "gains": {"source": gains,
                  "two_loop": {"K_A": g.K_A, "K_q": g.K_q2, "K_SS": g.K_SS2},
                  "three_loop": {"K_IA": g.K_IA, "K_theta": g.K_theta, "K_q": g.K_q3, "K_SS": g.K_SS3}},
        "bandwidth_hz": design_model_hz(v, g),
        "bandwidth_3db_hz": {"two_loop": bandwidth_hz(still, g, "2R"), "three_loop": bandwidth_hz(still, g, "3R")},
        "topologies": {},
    }
    for top in TOPOLOGIES:
        if top == "2R":  # the same LTI matrices as 2B (tools.spin.lti, tested)
            out["topologies"]["2R"] = out["topologies"]["2B"]
            continue
        rows = []
        for hz in roll_hz:
            sh = replace(s, vehicle=replace(v, roll_hz=float(hz)))
            growth = lti.discrete_growth_rate(sh, g, top)
            T = lti.dc_gain(sh, g, top, True) if growth < 0 else None
            rows.append({"roll_hz": float(hz), "max_real_per_s": _num(lti.max_real_part(sh, g, top)),
                         "growth_1khz_per_s": _num(growth), "zeta_min": _num(lti.zeta_min(sh, g, top)),
                         "dc_inplane": None if T is None else T.real,
                         "dc_outofplane": None if T is None else T.imag})
        out["topologies"][top] = {"onset_hz_continuous": lti.onset_roll_hz(s, g, top, False),
                                  "onset_hz_1khz": lti.onset_roll_hz(s, g, top, True), "at": rows}
    return out


def text(report: dict) -> str:
    """The readable view of :func:`analyze`."""
    a, g = report["airframe"], report["gains"]
    fmt = lambda x: "none<=150" if x is None else f"{x:.2f}"  # noqa: E731
    lines = ["Autopilots of a spinning symmetric airframe (seed 002): LTI at constant roll rate",
             "airframe: " + ", ".join(f"{k}={val:g}" for k, val in a.items()),
             f"gains ({g['source']}): two-loop " + ", ".join(f"{k}={val:.5g}" for k, val in g["two_loop"].items())
             + "; three-loop " + ", ".join(f"{k}={val:.5g}" for k, val in g["three_loop"].items()),
             f"bandwidth (design-model pole pair): two-loop {report['bandwidth_hz']['two_loop']:.3f} Hz, "
             f"three-loop {report['bandwidth_hz']['three_loop']:.3f} Hz (document ~2.0, ~1.8); -3 dB of A/A_c "
             f"with the CAS: {report['bandwidth_3db_hz']['two_loop']:.3f}, {report['bandwidth_3db_hz']['three_loop']:.3f} Hz",
             "",
             "topology  onset (continuous)  onset (1 kHz)   roll Hz   max Re /s  growth 1kHz /s  zeta_min  "
             "DC in-plane  DC out-of-plane"]
    for top, r in report["topologies"].items():
        first = True
        for row in r["at"]:
            head = f"{top:8s}  {fmt(r['onset_hz_continuous']):>18s}  {fmt(r['onset_hz_1khz']):>13s}" if first \
                else " " * 43
            first = False
            dc = ("unstable", "") if row["dc_inplane"] is None else (f"{row['dc_inplane']:.4f}",
                                                                     f"{row['dc_outofplane']:+.4f}")
            lines.append(f"{head}  {row['roll_hz']:7g}  {row['max_real_per_s']:+10.3f}  "
                         f"{row['growth_1khz_per_s']:+14.3f}  {row['zeta_min']:8.3f}  {dc[0]:>11s}  {dc[1]:>15s}")
    return "\n".join(lines)


def plot_locus(report_values: dict, gains: str, path: str, hz_max: float = 60.0) -> None:
    """max Re(lambda) (continuous) and the 1 kHz growth rate against roll rate, four topologies."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = settings_for(report_values)
    g = gain_set(gains, s.vehicle)
    hz = np.linspace(0.0, hz_max, 121)
    fig, ax = plt.subplots(figsize=(9, 5))
    for top, style in (("2B", "-"), ("3B", "--"), ("3R", "-.")):
        cont, disc = [], []
        for f in hz:
            sh = s.with_(**{"vehicle.roll_hz": float(f)})
            cont.append(lti.max_real_part(sh, g, top))
            disc.append(lti.discrete_growth_rate(sh, g, top))
        label = "2B = 2R" if top == "2B" else top
        line, = ax.plot(hz, cont, style, label=f"{label} continuous")
        ax.plot(hz, disc, style, color=line.get_color(), alpha=0.5, lw=2.5, label=f"{label} 1 kHz")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("roll rate (Hz)")
    ax.set_ylabel("max Re(lambda) (1/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"stability against roll rate (Ixx {s.vehicle.Ixx_kgm2:g} kg m^2, CAS {s.actuator.bw_hz:g} Hz)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_dc(report_values: dict, gains: str, path: str, hz_max: float = 60.0) -> None:
    """In-plane and out-of-plane 1 kHz DC gains against roll rate (gaps where unstable)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = settings_for(report_values)
    g = gain_set(gains, s.vehicle)
    hz = np.linspace(0.0, hz_max, 121)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for top in ("2B", "3B", "3R"):
        vals = []
        for f in hz:
            sh = s.with_(**{"vehicle.roll_hz": float(f)})
            vals.append(lti.dc_gain(sh, g, top, True) if not lti.is_unstable(sh, g, top, True) else complex(np.nan, np.nan))
        vals = np.array(vals)
        label = "2B = 2R" if top == "2B" else top
        axes[0].plot(hz, vals.real, label=label)
        axes[1].plot(hz, vals.imag, label=label)
    axes[0].set_ylabel("DC in-plane")
    axes[1].set_ylabel("DC out-of-plane")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    axes[-1].set_xlabel("roll rate (Hz)")
    axes[0].set_title("DC response to an inertial command, 1 kHz")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_fly(report_values: dict, gains: str, roll_hz: float, path: str, duration_s: float = 2.0,
             command_g: float = 0.5) -> None:
    """The four fixed-point autopilots flown on the nonlinear plant (:func:`tools.spin.sim.run`,
    in process, 1 kHz) at one roll rate: in-plane and out-of-plane response overlaid."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tools.spin.sim import run

    s = settings_for(report_values).with_(**{"vehicle.roll_hz": float(roll_hz)})
    g = gain_set(gains, s.vehicle)
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for top in TOPOLOGIES:
        r = run(s, top, g, command_g=1j * command_g, duration_s=duration_s,
                stop_above_g=20.0 * command_g, stop_above_fin_rad=1.5)
        axes[0].plot(r.t, r.ratio.real, lw=0.9, label=top)
        axes[1].plot(r.t, r.ratio.imag, lw=0.9, label=top)
    axes[0].set_ylabel("in-plane A / A_c")
    axes[1].set_ylabel("out-of-plane A / A_c")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title(f"four autopilots at {roll_hz:g} Hz roll (Ixx {s.vehicle.Ixx_kgm2:g} kg m^2), "
                      f"{command_g:g} G along inertial z")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
