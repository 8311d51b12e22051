"""``hil design spin --lqr LOOP=Q_A,R --poles LOOP=P1,...``: the design's weights and poles.

Issue 13: gains "designed at design time (``hil design spin``: LQR weights or pole placement,
printed gains by default) into the app's generated coefficient file". Each test writes a file
with ``--out``, loads it as the fsw does (:func:`fsw.main.load_coefficients`) and reads the
gains back from its integer tables (:mod:`tools.spin.flown`), so what is checked is what the fsw
would fly. Closed-loop poles are computed here from those gains and the pitch plant, not by the
design's own back-substitution.
"""

from __future__ import annotations

import numpy as np
import pytest

from fsw.main import load_coefficients
from fsw.apps.spin.laws import GAIN_NAMES
from plant_sim.spin.params import DEFAULT, G_MPS2
from tools.cli import main as hil
from tools.spin.flown import gains_of_tables

V = DEFAULT.vehicle


def _design(tmp_path, *argv):
    out = tmp_path / "c.py"
    assert hil(["design", "spin", *argv, "--out", str(out)]) == 0
    module = load_coefficients("spin", str(out))
    return module, gains_of_tables({n: getattr(module, n) for n in GAIN_NAMES})


def _pitch():
    # notes section 1: alpha' = Z_alpha/(m U) alpha + q, q' = M_alpha/I alpha + M_delta/I delta,
    # A = Z_alpha alpha/(m g) (G)
    return (V.Z_alpha_n_rad / (V.m_kg * V.U_mps), V.M_alpha_nm_rad / V.I_kgm2, V.M_delta_nm_rad / V.I_kgm2,
            V.Z_alpha_n_rad / (V.m_kg * G_MPS2))


def closed_loop_poles(g):
    """Eigenvalues of the non-rolling pitch loop of each autopilot with gains ``g`` (laws.py:
    two-loop ``delta = K_A (K_SS A_c - A) + K_q q``; three-loop ``xi' = K_IA (K_SS A_c - A) +
    K_theta q``, ``delta = xi + K_q q``), states (alpha, q) and (alpha, q, xi)."""
    a, b, c, ca = _pitch()
    two = np.array([[a, 1.0], [b - c * g.K_A * ca, c * g.K_q2]])
    three = np.array([[a, 1.0, 0.0], [b, c * g.K_q3, c], [-g.K_IA * ca, g.K_theta, 0.0]])
    return np.sort_complex(np.linalg.eigvals(two)), np.sort_complex(np.linalg.eigvals(three))


def test_the_notes_lqr_weights_give_back_the_printed_gains(tmp_path):
    # notes section 1: rho2 = 16.681 G^2/rad^2 and rho3 = 0.29185 G^2 s^2/rad^2 reproduce the
    # printed K_A = .165, K_q = .2197 (two-loop) and K_theta = 2.42, K_q = .2594, K_SS = 1.345
    # (section VIII), each within half a unit of its last printed digit; weights (Q_A, R) enter as
    # R/Q_A only, so 2,33.362 is the same design as 1,16.681
    module, g = _design(tmp_path, "--lqr", "two=2,33.362", "--lqr", "three=1,0.29185")
    for got, printed, half in ((g.K_A, 0.165, 5e-4), (g.K_q2, 0.2197, 5e-5), (g.K_theta, 2.42, 5e-3),
                               (g.K_q3, 0.2594, 5e-5), (g.K_SS3, 1.345, 5e-4)):
        assert abs(got - printed) <= half, (got, printed)
    assert g.K_IA == pytest.approx(1.3762, abs=1e-4)          # notes: the illegible K_IA
    assert module.DESIGN == {"CTRL_GAINS": 1.0}                 # the design gain set
    assert "--lqr two=1,16.681 --lqr three=1,0.29185" in module.SOURCE["gains"]   # the choice, recorded


