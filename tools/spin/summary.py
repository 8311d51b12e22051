"""Figures of merit of a spinning-airframe run (seed 002), from its truth log, beside the LTI prediction.

The response is the truth acceleration in the roll-stabilized (inertial) frame as the complex
ratio ``T(t) = (A_y + i A_z) / (i A_c)`` to the command ``A_c`` along inertial z (the form of
:mod:`tools.spin.lti`): **in-plane** ``Re T`` (along the command), **out-of-plane** ``Im T``.

* ``final_inplane_frac`` / ``final_outofplane_frac``: means of ``Re T`` / ``Im T`` over the
  final window (the last :data:`FINAL_FRACTION` of the run); ``ripple_pp_frac``: peak-to-peak
  of ``Re T`` there, ``ripple_freq_hz`` its dominant frequency (FFT of the de-meaned window,
  None below :data:`RIPPLE_FLOOR`).
* ``max_outofplane_frac``: largest ``|Im T|`` after the command; ``overshoot_frac``: largest
  ``Re T`` less 1; ``rise_time_s``: from the command to ``Re T`` >= 0.9 (None if never);
  ``max_fin_deg``: largest body fin deflection ``|dP + i dY|`` (actuator position).
* ``diverged``: ``|T|`` exceeds :data:`DIVERGED_RATIO` at some time. ``growth_rate_per_s``:
  least-squares slope of ``ln|T - T_ref|`` (the error envelope; ``T_ref`` = the LTI loop's
  equilibrium ``(I - A)^-1 B`` when diverged, which exists for an unstable loop too, the final
  mean otherwise) over the second half of the samples from the command to the end of the linear
  range (``|A|`` below :data:`LINEAR_G` of the run's aerodynamics, body rates below
  :data:`LINEAR_RATE`, fins below :data:`LINEAR_FIN_DEG`) where the envelope is above :data:`ENVELOPE_FLOOR`: the growth (or
  decay) rate of the slowest mode.
* ``lti_max_real_per_s``: the growth rate of the sampled (1 kHz, body ZOH) linear closed loop
  for the same settings (``ln(spectral radius) / T``), ``lti_dc_inplane`` / ``lti_dc_outofplane``
  its DC response (None where it is unstable), and ``lti_stable``; ``agrees_with_lti``: stable
  prediction -> not diverged and both final fractions within :data:`DC_TOL` of the DC
  prediction; unstable -> diverged with the growth rate within :data:`GROWTH_TOL` of it.
"""

from __future__ import annotations

import math

import numpy as np

from plant_sim.spin.params import from_values
from tools.spin import lti
from tools.spin.design import GAIN_SOURCES, gains

TOPOLOGIES = ("2B", "2R", "3B", "3R")
FINAL_FRACTION = 0.25
RIPPLE_FLOOR = 1e-5
DIVERGED_RATIO = 3.0
LINEAR_FIN_DEG = 40.0   # fins well inside the 90 deg limit
#: end of the growth fit, G: atan(x) within 0.8 % of x for alpha < 0.16 rad (1.5 G on the default
#: airframe). With linear aero the loop is linear further out, but a longer window lets a second
#: growing mode into the fit (3R above ~50 Hz read up to 100 % low with 12 G): 1.5 G for both
LINEAR_G = {"atan": 1.5, "linear": 1.5}
LINEAR_RATE = 24.0      # rad/s: 75 % of the rate gyros' +-32 rad/s (IMU_RATE)
ENVELOPE_FLOOR = 2e-3   # above the accelerometer's 2**-11 G quantization at 0.5 G
DC_TOL = 0.01           # fraction of the command; atan aero and the wire quantization, see the scenarios
GROWTH_TOL = 0.10       # issue 13: "the bench diverges with the predicted growth rate (within 10 %)"


def topology_name(settings: dict) -> str:
    return TOPOLOGIES[int(settings["control.topology"])]


def lti_prediction(settings: dict) -> dict:
    """The sampled LTI loop's growth rate and DC response for the run's settings."""
    s = from_values({k: settings[k] for k in settings if k.split(".", 1)[0] in ("vehicle", "actuator")})
    g = gains(GAIN_SOURCES[int(settings["control.gains"])], s.vehicle)
    top = topology_name(settings)
    rate = lti.discrete_growth_rate(s, g, top)
    stable = rate < 0.0
    eq = lti.dc_gain(s, g, top, True)  # the equilibrium, stable or not
    T = eq if stable else None
    return {"lti_max_real_per_s": round(rate, 5), "lti_stable": stable, "lti_equilibrium": eq,
            "lti_dc_inplane": None if T is None else round(T.real, 5),
            "lti_dc_outofplane": None if T is None else round(T.imag, 5)}


