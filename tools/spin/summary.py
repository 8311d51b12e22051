"""Figures of merit of a spinning-airframe run (seed 002), from its truth log, beside the LTI prediction.

The response is the truth acceleration in the roll-stabilized (inertial) frame as the complex
ratio ``T(t) = (A_y + i A_z) / (i A_c)`` to the command ``A_c`` along inertial z (the form of
:mod:`tools.spin.lti`): **in-plane** ``Re T`` (along the command), **out-of-plane** ``Im T``.

* ``final_inplane_frac`` / ``final_outofplane_frac``: means of ``Re T`` / ``Im T`` over the
  final window (the last :data:`FINAL_FRACTION` of the run); ``ripple_pp_frac``: peak-to-peak
  of ``Re T`` there; ``ripple_freq_hz`` (Hz) the frequency of the sine that, with a quadratic
  for the mean still settling, fits ``Re T`` best over the settled part of the last
  :data:`RIPPLE_FRACTION` of the run (from where ``Re T`` last departs from the final mean by
  more than the peak-to-peak; at least the final window) (:func:`ripple_sine`: the peak of the
  16x zero-padded spectrum refined by least squares, so not limited to the 1/T bins of an
  FFT), None below :data:`RIPPLE_FLOOR`, when the
  sine explains less than :data:`RIPPLE_EXPLAINED` of what the quadratic leaves (no periodic
  ripple: a drift, noise) or when the window holds fewer than :data:`RIPPLE_MIN_PERIODS` of it.
* ``max_outofplane_frac``: largest ``|Im T|`` after the command; ``overshoot_frac``: largest
  ``Re T`` less 1; ``rise_time_s``: from the command to ``Re T`` >= 0.9 (None if never);
  ``max_fin_deg``: largest body fin deflection ``|dP + i dY|`` (actuator position).
* ``diverged``: ``|T|`` exceeds :data:`DIVERGED_RATIO` at some time. ``growth_rate_per_s``
  (1/s): the growth (or decay) rate of the mode that dominates the error ``T - T_ref`` at the
  end of the fit window (``T_ref`` = the LTI loop's equilibrium ``(I - A)^-1 B`` when diverged,
  which exists for an unstable loop too, the final mean otherwise). The window runs from 50 ms
  after the command to the end of the linear range (``|T|`` below :data:`LINEAR_FRAC`, ``|A|``
  below :data:`LINEAR_ACC_G`, body rates below :data:`LINEAR_RATE`, fins below
  :data:`LINEAR_FIN_DEG`) or the last sample where ``|T - T_ref|`` is above :data:`ENVELOPE_FLOOR` (in a run that settles, or
  above the peak-to-peak of the ripple's sine where that is larger: a forced ripple is not a
  mode of the loop; at 5 G with atan aero it is 96 x the 0.5 G one and the fit read it as
  +0.11 /s in 3R). The error there is a sum
  of the closed loop's complex modes (3 for a two-loop, 4 for a three-loop: :data:`MODES`), fitted
  by the matrix pencil (Hua and Sarkar, IEEE Trans. ASSP 38(5), 1990) on at most
  :data:`PENCIL_SAMPLES` samples, noise (:data:`SV_FLOOR`) and a forced ripple
  (:data:`UNDAMPED_PER_S`) left out. A single slope of ``ln|T - T_ref|`` reads a growing mode
  low while a stable mode of similar size shares the window (3R with Ixx 5 at 20 and 50 Hz:
  the linear range lasts 0.4 and 0.9 s after the command, the neighbour decays at -5.1 and
  -3.2 /s; the slope read 14 % and 8 % low, the pencil 1.2 % and 0.6 %). Only modes the data
  show at the end of the window count (:data:`SUPPORT`): a fitted mode much larger there than
  the error itself is cancelled by another, a fit artefact. In a run that settles it is the
  decay of a mode of the loop left at the end of the window, negative, which is not the loop's
  slowest where that one is barely excited (3B at 20 and 50 Hz: the LTI's -0.116 and
  -0.036 /s, under one accelerometer count there).
* ``lti_max_real_per_s``: the growth rate of the sampled (1 kHz, body ZOH) linear closed loop
  for the same settings and the gains the fsw flies (:mod:`tools.spin.flown`) (``ln(spectral radius) / T``), ``lti_dc_inplane`` / ``lti_dc_outofplane``
  its DC response (None where it is unstable), and ``lti_stable``; ``agrees_with_lti``: stable
  prediction -> not diverged and both final fractions within :data:`DC_TOL` of the DC
  prediction; unstable -> diverged with the growth rate within :data:`GROWTH_TOL` of it.
"""

