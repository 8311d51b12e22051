"""Gain design of seed 002: the LQR reproduces the printed gains, pole placement agrees, the
airframe is the one the printed gains imply, and the generated coefficient file is current."""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from plant_sim.spin.params import DEFAULT
from tools.spin import design

V = DEFAULT.vehicle


def test_lqr_reproduces_the_five_printed_gains():
    # Section VIII: three-loop K_theta = 2.42, K_q = .2594, K_SS = 1.345; two-loop K_A = .165,
    # K_q = .2197. Within 0.5 % each with rho2 = 16.681, rho3 = 0.29185 (notes section 1).
    K_A, K_q2, _, _ = design.lqr_two_loop(V)
    K_IA, K_theta, K_q3, K_SS3, _ = design.lqr_three_loop(V)
    got = {"K_A": K_A, "K_q2": K_q2, "K_theta": K_theta, "K_q3": K_q3, "K_SS3": K_SS3}
    for name, printed in design.PRINTED.items():
        assert got[name] == pytest.approx(printed, rel=5e-3), name
    # the fit is in fact much closer: at the printed precision (half a unit of the last digit)
    for name, printed, half_ulp in (("K_A", 0.165, 5e-4), ("K_q2", 0.2197, 5e-5), ("K_theta", 2.42, 5e-3),
                                    ("K_q3", 0.2594, 5e-5), ("K_SS3", 1.345, 5e-4)):
        assert abs(got[name] - printed) <= half_ulp, name


def test_the_illegible_gains_derived():
    # notes section 1: K_SS(2L) = 1.5036, K_IA = 1.3762 rad/(G s) (printed to 5 digits)
    assert design.design_gains().K_SS2 == pytest.approx(1.5036, abs=1e-4)
    assert design.design_gains().K_IA == pytest.approx(1.3762, abs=1e-4)
    doc = design.document_gains()
    assert doc.K_SS2 == pytest.approx(1.5036, abs=1e-4) and doc.K_IA == pytest.approx(1.3762, abs=1e-4)
    # the printed three-loop K_SS is consistent with K_IA through K_SS = 1 + K_theta g/(U K_IA)
    assert design.k_ss_three_loop(V, doc.K_IA, doc.K_theta) == pytest.approx(1.345, abs=5e-4)


def test_closed_loop_poles_and_bandwidths():
    # notes: two-loop -8.934 +- 10.389i (2.18 Hz, zeta 0.65); three-loop -10.339, -5.192 +- 10.418i
    # (1.85 Hz). Document section IX.F: bandwidths "approximately 2.0 Hz" and "1.8 Hz".
    p2 = sorted(design.lqr_two_loop(V)[3], key=lambda z: z.imag)
    assert p2[1] == pytest.approx(complex(-8.934, 10.389), abs=1e-3)
    assert abs(p2[1]) / (2 * math.pi) == pytest.approx(2.18, abs=0.005)
    assert -p2[1].real / abs(p2[1]) == pytest.approx(0.65, abs=0.005)
    p3 = sorted(design.lqr_three_loop(V)[4], key=lambda z: z.imag)
    assert p3[1] == pytest.approx(-10.339, abs=1e-3)
    assert p3[2] == pytest.approx(complex(-5.192, 10.418), abs=1e-3)
    assert abs(p3[2]) / (2 * math.pi) == pytest.approx(1.85, abs=0.005)
    assert abs(p2[1]) / (2 * math.pi) == pytest.approx(2.0, rel=0.1)
    assert abs(p3[2]) / (2 * math.pi) == pytest.approx(1.8, rel=0.1)


