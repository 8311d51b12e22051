"""Seed 003 closed-loop proofs of the issue (hypothesis, in process: the float reference
controller of ``tools.mrv.reference`` with the generated tables, and the 6-DOF plant, flown
by ``tools.mrv.sim``), short level-flight horizons at 80 kft.

1. **Model-matched tracking.** With the plant's aero equal to the model the tables were made
   from (CG 69 %, Mach 8, no model-error scales, no rotary damping: ``sim.run(damping=False)``),
   the inversion leaves one mechanism between x = (phi, alpha, beta) and the desired
   second-order model: the body rates lag their commands through the rate loop. With
   ``e_w = (1 - T_in(s)) w_c`` and ``w_c ~ x_m'``, the error ``e = x - x_m`` obeys
   ``e' = v - B e_w``, ``v' = -2 zeta wn v - wn^2 e`` (subtracting the model from eqs 3-18 /
   4-38), i.e. ``E = -(s + 2 zeta wn)/(s^2 + 2 zeta wn s + wn^2) (1 - T_in) s X_m``, with
   ``X_m = D(s) X_c`` (3-17). ``T_in`` is the rate loop k G_a(s) e^{-sT} / (s + k G_a e^{-sT})
   (k = 30 rad/s, G_a the Table 7-1 actuator 20 Hz / 0.707, T = 2.5 ms: the fast loop's
   zero-order hold). The peak of that linear response to the step, ``e_lin``, is the bound;
   what it leaves out (table interpolation of the trim and derivatives, the rate commands'
   100 Hz hold, kinematic coupling) is allowed for by 10 % of ``e_lin`` plus 0.05 deg on the
   stepped axis, and 0.003 deg per deg of step plus 0.05 deg on the other two axes (the
   coupling the exact inversion leaves at the rate lag; measured 0.0008 deg/deg for a 90 deg
   roll). Measured: 0.80-0.81 e_lin on every axis (the sampled desired dynamics respond a
   little slower than the continuous model), so the test also asserts >= 0.6 e_lin: the lag is
   the mechanism, not something that happens to be smaller.
2. **Low-frequency gain under a moment error.** With the airframe's static moment scaled by
   ``1 + eps`` (``aero.scale_cm``) and everything else matched, the rate loop leaves
   ``q - q_c = dM / (I_y k)`` and the second-order desired dynamics then settle at
   ``alpha_c - alpha = -2 zeta dM / (I_y k wn)``: between two steady states the gain
   ``d alpha / d alpha_c = 1 / (1 - 2 zeta Delta / (k wn))`` (the issue's formula), with
   ``Delta = eps qbar S L (Cm(a2) - Cm(a1)) / ((a2 - a1) I_y)`` (the secant of the model's
   wind-plane Cm over the two measured steady states: Cm_alpha grows from 0 to 0.09 /rad
   between 5 and 14 deg), eps in [-1, 1] (scale_cm 0..2) at alpha 8-10 deg, qbar ~3,300 psf:
   predicted gains 0.81-1.45. Asserted within 5 % (the issue); measured within 1.1 %. Beyond
   (alpha 11-12 deg with eps = 1, predicted 1.64) the loop settles slower than the 3 s
   horizon and the linear prediction is off by 4.9 %: the region is left out, not the bound
   widened.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from plant_sim.mrv.aero import AeroModel, wind_plane
from plant_sim.mrv.params import ACTUATOR, GEOMETRY, MASS
from plant_sim.mrv.settings import MrvSettings
from tools.mrv import sim
from tools.mrv.reference import ControllerConfig

K_RATE = ControllerConfig().k_rate         # 30 rad/s (notes section 1)
ZETA = ControllerConfig().zeta             # 1 (section 7)
T_HOLD_S = sim.TICK_S / 2                  # fast loop zero-order hold: half its 5 ms period


def linear_error_peak(wn: float, step_rad: float, k: float = K_RATE, ideal_servo: bool = False,
                      t_end: float = 3.0) -> float:
    """Peak |e| of E = -H(s) (1 - T_in(s)) D(s) A for a step A (module docstring, item 1);
    ``ideal_servo``: G_a = 1 and no hold (the first-order rate loop k / (s + k) alone)."""
    s = np.poly1d([1.0, 0.0])
    wa = 2 * math.pi * ACTUATOR.wn_hz
    ga_n, ga_d = np.poly1d([wa * wa]), np.poly1d([1.0, 2 * ACTUATOR.zeta * wa, wa * wa])
    pade_n, pade_d = np.poly1d([-T_HOLD_S / 2, 1.0]), np.poly1d([T_HOLD_S / 2, 1.0])
    if ideal_servo:
        ga_n = ga_d = pade_n = pade_d = np.poly1d([1.0])
    loop_n, loop_d = k * ga_n * pade_n, s * ga_d * pade_d        # L = k G_a P / s
    h_n, h_d = np.poly1d([1.0, 2 * ZETA * wn]), np.poly1d([1.0, 2 * ZETA * wn, wn * wn])
    d_n, d_d = np.poly1d([wn * wn]), np.poly1d([1.0, 2 * ZETA * wn, wn * wn])
    num = -(h_n * loop_d * s * d_n) * step_rad                    # step response of -H (1-T) s D A
    den = h_d * (loop_d + loop_n) * d_d
    _, y = signal.step(signal.lti(num.coeffs, den.coeffs), T=np.linspace(0.0, t_end, 4000))
    return float(np.max(np.abs(y)))


def test_linear_error_peak_first_order_limit():
    # with an ideal rate loop (no actuator, no hold) the error is the step response of
    # -(s + 2wn) s wn^2 / ((s + wn)^4 (s/k + 1)) A; for k >> wn its peak is
    # A (wn/k) max|t - t^3/6| e^{-t} = 0.3210 A wn / k (t = 0.76)
    t = np.linspace(0.0, 10.0, 100_001)
    g = np.max(np.abs((t - t**3 / 6) * np.exp(-t)))
    assert g == pytest.approx(0.3210, abs=5e-4)
    peak = linear_error_peak(6.0, 1.0, k=3000.0, ideal_servo=True)
    assert peak == pytest.approx(g * 6.0 / 3000.0, rel=0.03)


@settings(max_examples=6, deadline=None)
@given(axis=st.sampled_from((0, 1, 2)), size=st.floats(0.2, 1.0), sign=st.sampled_from((-1.0, 1.0)),
       v_fps=st.floats(8000.0, 10000.0))
def test_model_matched_plant_follows_the_desired_models(axis, size, sign, v_fps):
    full = {0: 90.0, 1: 6.0, 2: 15.0}[axis]           # roll 90 deg, alpha 6 deg, sideslip 15 deg
    value = sign * size * full
    sc = sim.Scenario("proof", (sim.Step(0.1, axis, value),), 1.6, v_fps=v_fps)
    res = sim.run(sc, damping=False)
    step = res.metrics["steps"][0]
    a = math.radians(abs(value - step["from_deg"]))
    e_lin = math.degrees(linear_error_peak(step["wn_rad_s"], a))
    err = res.metrics["tracking_max_deg"]
    assert 0.6 * e_lin <= err[axis] <= 1.1 * e_lin + 0.05, (err, e_lin)
    for other in {0, 1, 2} - {axis}:
        assert err[other] <= 0.003 * math.degrees(a) + 0.05, (other, err)


def _alpha_at(eps: float, alpha_c_deg: float, t_s: float) -> sim.RunResult:
    """Level start, alpha commanded to ``alpha_c_deg`` at once, moment scaled by 1 + eps."""
    sc = sim.Scenario("gain", (sim.Step(0.0, 1, alpha_c_deg),), t_s)
    return sim.run(sc, MrvSettings.from_overrides({"aero.scale_cm": 1.0 + eps}), damping=False)


@settings(max_examples=4, deadline=None)
@given(eps=st.floats(-1.0, 1.0), alpha0=st.floats(8.0, 10.0))
def test_low_frequency_gain_under_a_moment_error(eps, alpha0):
    # two runs, alpha_c = alpha0 and alpha0 + 1 deg, compared at the same time (3 s: settled,
    # and the slow drift of qbar with the climb is common to both): d alpha / d alpha_c
    t_s, d_alpha = 3.0, 1.0
    runs = [_alpha_at(eps, c, t_s) for c in (alpha0, alpha0 + d_alpha)]
    k = runs[0].t > t_s - 0.1
    a1, a2 = (float(np.mean(r.x[k, 1])) for r in runs)
    measured = (a2 - a1) / math.radians(d_alpha)
    qbar = float(np.mean([np.mean(r.qbar_psf[k]) for r in runs]))
    wn = float(np.mean([np.mean(r.wn[k]) for r in runs]))
    model = AeroModel()                                  # the flight model (69 %, Mach 8)
    secant = (wind_plane(model, a2, 0.0)[1] - wind_plane(model, a1, 0.0)[1]) / (a2 - a1)
    delta = eps * qbar * GEOMETRY.s_ref_ft2 * GEOMETRY.l_ref_ft * secant / MASS.iyy_slug_ft2
    predicted = 1.0 / (1.0 - 2.0 * ZETA * delta / (K_RATE * wn))
    assert abs(measured / predicted - 1.0) <= 0.05, (measured, predicted, delta)
