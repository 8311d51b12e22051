"""Figure by figure (notes section 3, "[N, nonlinear atan aero, 0.5 G]"): the fixed-point laws on
the nonlinear plant with the document gains reproduce the notes' numbers of seed 002's figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant_sim.spin.params import DEFAULT
from tools.spin import lti, sim
from tools.spin.design import document_gains

DOC = document_gains()


def at(hz, ixx=0.0, **more):
    return DEFAULT.with_(**{"vehicle.roll_hz": hz, "vehicle.Ixx_kgm2": ixx, **more})


@pytest.mark.parametrize("top,overshoot,t90,fin_deg", [("2B", 0.072, 0.176, 11.1), ("3R", 0.089, 0.278, 4.0)])
def test_figs_3_to_6_non_rolling_step(top, overshoot, t90, fin_deg):
    # notes: "Figs 3-6 (no roll, 1 G): two-loop overshoot 7.2 %, t90 0.176 s, fin peak 11.1 deg;
    # three-loop 8.9 %, 0.278 s, 4.0 deg; out-of-plane exactly 0". Fin peak: the fin position
    # (ours 11.2 deg for the two-loop; its command starts at K_A K_SS = 14.2 deg).
    r = sim.run(at(0.0), top, DOC, 1.0j, 1.0)
    m = sim.step_metrics(r)
    assert m["overshoot"] == pytest.approx(overshoot, abs=0.001)
    assert m["t90_s"] == pytest.approx(t90, abs=0.001)
    assert m["fin_peak_deg"] == pytest.approx(fin_deg, abs=0.15)
    assert np.abs(r.a_stab.real).max() == 0.0


def test_figs_7_to_14_at_0p2_hz():
    # notes: "3B in-plane 0.9965, out-of-plane 0.0614; the others' out-of-plane peaks <= 0.004"
    s = at(0.2)
    r3b = sim.run(s, "3B", DOC, 0.5j, 3.0)
    T = r3b.steady(0.2)
    assert T.real == pytest.approx(0.9965, abs=5e-4) and T.imag == pytest.approx(0.0614, abs=5e-4)
    # ours: 2B 0.00401 (in the transient), 3R 0.0021; the notes' "<= 0.004" is printed to 1 digit
    for top in ("2B", "3R"):
        r = sim.run(s, top, DOC, 0.5j, 3.0)
        assert np.abs(r.ratio.imag).max() < 0.0045, top


def test_figs_15_to_21_at_2_hz():
    # notes: "3B 0.735 / 0.468 (significantly worse), 2L out-of-plane 0.0212, 3R no error"
    s = at(2.0)
    got = {top: sim.run(s, top, DOC, 0.5j, 2.5).steady(0.5) for top in ("2B", "3B", "3R")}
    assert got["3B"] == pytest.approx(complex(0.735, 0.468), abs=1e-3)
    assert got["2B"].imag == pytest.approx(0.0212, abs=2e-4)
    assert abs(got["3R"] - 1.0) < 5e-4  # printed K_SS = 1.345: 0.99999 with linear aero


def test_figs_22_23_at_5_g():
    # notes: "normalised means as at 0.5 G ... the two-loop fin command starts at ~71 deg"
    s = at(2.0)
    r5 = sim.run(s, "2B", DOC, 5.0j, 2.0)
    r05 = sim.run(s, "2B", DOC, 0.5j, 2.0)
    assert math.degrees(abs(r5.fin_cmd[0])) == pytest.approx(71.1, abs=0.1)
    assert r5.steady(0.5) == pytest.approx(r05.steady(0.5), abs=2e-3)


def test_figs_24_to_26_ixx5_at_2_hz():
    # notes: "2L out-of-plane 0.053, 3R exact"
    s = at(2.0, 5.0)
    assert sim.run(s, "2B", DOC, 0.5j, 2.5).steady(0.5).imag == pytest.approx(0.053, abs=1e-3)
    assert abs(sim.run(s, "3R", DOC, 0.5j, 3.0).steady(0.5) - 1.0) < 1e-3


def test_fig_27_at_20_hz_3r_diverges_the_others_hold():
    # notes: "20 Hz: 3R diverges (+1.65 /s), 2L and 3B stable" (Ixx 0)
    s = at(20.0, **{"vehicle.aero": "linear"})
    r = sim.run(s, "3R", DOC, 1e-3j, 4.0, stop_above_fin_rad=0.5 * s.actuator.limit_rad)
    dev = r.a_stab - lti.dc_gain(s, DOC, "3R", discrete=True) * r.command
    half = len(r.t) // 2
    assert sim.growth_rate(r.t[half:], dev[half:]) == pytest.approx(1.65, abs=0.02)
    for top in ("2B", "3B"):  # stable: the deviation from the DC response decays (2B is slow here)
        assert lti.spectral_radius(at(20.0), DOC, top) < 1.0
        r = sim.run(at(20.0), top, DOC, 0.5j, 2.0)
        dev = r.a_stab - lti.dc_gain(at(20.0), DOC, top, discrete=True) * r.command
        assert sim.growth_rate(r.t[1000:], dev[1000:]) < -0.5, top


def test_figs_27_28_at_10_hz_3r_slow_3b_nearly_lost():
    # notes "Figs 27-28, Ixx 0, 10 Hz: 3R stable but slow (settles 0.74 s), 3B in-plane 0.022,
    # 2L 0.992 / 0.105"; the settling time is the 5 % one (ours 0.741 s; 2 %: 1.21 s)
    s = at(10.0)
    runs = {top: sim.run(s, top, DOC, 0.5j, 3.0) for top in ("2B", "3B", "3R")}
    got = {top: r.steady(0.1) for top, r in runs.items()}
    assert got["2B"] == pytest.approx(complex(0.992, 0.105), abs=1e-3)
    assert got["3B"].real == pytest.approx(0.022, abs=1e-3)
    assert abs(got["3R"] - 1.0) < 2e-3
    r = runs["3R"]
    outside = np.nonzero(np.abs(r.ratio - 1.0) > 0.05)[0]
    assert r.t[outside[-1] + 1] == pytest.approx(0.74, abs=0.01)


def test_steady_ripple_comes_from_the_atan_aerodynamics():
    # notes: "a steady ripple of ~1.6-2.1e-4 at 4P from the non-isotropic atan aero (gone with
    # linear aero)", "ripple grows" at 2 Hz, and at 5 G "ripple ~96x (it scales with alpha^2)".
    # Half peak-to-peak of |A~/A~c| over the last roll period at 2 Hz: ours 2.0e-4 (2B).
    def ripple(cmd, aero):
        tail = sim.run(at(2.0, **{"vehicle.aero": aero}), "2B", DOC, cmd, 3.0).ratio[-500:]
        return (np.abs(tail).max() - np.abs(tail).min()) / 2

    small = ripple(0.5j, "atan")
    assert 1.6e-4 <= small <= 2.1e-4
    assert ripple(5.0j, "atan") / small == pytest.approx(96, rel=0.05)
    assert ripple(0.5j, "linear") < 0.02 * small
