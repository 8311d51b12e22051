"""README "`hil analyze roll`": the figures 18/19 on-time, exact eq 40, as printed (0.45 s;
test_analysis.py checks it only through eq 41 plus its lag term)."""

from __future__ import annotations

import pytest

from tools.rv_roll import analysis as ra


def test_figure_18_exact_eq40_on_time():
    # Figure 18: Table I, alpha_t -1 deg, y0 0.005 ft, tau 0.05 s, F0 10 lb, q' 60e3:
    # eq 41 (lag term dropped) 0.31 s, eq 40 exactly 0.45 s
    rep = ra.analyze({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1.0, "F0_lbf": 10.0})
    assert rep.value("T_on_s") == pytest.approx(0.31, abs=0.005)
    assert rep.value("T_on_exact_s") == pytest.approx(0.45, abs=0.005)


def test_example_8_with_the_analog_band_both_verdicts_printed(capsys):
    # README (property proofs): "Example 8 with the analog band shows the converse fails:
    # printed 2.7 < 2.708 'undesirable', exact 2.7 > 2.144 ... (`hil analyze roll` prints both
    # verdicts)"; the bench's no-firing half: test_properties.py::test_example8_printed_form_...
    from tools.cli import main

    argv = ["analyze", "roll", "--set", "q_psf=60e3", "--set", "y0_ft=0.005", "--set", "alpha_t_deg=-0.5",
            "--set", "F0_lbf=100"]
    assert main(argv) == 0
    rows = {ln.split()[0]: ln.split()[1] for ln in capsys.readouterr().out.splitlines()
            if ln.strip() and not ln.lstrip().startswith("-") and len(ln.split()) >= 2}
    assert rows["limit_cycle_lhs"] == "2.7"
    assert rows["limit_cycle_rhs"] == "2.708" and rows["undesirable_limit_cycle"] == "yes"
    assert rows["limit_cycle_rhs_exact"] == "2.144" and rows["undesirable_limit_cycle_exact"] == "no"


def test_exact_switch_off_thrust_at_figure_27s_point():
    # README (Figure 27 bullet, and "limit_cycle_rhs_exact ... agrees with the bench's Fig 27
    # finding"): at Fig 27's point (y0 0.002 ft, alpha_t -0.0087 rad, F0 100 lb, peak q'
    # 76.5e3) the exact thrust at switch-off (eqs 45-46) is -54 lb, where eq 50's Tc << tau
    # form gives the document's -68 (-67.1); the bench's T_D = 0 run switches off at -54 too
    # (tests/tools/rv_roll/test_claims_figures.py::test_fig27_ratio_and_its_nominal_case)
    rep = ra.analyze({"q_psf": 76.5e3, "y0_ft": 0.002, "alpha_t_rad": -0.0087, "F0_lbf": 100.0})
    assert rep.value("Fc_exact_lbf") == pytest.approx(-54, abs=0.5)
    assert rep.value("Fc_lbf") == pytest.approx(-68, rel=0.02)