from __future__ import annotations

import math

import numpy as np

from plant_sim.spin.params import from_values
from tools.spin import lti
from tools.spin.flown import flown_gains

TOPOLOGIES = ("2B", "2R", "3B", "3R")
FINAL_FRACTION = 0.25
RIPPLE_FLOOR = 1e-5
#: [C] chosen: the ripple's frequency is read over the last 70 % of the run: from 1.5 s of
#: spin_0p2hz's 5 s, after the slowest transient there (3B, -5.4 /s) has decayed under its
#: 1.3-2.6e-4 ripple, 2.8 periods of its 4P (0.8 Hz); over the final quarter (1.25 s, one
#: period) the fit reads 2.0-2.2 Hz noise
RIPPLE_FRACTION = 0.7
#: [C] chosen: a sine explaining less than this fraction of the variance the quadratic leaves is
#: not a ripple (spin_0p2hz's 4P explains 0.46-0.60 of it, the accelerometer's 2**-11 G count
#: most of the rest)
RIPPLE_EXPLAINED = 0.3
#: [C] chosen: periods of the ripple the window must hold: with fewer a sine and the quadratic
#: trade off (a settling mean reads as a slow "ripple"); 1.5 keeps spin_0p2hz's 3.5 s window
#: able to read a 0.5 Hz ripple (and so to reject it from the 4P window)
RIPPLE_MIN_PERIODS = 1.5
RIPPLE_PAD = 16         # zero padding of the candidate's spectrum: bins of 1/(16 T)
DIVERGED_RATIO = 3.0
LINEAR_FIN_DEG = 40.0   # fins well inside the 90 deg limit
#: end of the growth fit, as a multiple of the command (``|T|``): 1.5 G at the scenarios' 0.5 G,
#: where atan(x) is within 0.8 % of x (alpha < 0.16 rad on the default airframe). Relative, not a
#: level in G: a linear loop's error is the command times the same sum of modes (superposition),
#: so the window in ``T`` must not depend on the command's size (an absolute 1.5 G held only the
#: first ms of a 2 G step and read 3R at 20 Hz at -3.69 /s against the LTI's +1.65). Not longer
#: for linear aero either: a longer window lets a second growing mode into the fit (3R above
#: ~50 Hz read up to 100 % low with 12 G).
LINEAR_FRAC = 3.0
LINEAR_ACC_G = 12.0     # G: 75 % of the accelerometers' +-16 G (IMU_ACC), where the wire clips
LINEAR_RATE = 24.0      # rad/s: 75 % of the rate gyros' +-32 rad/s (IMU_RATE)
ENVELOPE_FLOOR = 2e-3   # above the accelerometer's 2**-11 G quantization at 0.5 G
#: complex modes of each closed loop (notes section 3): two-loop (v~, w~, d~), three-loop and xi~
MODES = {"2": 3, "3": 4}
#: [C] chosen: slower than this (1/s) is a forced ripple (the atan aero's 4P, constant in
#: amplitude) or what is left of a final mean not quite settled (+0.03 /s in spin_10hz_ixx's
#: 2B), not a mode of the loop (the slowest of the scenarios' loops, the two-loop at 20 Hz with
#: Ixx 5, decays at -0.18 /s)
UNDAMPED_PER_S = 0.1
#: [C] chosen, by aerodynamics: modes whose singular value in the pencil is below this fraction
#: of the largest are not fitted: noise, the accelerometer count and with atan aero its
#: distortion (spin_10hz_ixx's 3R: 1, 0.099, 0.0041 above it, 7e-4, 6e-4, 4e-4 the noise below).
#: With linear aero a lower floor keeps a growing and a stable mode of nearly the same frequency
#: apart (3R at 60 Hz, U 70 m/s, Ixx 5: +1.59 and -2.52 /s, 0.06 rad/s apart; at 2e-3 the fit
#: merged them and read +1.82 /s, at 5e-4 it reads +1.54)
SV_FLOOR = {"atan": 2e-3, "linear": 5e-4}
#: [C] chosen: a fitted mode sized at the end of the window at more than SUPPORT times the largest
#: error over its last 1/SUPPORT_TAIL is not in the data there (it cancels another fitted mode: in
#: spin_20hz's 3B a +1.26 /s mode at 0.017 of the command against a 0.0023 error; the three
#: modes the data show, -0.114, -2.84, -4.47 /s, are the LTI loop's -0.116, -2.835, -4.497)
SUPPORT = 2.0
SUPPORT_TAIL = 20
PENCIL_SAMPLES = 400    # [C] chosen: a 200 x 200 pencil (~10 ms); >= 2.5 samples per period of
                        # every mode still alive after 50 ms in a 1 s window