def test_other_weights_move_the_gains(tmp_path):
    # a heavier fin weight is a softer two-loop: smaller K_A (LQR: the cost of fin grows)
    _, soft = _design(tmp_path, "--lqr", "two=1,100")
    _, notes = _design(tmp_path, "--set", "control.gains=design")
    assert soft.K_A < 0.8 * notes.K_A
    assert soft.K_theta == notes.K_theta                       # the three-loop keeps the notes' weight


def test_placed_poles_are_where_asked(tmp_path):
    # two-loop at 3 Hz, zeta 0.7; three-loop a real pole at -20 /s and 2.5 Hz, zeta 0.6 [C]
    # chosen: away from both LQR designs (notes: -8.934 +- 10.389i; -10.339, -5.192 +- 10.418i)
    w2, z2, w3, z3 = 2 * np.pi * 3.0, 0.7, 2 * np.pi * 2.5, 0.6
    p2 = complex(-z2 * w2, w2 * np.sqrt(1 - z2 ** 2))
    p3 = complex(-z3 * w3, w3 * np.sqrt(1 - z3 ** 2))
    module, g = _design(tmp_path, "--poles", f"two={p2},{p2.conjugate()}",
                        "--poles", f"three=-20,{p3},{p3.conjugate()}")
    two, three = closed_loop_poles(g)
    # the gains are quantized to 2**-30 relative (design.quantize): poles within 1e-6 relative
    assert two == pytest.approx(np.sort_complex([p2, p2.conjugate()]), rel=1e-6)
    assert three == pytest.approx(np.sort_complex([-20.0, p3, p3.conjugate()]), rel=1e-6)
    assert "--poles two=" in module.SOURCE["gains"] and "--poles three=-20.0," in module.SOURCE["gains"]


def test_the_notes_poles_place_the_lqr_gains(tmp_path):
    # notes section 1: the LQR closed loops are -8.934 +- 10.389i (two-loop) and -10.339,
    # -5.192 +- 10.418i (three-loop), printed to 3 decimals: placing them gives the printed gains
    # back to ~1e-3 relative (the poles' rounding)
    _, g = _design(tmp_path, "--poles", "two=-8.934+10.389j,-8.934-10.389j",
                   "--poles", "three=-10.339,-5.192+10.418j,-5.192-10.418j")
    assert g.K_A == pytest.approx(0.165, rel=1e-3) and g.K_q2 == pytest.approx(0.2197, rel=1e-3)
    assert g.K_theta == pytest.approx(2.42, rel=1e-3) and g.K_q3 == pytest.approx(0.2594, rel=1e-3)


@pytest.mark.parametrize("argv, says", [
    (["--lqr", "two=1"], "expected two numbers Q_A,R"),
    (["--lqr", "two=1,x"], "expected two numbers Q_A,R"),
    (["--lqr", "four=1,2"], "LOOP two or three"),
    (["--lqr", "two=0,2"], "positive and finite"),
    (["--lqr", "three=1,-1"], "positive and finite"),
    (["--lqr", "two=1,inf"], "positive and finite"),
    (["--poles", "two=-1+2j"], "has 2 closed-loop poles, not 1"),
    (["--poles", "three=-1,-2"], "has 3 closed-loop poles, not 2"),
    (["--poles", "two=-1+2j,-1-3j"], "conjugate pairs"),
    (["--poles", "two=1+2j,1-2j"], "left half-plane"),
    (["--poles", "two=-1,0"], "left half-plane"),
    (["--poles", "two=-1,abc"], "a pole is a number"),
    (["--poles", "two"], "expected LOOP=P1,P2"),
    (["--lqr", "two=1,2", "--poles", "two=-1,-2"], "given twice"),
    (["--set", "control.gains=document", "--lqr", "two=1,2"], "need control.gains=design"),
    (["--check", "--lqr", "two=1,2"], "takes no --set, --cg, --out, --lqr or --poles"),
])
def test_bad_weights_and_poles_are_one_line_usage_errors(argv, says, capsys):
    assert hil(["design", "spin", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and "\n" not in err, err


def test_an_app_without_weights_refuses_them(capsys):
    assert hil(["design", "rollout", "--lqr", "two=1,2"]) == 2
    assert "takes no --lqr or --poles" in capsys.readouterr().err
