"""``hil analyze roll`` through :func:`tools.cli.main`: the worked examples of seed 000 in
the text and JSON views, missing inputs, and one-line usage errors (exit 2, no traceback).

Worked-example values are checked to 2 % (the document prints 3 significant figures).
"""

from __future__ import annotations

import json

import pytest

from tools.cli import main


def _json(capsys, *sets: str) -> dict:
    argv = ["analyze", "roll", "--json"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_example_5_case_1_json(capsys):
    # Ex 5 case 1 (eqs 27/28): T1 = 0.151 s, T2 = 0.0897 s at q' = 35e3.
    out = _json(capsys, "q_psf=35e3", "y0_ft=0.01", "alpha_t_deg=-1", "Lu_lbft=20",
                "CN_theta_per_deg=2.5e-2")
    assert out["outputs"]["T1_s"] == {"value": pytest.approx(0.151, rel=0.02),
                                      "equation": "27", "unit": "s"}
    assert out["outputs"]["T2_s"]["value"] == pytest.approx(0.0897, rel=0.02)
    assert out["inputs"]["q_psf"] == {"value": 35e3, "unit": "lb/ft^2", "source": "given"}
    assert out["inputs"]["Ix_slugft2"]["source"] == "default"
    assert out["missing"]["T_on_s"] == ["F0_lbf"]


def test_example_7_json(capsys):
    # Ex 7 (eq 32): L_u >= 97.5 lb ft at q' = 35e3 (A = 7.46), T_sd = 0.03, pc - pa = 12.
    out = _json(capsys, "q_psf=35e3", "y0_ft=0.01", "alpha_t_deg=-1", "Tsd_s=0.03",
                "Lu_lbft=100")
    assert out["outputs"]["Lu_dead_time_limit_lbft"]["value"] == pytest.approx(97.5, rel=0.02)
    assert out["outputs"]["dead_time_unstable"]["value"] is True


def test_example_8_json(capsys):
    # Ex 8 (eqs 49, 50, 54): Tc 0.034 s, F_c -68 lb; printed RHS 3.676, physics 2.708.
    out = _json(capsys, "q_psf=60e3", "y0_ft=0.005", "alpha_t_deg=-0.5", "F0_lbf=100",
                "pa=15", "pb=17")
    o = out["outputs"]
    assert o["Tc_s"]["value"] == pytest.approx(0.034, rel=0.02)
    assert o["Fc_lbf"]["value"] == pytest.approx(-68, rel=0.02)
    assert o["limit_cycle_lhs"]["value"] == pytest.approx(1.125)
    assert o["limit_cycle_rhs_doc"]["value"] == pytest.approx(3.676, rel=0.02)
    assert o["limit_cycle_rhs"]["value"] == pytest.approx(2.708, rel=0.002)
    assert o["undesirable_limit_cycle"]["value"] is True


def test_text_view_lists_outputs_and_missing_inputs(capsys):
    # Ex 3 (eq 12): L_DC = 16.3 at q'max; nothing about thrust given.
    assert main(["analyze", "roll", "--set", "q_psf=76.5e3", "--set", "y0_ft=0.01",
                 "--set", "alpha_t_deg=-1"]) == 0
    text = capsys.readouterr().out
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("L_dc_lbft"))
    assert float(line.split()[1]) == pytest.approx(16.3, rel=0.02)
    assert line.split()[-1] == "12"
    assert "needs F0_lbf" in text and "T_on_s" in text
    assert "needs theta_deg" in text


def test_unbounded_value_is_null_in_json(capsys):
    # Figure 24: 2 rm F0 = 10 lb ft < A = 16: T2 unbounded (spin-up), a note says why.
    out = _json(capsys, "q_psf=76.5e3", "y0_ft=0.01", "alpha_t_rad=-0.0174", "F0_lbf=10")
    assert out["outputs"]["T2_s"]["value"] is None
    assert any("spins up" in n for n in out["notes"])


@pytest.mark.parametrize("argv, needle", [
    (["--set", "q_psf=abc"], "not a number"),
    (["--set", "q_psf"], "KEY=VALUE"),
    (["--set", "nonsense=1"], "unknown input"),
    (["--set", "Ix_slugft2=-0.225"], "Ix_slugft2 must be > 0"),
    (["--set", "pd=18"], "pa < pb < pc < pd"),
    (["--set", "pa=14"], "pa < pb < pc < pd"),
    (["--set", "pb=21"], "pa < pb < pc < pd"),
    (["--set", "q_psf=1", "--set", "q_psf=2"], "given twice"),
    (["--set", "F0_lbf=inf"], "finite"),
    (["--phase-plane", "/tmp/never.png"], "needs q_psf"),
    (["--bogus"], "unrecognized"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, needle):
    assert main(["analyze", "roll", *argv]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hil: error:")
    assert needle in lines[0]
    assert "Traceback" not in cap.err


def test_analyze_needs_a_sub_verb(capsys):
    assert main(["analyze"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_help_documents_keys_and_json_shape(capsys):
    with pytest.raises(SystemExit) as info:
        main(["analyze", "roll", "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for word in ("q_psf", "alpha_t_deg", "TD_s", "T_star_s", '"missing"', '"equation"'):
        assert word in text


def test_phase_plane_option_writes_png(capsys, tmp_path):
    # Figure 18 parameters; the report states the simulated cycle times.
    png = tmp_path / "fig18.png"
    assert main(["analyze", "roll", "--set", "q_psf=60e3", "--set", "y0_ft=0.005",
                 "--set", "alpha_t_deg=-1", "--set", "F0_lbf=10",
                 "--phase-plane", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "phase plane written" in capsys.readouterr().out


def test_phase_plane_unwritable_path_is_usage_error(capsys, tmp_path):
    bad = tmp_path / "no_such_dir" / "x.png"
    assert main(["analyze", "roll", "--set", "q_psf=60e3", "--set", "y0_ft=0.005",
                 "--set", "alpha_t_deg=-1", "--set", "F0_lbf=10",
                 "--phase-plane", str(bad)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