DC_TOL = 0.01           # fraction of the command; atan aero and the wire quantization, see the scenarios
GROWTH_TOL = 0.10       # issue 13: "the bench diverges with the predicted growth rate (within 10 %)"


def topology_name(settings: dict) -> str:
    return TOPOLOGIES[int(settings["control.topology"])]


def lti_prediction(settings: dict, fsw_stats: dict | None = None) -> dict:
    """The sampled LTI loop's growth rate and DC response for the run's settings, with the gains
    the fsw flies (:func:`tools.spin.flown.flown_gains`: those its stats report, else those of
    the tables it loads for these settings)."""
    s = from_values({k: settings[k] for k in settings if k.split(".", 1)[0] in ("vehicle", "actuator")})
    g = flown_gains(settings, fsw_stats)
    top = topology_name(settings)
    rate = lti.discrete_growth_rate(s, g, top)
    stable = rate < 0.0
    eq = lti.dc_gain(s, g, top, True)  # the equilibrium, stable or not
    T = eq if stable else None
    return {"lti_max_real_per_s": round(rate, 5), "lti_stable": stable, "lti_equilibrium": eq,
            "lti_dc_inplane": None if T is None else round(T.real, 5),
            "lti_dc_outofplane": None if T is None else round(T.imag, 5)}


