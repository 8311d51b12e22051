"""Seed 001 digitized controllers (Tustin at 1 kHz) and agreement with scipy / python-control.

Printed numbers are checked to half a unit of their last printed digit (that is all the
document gives); agreement with scipy / python-control on proper filters to float rounding.

Steering gain, printed 5888.1 against 5855.3 by direct substitution. Tustin maps a factor
``(s - a)`` to ``(c - a)(z - z_a)/(z + 1)`` with ``c = 2/T = 2000``, so the discrete gain is

    k_d = K * prod(c - zeros) / prod(c - poles)
        = K * 2002.5 * (c^2 + 0.8939c + 0.7089)(c^2 + 0.6772c + 5.353)
              / (c * (c + 0.7821) * (c^2 + 0.6682c + 5.265))
        = K * 2002.6  (to 5 digits),

which gives 1.9171e8 for the brake (K = 95725) and 25515 for the rudder (K = 12.74), both as
printed, but 5855.3 for the steering (K = 2.9238). The printed 5888.1 is 1.00561 times that:
it equals 2002.6 * 2.9402, i.e. a steering gain K 0.56 % higher than the printed one. The
discrete zeros and poles printed for the steering match ours, and the same formula reproduces
the other two axes to five digits, so the transform is not at fault: the discrete steering
controller was digitized from a K of about 2.940 (plausibly an earlier iteration of the
steering design; the text says it was retuned for the new second-order steering actuator).
No prewarp explains it (prewarping replaces c by w0/tan(w0 T/2) < 2/T, which lowers k_d),
and a sample rate would have to be 1005.6 Hz instead of 1 kHz.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

from tools.design.quantize import quantize_cascade
from tools.design.sos import pair_sections, sections_to_sos
from tools.design.tustin import (DiscreteZpk, continuous_from_coefficients, continuous_from_text,
                               parse_factored, tustin)

FS = 1000.0
# python-control warns of ill-conditioned matrices in its own c2d (state space); not ours
pytestmark = pytest.mark.filterwarnings("ignore::scipy.linalg.LinAlgWarning")

HEADING_NUM = "(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)"
HEADING = {  # K, D(s) of seed 001 sections 3.2-3.4
    "steering": (2.9238, "s*(s+0.7821)*(s^2+0.6682*s+5.265)"),
    "brake": (95725, "s*(s+0.7349)*(s^2+0.6413*s+5.155)"),
    "rudder": (12.74, "s*(s+0.6907)*(s^2+0.6491*s+5.316)"),
}


def heading(name: str) -> DiscreteZpk:
    k, den = HEADING[name]
    return tustin(continuous_from_text(f"{k}*{HEADING_NUM}", den), FS)


def pressure() -> DiscreteZpk:
    return tustin(continuous_from_text("3e-15*(s+250)*(s+100)", "s"), FS, rolloff_hz=200.0)


def _near(roots, value):
    return min(roots, key=lambda r: abs(r - value))


def test_pressure_controller_reproduces_printed_form():
    # Section 2 (pressure loop): C = 3e-15 (s+250)(s+100)/s with a roll-off pole at 200 Hz
    # (1256.6 rad/s) -> printed 2.7349e-12 (z-0.7778)(z-0.9048)/((z-1)(z-0.2283)).
    d = pressure()
    assert d.k == pytest.approx(2.7349e-12, abs=0.00005e-12)
    assert sorted(z.real for z in d.zeros) == pytest.approx([0.7778, 0.9048], abs=5e-5)
    assert sorted(p.real for p in d.poles) == pytest.approx([0.2283, 1.0], abs=5e-5)
    assert d.marginal_poles == (1 + 0j,)  # the integrator, exactly z = 1
    # with the rounded 1256.6 rad/s the gain would print 2.7348e-12: the document used 2 pi 200
    assert d.k != pytest.approx(2.7348e-12, abs=0.00005e-12)


@pytest.mark.parametrize("name,k_printed,tol,p_real", [
    ("brake", 1.9171e8, 0.00005e8, 0.9993),
    ("rudder", 25515.0, 0.5, None),
])
def test_heading_brake_and_rudder_match_printed(name, k_printed, tol, p_real):
    # Sections 3.3/3.4: Cd = k (z-0.9975)(z^2-1.999z+0.9991).../((z-1)(z-p)(z+1)...)
    d = heading(name)
    assert d.k == pytest.approx(k_printed, abs=tol)
    _check_heading_roots(d, p_real)


def test_heading_steering_gain_derivation():
    # Section 3.2: printed 5888.1 (z-0.9975)(z^2-1.999z+0.9991)/((z-1)(z-0.9992)(z+1)...);
    # direct substitution gives 5855.3 (derivation in the module docstring).
    d = heading("steering")
    _check_heading_roots(d, 0.9992)
    assert d.k == pytest.approx(5855.26, abs=0.01)
    c = 2.0 * FS
    factor = 2002.5 * (c * c + 0.8939 * c + 0.7089) * (c * c + 0.6772 * c + 5.353) / (
        c * (c + 0.7821) * (c * c + 0.6682 * c + 5.265))
    assert d.k == pytest.approx(2.9238 * factor, rel=1e-12)
    # the printed gain is this same factor times K = 2.9402, not 2.9238
    assert 5888.1 / factor == pytest.approx(2.9402, abs=5e-5)
    assert 5888.1 / d.k == pytest.approx(1.00561, abs=1e-5)


def _check_heading_roots(d: DiscreteZpk, p_real):
    assert len(d.zeros) == len(d.poles) == 5
    assert 1 + 0j in d.poles and -1 + 0j in d.poles  # improper: Tustin's pole at z = -1
    assert set(d.marginal_poles) == {1 + 0j, -1 + 0j}
    assert any("IMPROPER" in w for w in d.warnings)
    z0 = _near(d.zeros, 0.9975)
    assert z0.imag == 0 and z0.real == pytest.approx(0.9975031210986, abs=1e-12)  # (s+2.5)
    # printed zero quadratic z^2 - 1.999 z + 0.9991 (from s^2 + 0.8939 s + 0.7089)
    zq = _near(d.zeros, 0.99955 + 0.0007j)
    assert 2 * zq.real == pytest.approx(1.999, abs=5e-4)  # -(z1 + z2) = -1.999
    assert abs(zq) ** 2 == pytest.approx(0.9991, abs=5e-5)
    if p_real is not None:
        reals = [p.real for p in d.poles if p.imag == 0 and abs(p) != 1]
        assert reals[0] == pytest.approx(p_real, abs=5e-5)


def test_scipy_bilinear_moves_the_heading_zero():
    # Why the design never expands into a polynomial in z: scipy.signal.bilinear on the
    # expanded brake controller moves the (s + 2.5) zero from 0.9975031 by more than 1e-5
    # (we measure 0.99757), while the root-by-root map keeps it to 1e-12.
    k, den = HEADING["brake"]
    num = np.polymul([k, k * 2.5], np.polymul([1, 0.8939, 0.7089], [1, 0.6772, 5.353]))
    den_c = np.polymul([1, 0], np.polymul([1, 0.7349], [1, 0.6413, 5.155]))
    b, _ = signal.bilinear(num, den_c, FS)
    moved = _near(np.roots(b), 0.9975)
    assert abs(moved - 0.9975031210986) > 1e-5
    assert abs(_near(heading("brake").zeros, 0.9975) - 0.9975031210986) < 1e-12


def test_python_control_refuses_improper():
    k, den = HEADING["rudder"]
    num = np.polymul([k, k * 2.5], np.polymul([1, 0.8939, 0.7089], [1, 0.6772, 5.353]))
    den_c = np.polymul([1, 0], np.polymul([1, 0.6907], [1, 0.6491, 5.316]))
    with pytest.raises(ValueError):
        control.c2d(control.tf(num, den_c), 1 / FS, "tustin")
    heading("rudder")  # ours digitizes it (with the z = -1 pole reported)


def test_factored_text_equals_coefficients():
    g, roots = parse_factored("2.9238*(s+2.5)*(s^2+0.8939*s+0.7089)")
    assert g == 2.9238
    coeffs = np.polymul([2.9238, 2.9238 * 2.5], [1, 0.8939, 0.7089])
    assert np.allclose(np.sort_complex(np.array(roots)), np.sort_complex(np.roots(coeffs)), atol=1e-12)
    g2, r2 = parse_factored("-3e-15*(s+1)^2*s")
    assert g2 == -3e-15 and sorted(r.real for r in r2) == [-1, -1, 0]
    for bad in ("(s+1", "2*(s+x)", "2**s", ""):
        with pytest.raises(ValueError):
            parse_factored(bad)


# ---- random proper filters: agreement with scipy.signal.bilinear_zpk and control.c2d

def _proper(draw):
    n = draw(st.integers(1, 4))
    m = draw(st.integers(0, n))
    # distinct poles (1 % apart): a repeated root of an expanded polynomial is ill-conditioned
    # for any method (python-control's state-space route included), which is not under test
    poles = [-x for x in draw(st.lists(st.floats(0.3, 2000.0), min_size=n, max_size=n).filter(
        lambda v: all(abs(a - b) > 0.01 * max(a, b) for i, a in enumerate(v) for b in v[:i])))]
    zeros = [draw(st.floats(-2000.0, 1500.0)) for _ in range(m)]  # s = +2000 maps to z = inf
    return zeros, poles, draw(st.floats(0.1, 10.0))


@given(st.data())
def test_agrees_with_scipy_and_control_on_proper_filters(data):
    # Oracle 1, the definition: H_d(e^jwT) = H_c(c (z-1)/(z+1)), evaluated directly: ours to
    # 1e-10. Oracle 2, scipy's bilinear_zpk (also root by root): same roots and gain to 1e-12.
    # Oracle 3, python-control's c2d(tustin) (state space, then expanded polynomials): for up
    # to two poles within 1e-5 below 1000 rad/s. With more, clustered poles its own error grows
    # (we measured 1.3e-6 for poles -1, -2, -4 and 1e-3 with a fourth at -377), which the exact
    # substitution above shows is python-control's, not ours; so it is not asked for there.
    zeros, poles, k = _proper(data.draw)
    prewarp = data.draw(st.one_of(st.none(), st.floats(0.5, 400.0)))
    num = list(k * np.poly(zeros)) if zeros else [k]
    c = continuous_from_coefficients(num, list(np.poly(poles)))
    d = tustin(c, FS, prewarp_hz=prewarp)
    w = np.logspace(-1, math.log10(3000.0), 40)
    cc = 2 * FS if prewarp is None else 2 * math.pi * prewarp / math.tan(math.pi * prewarp / FS)
    zz = np.exp(1j * w / FS)
    s_sub = cc * (zz - 1) / (zz + 1)
    exact = k * np.prod([s_sub - q for q in zeros], axis=0) / np.prod([s_sub - p for p in poles], axis=0)
    assert np.allclose(d.response(w), exact, rtol=1e-10, atol=0)
    sys = control.tf(num, list(np.poly(poles)))
    kw = {} if prewarp is None else {"prewarp_frequency": 2 * math.pi * prewarp}
    sd = control.c2d(sys, 1 / FS, "tustin", **kw)
    low = w <= 1000.0
    h_ctrl = np.array([complex(sd(z)) for z in zz[low]])
    if len(poles) <= 2:
        assert np.allclose(d.response(w[low]), h_ctrl, rtol=1e-5, atol=1e-9 * np.max(np.abs(exact)))
    if prewarp is None:
        zd, pd, kd = signal.bilinear_zpk(zeros, poles, k, FS)
        assert d.k == pytest.approx(kd, rel=1e-12)
        assert np.allclose(np.sort_complex(np.array(d.poles)), np.sort_complex(pd), atol=1e-13)
        assert np.allclose(np.sort_complex(np.array(d.zeros)), np.sort_complex(zd), atol=1e-13)


@given(st.data())
def test_pairing_matches_scipy_zpk2sos_nearest(data):
    zeros, poles, k = _proper(data.draw)
    d = tustin(continuous_from_coefficients(list(k * np.poly(zeros)) if zeros else [k],
                                            list(np.poly(poles))), FS)
    ours = sections_to_sos(pair_sections(d), d.k)
    ref = signal.zpk2sos(d.zeros, d.poles, d.k, pairing="nearest")
    assert ours.shape == ref.shape and np.allclose(ours, ref, rtol=1e-12, atol=1e-15)


def test_q15_collapses_the_heading_poles_onto_the_unit_circle():
    # The steering pole pair (|z| = 0.99967) quantized to a 16-bit word with 14 or 15
    # fractional bits becomes a real pair with one pole exactly at z = 1: Q15 is not usable.
    p = _near(heading("steering").poles, 0.99966 + 0.00227j)
    for frac in (14, 15):
        a1 = round(-2 * p.real * 2 ** frac) / 2 ** frac
        a2 = round(abs(p) ** 2 * 2 ** frac) / 2 ** frac
        assert 1 + a1 + a2 == 0.0  # A(1) = 0: a pole exactly on the unit circle at z = 1


def test_seed_designs_quantize_in_q2_30_with_exact_dc():
    # Denominators stay Q2.30 for the seed controllers (pole shift within 1e-4); the DC gain
    # of the quantized stable part equals the design's to 1e-6.
    for d in (heading("steering"), heading("brake"), heading("rudder"), pressure()):
        t = quantize_cascade(d)
        stable = [s for s in t.sections if not s.marginal]
        assert all(s.fa == 30 and s.pole_shift <= 1e-4 for s in stable)
        g = d.k
        for z in d.zeros:
            g *= 1 - z
        for p in d.poles:
            if p not in d.marginal_poles:
                g /= 1 - p
        assert t.dc_gain() == pytest.approx(float(np.real(g)), rel=1e-6)