def test_lqr_agrees_with_python_control():
    # independent Riccati solver (python-control's lqr) on the same weighting
    a, b, c, ca = design.pitch_plant(V)
    A = np.array([[a, 1.0, 0.0], [b, 0.0, c], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    Cm = np.array([[ca, 0.0, 0.0]])
    K, _, _ = control.lqr(A, B, Cm.T @ Cm, design.RHO3)
    K_IA, K_theta, K_q, _, _ = design.lqr_three_loop(V)
    assert -K[0, 1] == pytest.approx(K_theta, rel=1e-9)
    assert -K[0, 2] * V.I_kgm2 / V.M_delta_nm_rad == pytest.approx(K_q, rel=1e-9)


@given(U=st.floats(40.0, 70.0), which=st.sampled_from(["lqr", "other"]))
def test_pole_placement_closed_form_agrees_with_lqr(U, which):
    # second design path: placing the LQR's own poles gives the LQR's gains back; placing other
    # poles gives gains whose closed loop (built here independently) has those poles.
    v = replace(V, U_mps=U)
    K_A, K_q2, K_SS2, p2 = design.lqr_two_loop(v)
    K_IA, K_theta, K_q3, K_SS3, p3 = design.lqr_three_loop(v)
    if which == "lqr":
        assert design.place_two_loop(v, p2) == pytest.approx((K_A, K_q2, K_SS2), rel=1e-8)
        assert design.place_three_loop(v, p3) == pytest.approx((K_IA, K_theta, K_q3, K_SS3), rel=1e-8)
        return
    want = np.array([-12.0, -6.0 + 9.0j, -6.0 - 9.0j])
    K_IA, K_theta, K_q, _ = design.place_three_loop(v, want)
    a, b, c, ca = design.pitch_plant(v)
    # three-loop closed loop, states (alpha, q, delta): delta' = K_IA(-A) + K_theta q + K_q q'
    A = np.array([[a, 1.0, 0.0], [b, 0.0, c],
                  [-K_IA * ca + K_q * b, K_theta, K_q * c]])
    got = np.sort_complex(np.linalg.eigvals(A))
    assert got == pytest.approx(np.sort_complex(want), abs=1e-8)


def test_the_printed_gains_fix_the_airframe():
    # notes section 1: m = 46, I = 22, U = 50 give Z_alpha/m = -103.21, M_delta/I = -71.929 and
    # the default derivatives of plant_sim.spin.params; the family in U keeps Z_alpha and
    # M_delta and moves M_alpha: U = 40: -1237.5, 60: -270.7, 70: +18.9 N m/rad.
    fit = design.airframe_from_printed_gains()
    assert fit["Z_alpha_n_rad"] / 46.0 == pytest.approx(-103.21, abs=0.005)
    assert fit["M_delta_nm_rad"] / 22.0 == pytest.approx(-71.929, abs=0.0005)
    for key in ("Z_alpha_n_rad", "M_alpha_nm_rad", "M_delta_nm_rad"):
        assert getattr(V, key) == pytest.approx(fit[key], rel=1e-5), key
    assert fit["rho2"] == pytest.approx(design.RHO2, rel=1e-4)
    assert fit["rho3"] == pytest.approx(design.RHO3, rel=1e-4)
    for U, m_alpha in ((40.0, -1237.5), (60.0, -270.7), (70.0, 18.9)):
        f = design.airframe_from_printed_gains(U)
        assert f["M_alpha_nm_rad"] == pytest.approx(m_alpha, abs=0.05)
        assert f["Z_alpha_n_rad"] == pytest.approx(fit["Z_alpha_n_rad"], rel=1e-8)


@given(x=st.floats(1e-6, 1e3) | st.floats(-1e3, -1e-6))
def test_quantize_fills_an_int32_with_one_bit_of_headroom(x):
    value, frac = design.quantize(x)
    assert 1 << 29 <= abs(value) < 1 << 30
    assert abs(value * 2.0 ** -frac - x) <= abs(x) * 2.0 ** -30


def test_generated_coefficients_are_current():
    # the checked-in fsw/apps/spin/coefficients.py is exactly what `hil design spin` writes
    from tools import coefficients
    assert coefficients.checked_in_path("spin").read_text() == design.generate()
    assert design.generate({"CTRL_GAINS": 0}) == design.generate()
    other = design.generate({"CTRL_GAINS": 1})
    assert other != design.generate() and "'CTRL_GAINS': 1.0" in other
    with pytest.raises(ValueError):
        design.generate({"CTRL_GAINS": 2})


def _module(text):
    import types
    m = types.ModuleType("c")
    exec(text, m.__dict__)
    return m


def test_coefficients_hold_the_chosen_gains():
    # CTRL_GAINS = 0: the printed gains (section VIII), quantized within 2**-30 relative
    from fsw.apps.spin import coefficients as C
    real = lambda pair: pair[0] * 2.0 ** -pair[1]  # noqa: E731
    doc = design.document_gains()
    assert real(C.TWO_LOOP_K_A) == pytest.approx(0.165, rel=2 ** -30)
    assert real(C.TWO_LOOP_K_Q) == pytest.approx(0.2197, rel=2 ** -30)
    assert real(C.THREE_LOOP_K_SS) == pytest.approx(1.345, rel=2 ** -30)
    assert real(C.THREE_LOOP_K_THETA_T) == pytest.approx(2.42e-3, rel=2 ** -30)
    assert real(C.THREE_LOOP_K_IA_T) == pytest.approx(doc.K_IA * 1e-3, rel=2 ** -30)
    # CTRL_GAINS = 1: the LQR designs (notes: K_SS(2L) = 1.5036, K_IA = 1.3762)
    D = _module(design.generate({"CTRL_GAINS": 1}))
    lqr = design.design_gains()
    assert real(D.TWO_LOOP_K_A) == pytest.approx(lqr.K_A, rel=2 ** -30)
    assert real(D.TWO_LOOP_K_SS) == pytest.approx(1.5036, abs=1e-4)
    assert real(D.THREE_LOOP_K_IA_T) == pytest.approx(1.3762e-3, rel=1e-4)