def _growth(t, T, ref, a_abs, a_max, w_abs, fin_deg, i0) -> float | None:
    lin = np.flatnonzero((a_abs > a_max) | (w_abs > LINEAR_RATE) | (fin_deg > LINEAR_FIN_DEG))
    i1 = lin[0] if lin.size else len(t)
    env = np.abs(T[i0:i1] - ref)
    keep = np.flatnonzero(env > ENVELOPE_FLOOR)
    if keep.size < 20:
        return None
    keep = keep[keep.size // 2:]
    return float(np.polyfit(t[i0:i1][keep], np.log(env[keep]), 1)[0])


def metrics(ts: dict[str, np.ndarray], settings: dict, fsw_stats: dict | None = None) -> dict:
    t = ts["t_s"]
    dt = float(t[1] - t[0]) if len(t) > 1 else 1e-3
    cmd = float(settings["control.cmd_g"])
    t0 = float(settings["control.cmd_t0_s"])
    a = ts["ay_stab_g"] + 1j * ts["az_stab_g"]
    T = a / (1j * cmd) if cmd else np.zeros_like(a)
    i0 = int(np.searchsorted(t, t0 + 0.05))
    fin_deg = np.hypot(ts["dp_deg"], ts["dy_deg"])
    n_final = max(2, int(round(FINAL_FRACTION * len(t))))
    win = T[-n_final:]
    inpl, outpl = win.real, win.imag
    pp = float(np.ptp(inpl))
    freq = None
    if pp > RIPPLE_FLOOR and n_final >= 8:
        spec = np.abs(np.fft.rfft(inpl - inpl.mean()))
        k = int(np.argmax(spec[1:])) + 1
        freq = round(k / (n_final * dt), 3)
    after = T[int(np.searchsorted(t, t0)):]
    above = np.flatnonzero(after.real >= 0.9)
    diverged = bool(np.any(np.abs(T) > DIVERGED_RATIO))
    pred = lti_prediction(settings)
    ref = pred.pop("lti_equilibrium") if diverged else complex(win.mean())
    growth = _growth(t, T, ref, np.abs(a), LINEAR_G[settings["vehicle.aero"]],
                     np.hypot(ts["q_rad_s"], ts["r_rad_s"]), fin_deg, i0)
    out = {
        "sim_time_s": float(t[-1] + dt),
        "topology": topology_name(settings),
        "roll_hz": float(settings["vehicle.roll_hz"]),
        "cmd_g": cmd,
        "final_inplane_frac": round(float(inpl.mean()), 5),
        "final_outofplane_frac": round(float(outpl.mean()), 5),
        "max_outofplane_frac": round(float(np.abs(after.imag).max()), 5) if after.size else 0.0,
        "overshoot_frac": round(float(after.real.max() - 1.0), 5) if after.size else None,
        "rise_time_s": round(float(above[0] * dt), 4) if above.size else None,
        "ripple_pp_frac": round(pp, 7),
        "ripple_freq_hz": freq,
        "max_fin_deg": round(float(fin_deg.max()), 3),
        "diverged": diverged,
        "growth_rate_per_s": None if growth is None else round(growth, 4),
        "fsw_failsafe_ticks": int(np.count_nonzero(ts["fsw_mode"] == 2)),
    }
    pred.pop("lti_equilibrium", None)
    out.update(pred)
    if out["lti_stable"]:
        agree = (not diverged and abs(out["final_inplane_frac"] - out["lti_dc_inplane"]) <= DC_TOL
                 and abs(out["final_outofplane_frac"] - out["lti_dc_outofplane"]) <= DC_TOL)
    else:
        agree = (diverged and growth is not None
                 and abs(growth - out["lti_max_real_per_s"]) <= GROWTH_TOL * abs(out["lti_max_real_per_s"]))
    out["agrees_with_lti"] = bool(agree)
    return out


def headline(s: dict) -> list[str]:
    """The lines ``hil run`` prints for a spin run."""
    if s["lti_stable"]:
        lti_txt = f"LTI: stable, DC ({s['lti_dc_inplane']:.4f}, {s['lti_dc_outofplane']:+.4f})"
    else:
        lti_txt = f"LTI: UNSTABLE, growth {s['lti_max_real_per_s']:+.3f} /s"
    growth = "-" if s["growth_rate_per_s"] is None else f"{s['growth_rate_per_s']:+.3f} /s"
    return [f"{s['topology']} at {s['roll_hz']:g} Hz roll, {s['cmd_g']:g} G: final in-plane "
            f"{s['final_inplane_frac']:.4f}, out-of-plane {s['final_outofplane_frac']:+.4f} "
            f"(max {s['max_outofplane_frac']:.4f}); {lti_txt}; agrees: {s['agrees_with_lti']}",
            f"overshoot {s['overshoot_frac']}, rise {s['rise_time_s']} s, ripple {s['ripple_pp_frac']:.2e} "
            f"at {s['ripple_freq_hz']} Hz, max fin {s['max_fin_deg']:.2f} deg, diverged {s['diverged']}, "
            f"growth {growth}"]
