"""LTI analysis of seed 002: the notes' onset and DC tables, the real body-axis oracle, and the
LTI-level claims (2B = 2R, 3R DC = 1, 3B stable, out-of-plane sign with roll direction)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from plant_sim.spin.params import DEFAULT
from tools.spin import lti
from tools.spin.design import design_gains, document_gains

DOC = document_gains()
IXX5 = DEFAULT.with_(**{"vehicle.Ixx_kgm2": 5.0})


def _mismatch(a, b) -> float:
    """Largest distance between the two multisets of eigenvalues, optimally paired."""
    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def at(hz, ixx=0.0, **more):
    return DEFAULT.with_(**{"vehicle.roll_hz": hz, "vehicle.Ixx_kgm2": ixx, **more})


# notes section 3, instability onset (Hz) of the default airframe with the 16 Hz CAS:
# (topology, Ixx, discrete) -> onset; None = stable to 150 Hz. Printed to 3-4 digits: 0.02 Hz.
ONSETS = [("2B", 0.0, False, 28.8), ("2B", 0.0, True, 24.07), ("2B", 5.0, False, None), ("2B", 5.0, True, 103.3),
          ("2R", 0.0, True, 24.07),
          ("3B", 0.0, False, None), ("3B", 0.0, True, None), ("3B", 5.0, False, None), ("3B", 5.0, True, 86.6),
          ("3R", 0.0, False, 15.85), ("3R", 0.0, True, 14.71), ("3R", 5.0, False, 7.27), ("3R", 5.0, True, 7.11)]


@pytest.mark.parametrize("top,ixx,discrete,want", ONSETS)
def test_instability_onsets_of_the_notes(top, ixx, discrete, want):
    got = lti.onset_roll_hz(at(0.0, ixx), DOC, top, discrete)
    if want is None:
        assert got is None
    else:
        assert got == pytest.approx(want, abs=0.02)
        # just below stable, just above unstable
        assert not lti.is_unstable(at(got - 0.01, ixx), DOC, top, discrete)
        assert lti.is_unstable(at(got + 0.01, ixx), DOC, top, discrete)


# notes section 3, DC response at 1 kHz, Ixx 0: (in-plane, out-of-plane), printed to 4 decimals
DC_1KHZ = [("2B", 0.2, 1.0000, 0.0021), ("2B", 2.0, 0.9997, 0.0212), ("2B", 10.0, 0.9921, 0.1053),
           ("2B", 20.0, 0.9686, 0.2074), ("3B", 0.2, 0.9965, 0.0615), ("3B", 2.0, 0.7346, 0.4681),
           ("3B", 10.0, 0.0216, 0.3229), ("3R", 2.0, 1.0, 0.0), ("3R", 10.0, 1.0, 0.0)]


@pytest.mark.parametrize("top,hz,re,im", DC_1KHZ)
def test_dc_response_at_1khz_of_the_notes(top, hz, re, im):
    T = lti.dc_gain(at(hz), DOC, top, discrete=True)
    assert T.real == pytest.approx(re, abs=1e-4) and T.imag == pytest.approx(im, abs=1e-4)


def test_ixx5_dc_and_the_20hz_growth_of_3r():
    # notes "Figs 24-26 (Ixx 5, 2 Hz): 2L out-of-plane 0.053, 3R exact"; "20 Hz: 3R diverges
    # (+1.65 /s)" (sampled loop; the continuous one grows at 1.14 /s)
    T = lti.dc_gain(at(2.0, 5.0), DOC, "2B", discrete=True)
    assert T.imag == pytest.approx(0.053, abs=5e-4)
    assert abs(lti.dc_gain(at(2.0, 5.0), DOC, "3R", discrete=True) - DOC.K_SS3 / (1 + DOC.K_theta * 9.81 / (50 * DOC.K_IA))) < 1e-8
    assert lti.discrete_growth_rate(at(20.0), DOC, "3R") == pytest.approx(1.65, abs=0.005)


def test_3r_boundary_follows_the_cas_bandwidth():
    # notes: "8 / 16 / 32 / 64 Hz CAS: 7.0 / 16.0 / 34.0 / 70.5 Hz" (continuous, Ixx 0). Those
    # are the first points of a 0.5 Hz scan past the boundary: each lies in (ours, ours + 0.5].
    for bw, doc in ((8.0, 7.0), (16.0, 16.0), (32.0, 34.0), (64.0, 70.5)):
        got = lti.onset_roll_hz(at(0.0, **{"actuator.bw_hz": bw}), DOC, "3R")
        assert got <= doc < got + 0.5, (bw, got)


def test_non_rolling_loops_are_the_designs():
    # at zero roll the complex form is the planar loop (the LQR poles, moved a little by the
    # 16 Hz CAS); with the design K_SS the DC gain is exactly 1
    for top in ("2B", "2R", "3B", "3R"):
        assert lti.max_real_part(at(0.0), DOC, top) < -4.0
    for top in ("2B", "3R"):
        assert lti.dc_gain(at(0.0), design_gains(), top) == pytest.approx(1.0, abs=1e-12)


@given(hz=st.floats(-60, 60), U=st.floats(40, 70), ixx=st.floats(0, 5), phi=st.floats(0, 2 * math.pi),
       top=st.sampled_from(["2B", "2R", "3B", "3R"]))
def test_real_body_axis_oracle_has_the_complex_eigenvalues(hz, U, ixx, phi, top):
    # independent construction: the 2n real body-axis matrix (rotations at an arbitrary roll
    # angle) has the complex form's eigenvalues, shifted by -iP into body axes, with conjugates
    s = at(hz, ixx, **{"vehicle.U_mps": U})
    g = design_gains(s.vehicle)
    P = s.vehicle.P_rad_s
    lam = np.linalg.eigvals(lti.complex_continuous(s, g, top).A) - 1j * P
    want = np.concatenate([lam, lam.conj()])
    got = np.linalg.eigvals(lti.real_continuous(s, g, top, phi))
    assert _mismatch(got, want) < 1e-7 * max(1.0, np.abs(want).max())
    z = np.linalg.eigvals(lti.complex_discrete(s, g, top).A)
    got_d = np.linalg.eigvals(lti.real_discrete(s, g, top, phi=phi))
    assert _mismatch(got_d, np.concatenate([z, z.conj()])) < 1e-9


@given(hz=st.floats(-60, 60), U=st.floats(40, 70), ixx=st.floats(0, 5), phi=st.floats(0, 2 * math.pi))
def test_2b_and_2r_are_the_same_lti_system(hz, U, ixx, phi):
    # document IX.B "the two loop topologies are exactly the same": built with explicit
    # rotations at any roll angle, the real closed-loop matrices coincide (continuous and 1 kHz)
    s = at(hz, ixx, **{"vehicle.U_mps": U})
    g = design_gains(s.vehicle)
    assert np.abs(lti.real_continuous(s, g, "2R", phi) - lti.real_continuous(s, g, "2B", phi)).max() < 1e-9
    assert np.abs(lti.real_discrete(s, g, "2R", phi=phi) - lti.real_discrete(s, g, "2B", phi=phi)).max() < 1e-12
    # and the three-loop pair does not (the integrator's frame matters) unless P = 0
    if abs(hz) > 0.5:
        assert np.abs(lti.real_continuous(s, g, "3R", phi) - lti.real_continuous(s, g, "3B", phi)).max() > 1.0


@given(hz=st.floats(0, 60), U=st.floats(40, 70), ixx=st.floats(0, 5), discrete=st.booleans())
def test_3r_dc_gain_is_exactly_one_wherever_stable(hz, U, ixx, discrete):
    # The stabilized integrator is constant only when its input is zero, and the kinematics give
    # q~ = i g A~ / U exactly: T = K_SS / (1 + K_theta g /(U K_IA)) = 1 with the design K_SS.
    s = at(hz, ixx, **{"vehicle.U_mps": U})
    g = design_gains(s.vehicle)
    if lti.is_unstable(s, g, "3R", discrete):
        return
    assert abs(lti.dc_gain(s, g, "3R", discrete) - 1.0) < (1e-7 if discrete else 1e-10)


@given(hz=st.floats(0, 60), U=st.floats(40, 70), ixx=st.floats(0, 5),
       source=st.sampled_from(["document", "design"]))
def test_3b_is_stable_in_continuous_time(hz, U, ixx, source):
    # document conclusion: the body three-loop "under no conditions did the system become unstable"
    s = at(hz, ixx, **{"vehicle.U_mps": U})
    g = document_gains() if source == "document" else design_gains(s.vehicle)
    assert lti.max_real_part(s, g, "3B") < 0.0


@given(hz=st.floats(0.05, 60), U=st.floats(40, 70), ixx=st.floats(0, 5),
       top=st.sampled_from(["2B", "3B"]), discrete=st.booleans())
def test_out_of_plane_error_changes_sign_with_roll_direction(hz, U, ixx, top, discrete):
    # mirror symmetry (y -> -y reverses the roll): T(-P) = conj(T(P)); the error is not zero
    s = at(hz, ixx, **{"vehicle.U_mps": U})
    g = design_gains(s.vehicle)
    t_pos = lti.dc_gain(s, g, top, discrete)
    t_neg = lti.dc_gain(s.with_(**{"vehicle.roll_hz": -hz}), g, top, discrete)
    assert t_neg == pytest.approx(t_pos.conjugate(), abs=1e-9)
    assert t_pos.imag * t_neg.imag < 0.0


def test_analysis_record_and_zeta():
    a = lti.analyse(at(2.0), DOC, "2B")
    assert a.max_re < 0 and a.rho < 1 and a.growth_d == pytest.approx(math.log(a.rho) * 1e3)
    assert a.dc_d.imag == pytest.approx(0.0212, abs=1e-4)
    # zero roll: the two-loop's least damped mode is the designed pair moved a little by the CAS
    assert lti.zeta_min(at(0.0), DOC, "2B") == pytest.approx(0.65, abs=0.1)
    assert lti.zeta_min(at(0.0), DOC, "2B", discrete=True) == pytest.approx(lti.zeta_min(at(0.0), DOC, "2B"), abs=0.01)
    with pytest.raises(ValueError):
        lti.complex_continuous(at(0.0), DOC, "4X")


def test_report_lists_the_tables():
    text = lti.format_report(DEFAULT, DOC, roll_hz=(2.0, 20.0))
    assert "28.80" in text and "24.07" in text and "103.30" in text and "86.60" in text
    assert "0.7346    0.4681" in text and "unstable (growth +1.651 /s)" in text