def dominant_mode(t: np.ndarray, e: np.ndarray, order: int, floor: float) -> complex | None:
    """The mode ``s`` (1/s, complex) of the sum of ``order`` complex exponentials fitted to the
    samples ``e`` at the equally spaced times ``t`` (matrix pencil; at most ``order`` modes, those
    with a singular value above ``floor`` times the largest) that dominates at the last
    sample (the largest ``|c_j z_j^(N-1)|``) among those with ``|Re s|`` of at least
    :data:`UNDAMPED_PER_S` and a size there the data show (at most :data:`SUPPORT` times the
    largest ``|e|`` over the last 1/:data:`SUPPORT_TAIL` of the samples), None if there is none."""
    step = max(1, len(e) // PENCIL_SAMPLES)
    y = e[::step]
    n = len(y)
    rows = n - n // 2
    hankel = np.lib.stride_tricks.sliding_window_view(y, n // 2 + 1)[:rows]
    _, sv, vh = np.linalg.svd(hankel, full_matrices=False)
    order = min(order, int(np.count_nonzero(sv > floor * sv[0])))
    v = vh[:order].conj().T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    c = np.linalg.lstsq(np.vander(z, n, increasing=True).T, y, rcond=None)[0]
    modes = np.log(z) / (step * (t[1] - t[0]))
    end = np.abs(c * z ** (n - 1))
    seen = end <= SUPPORT * np.abs(y[-max(1, n // SUPPORT_TAIL):]).max()   # the data show it at the end
    size = np.where((np.abs(modes.real) >= UNDAMPED_PER_S) & seen, end, -1.0)
    j = int(np.argmax(size))
    return None if size[j] < 0 else complex(modes[j])


def _sine_fit(t: np.ndarray, x: np.ndarray, f_hz: float) -> tuple[np.ndarray, float]:
    """Residual of ``x`` after the least-squares fit of a quadratic in ``t`` and a sine at
    ``f_hz``, and the sine's amplitude."""
    w, tt = 2.0 * np.pi * f_hz, t - t.mean()
    basis = np.column_stack([np.ones_like(tt), tt, tt * tt, np.cos(w * tt), np.sin(w * tt)])
    c = np.linalg.lstsq(basis, x, rcond=None)[0]
    return x - basis @ c, float(np.hypot(c[3], c[4]))


def ripple_sine(t: np.ndarray, x: np.ndarray) -> tuple[float, float] | None:
    """The frequency (Hz) and amplitude (units of ``x``) of the sine that best fits ``x``
    (sampled at the equally spaced times ``t``) beside a quadratic: the largest peak of the zero-padded spectrum of what the quadratic
    leaves, refined by minimising the residual of the joint fit within one padded bin of it; None
    if the sine explains less than :data:`RIPPLE_EXPLAINED` of that variance or the window holds
    fewer than :data:`RIPPLE_MIN_PERIODS` of its periods."""
    from scipy.optimize import minimize_scalar

    tt = t - t.mean()
    trend = np.column_stack([np.ones_like(tt), tt, tt * tt])
    rest = x - trend @ np.linalg.lstsq(trend, x, rcond=None)[0]
    n, dt = len(x), float(t[1] - t[0])
    spec = np.abs(np.fft.rfft(rest, RIPPLE_PAD * n))
    k = int(np.argmax(spec[1:])) + 1
    bin_hz = 1.0 / (RIPPLE_PAD * n * dt)    # of the padded spectrum: the refinement stays in the peak's lobe
    f0 = k * bin_hz
    fit = minimize_scalar(lambda f: float(np.sum(_sine_fit(t, x, f)[0] ** 2)), method="bounded",
                          bounds=(max(f0 - bin_hz, 0.5 * bin_hz), f0 + bin_hz), options={"xatol": 1e-5})
    explained = 1.0 - fit.fun / float(np.sum(rest ** 2))
    if explained < RIPPLE_EXPLAINED or fit.x * n * dt < RIPPLE_MIN_PERIODS:
        return None
    return float(fit.x), _sine_fit(t, x, float(fit.x))[1]


def _growth(t, T, ref, a_abs, aero, w_abs, fin_deg, i0, order, floor) -> float | None:
    lin = np.flatnonzero((np.abs(T) > LINEAR_FRAC) | (a_abs > LINEAR_ACC_G) | (w_abs > LINEAR_RATE)
                         | (fin_deg > LINEAR_FIN_DEG))
    lin = lin[lin >= i0]
    i1 = lin[0] if lin.size else len(t)
    err = T[i0:i1] - ref
    above = np.flatnonzero(np.abs(err) > floor)
    if above.size < 4 * order:
        return None
    n = above[-1] + 1
    mode = dominant_mode(t[i0:i0 + n], err[:n], order, SV_FLOOR[aero])
    return None if mode is None else mode.real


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
    freq, amp = None, 0.0
    unsettled = np.flatnonzero(np.abs(T.real - inpl.mean()) > pp)   # the mean's transient, above the ripple
    start = min(max(len(t) - int(round(RIPPLE_FRACTION * len(t))), unsettled[-1] + 1 if unsettled.size else 0),
                len(t) - n_final)
    if pp > RIPPLE_FLOOR and n_final >= 8:
        sine = ripple_sine(t[start:], T[start:].real)
        if sine is not None:
            freq, amp = round(sine[0], 3), sine[1]
    after = T[int(np.searchsorted(t, t0)):]
    above = np.flatnonzero(after.real >= 0.9)
    diverged = bool(np.any(np.abs(T) > DIVERGED_RATIO))
    pred = lti_prediction(settings, fsw_stats)
    ref = pred.pop("lti_equilibrium") if diverged else complex(win.mean())
    growth = _growth(t, T, ref, np.abs(a), settings["vehicle.aero"],
                     np.hypot(ts["q_rad_s"], ts["r_rad_s"]), fin_deg, i0, MODES[topology_name(settings)[0]],
                     ENVELOPE_FLOOR if diverged else max(ENVELOPE_FLOOR, 2.0 * amp))  # the ripple's peak-to-peak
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
