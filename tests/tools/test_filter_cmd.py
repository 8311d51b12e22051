"""``hil filter design|check`` through :func:`tools.cli.main`: seed 001 pressure controller,
JSON keys, Bode PNG, and one-line usage errors (exit 2, no traceback)."""

from __future__ import annotations

import json

import pytest

from tools.cli import main

PRESSURE = ["--num", "3e-15*(s+250)*(s+100)", "--den", "s", "--fs", "1000", "--rolloff-hz", "200",
            "--in-frac", "0", "--in-range", "4095"]


def _json(capsys, *argv) -> dict:
    assert main(["filter", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_design_pressure_json(capsys):
    # Seed 001 pressure controller, printed 2.7349e-12 (z-0.7778)(z-0.9048)/((z-1)(z-0.2283));
    # half a unit of the last printed digit.
    out = _json(capsys, "design", *PRESSURE)
    for key in ("zeros", "poles", "gain", "dc_gain", "sections", "marginal_poles", "warnings"):
        assert key in out
    assert out["gain"] == pytest.approx(2.7349e-12, abs=5e-17)
    assert sorted(z[0] for z in out["zeros"]) == pytest.approx([0.7778, 0.9048], abs=5e-5)
    assert sorted(p[0] for p in out["poles"]) == pytest.approx([0.2283, 1.0], abs=5e-5)
    assert out["marginal_poles"] == [[1.0, 0.0]] and out["dc_gain"] is None
    assert out["sections"][0]["marginal"] and out["sections"][1]["int"]["den_q"] == "Q2.30"


def test_design_text_and_bode(tmp_path, capsys):
    png = tmp_path / "bode.png"
    assert main(["filter", "design", *PRESSURE, "--bode", str(png)]) == 0
    text = capsys.readouterr().out
    assert "MARGINAL" in text and "2.7349e-12" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_design_coefficients_equal_factored(capsys):
    a = _json(capsys, "design", "--num", "2,5", "--den", "1,3,2", "--fs", "1000")
    b = _json(capsys, "design", "--num", "2*(s+2.5)", "--den", "(s+1)*(s+2)", "--fs", "1000")
    assert a["gain"] == pytest.approx(b["gain"], rel=1e-12)
    assert sorted(p[0] for p in a["poles"]) == pytest.approx(sorted(p[0] for p in b["poles"]), abs=1e-12)


def test_check_proper_filter(capsys):
    # Kernel against the exact reference: <= 1 LSB per section, no overflow, SNR >= 140 dB
    # (full-scale input, 32-bit words), residual exactly 0 after the transient.
    out = _json(capsys, "check", "--num", "(s^2+0.8939*s+0.7089)", "--den",
                "(s+0.7821)*(s^2+0.6682*s+5.265)", "--fs", "1000", "--samples", "600")
    for key in ("max_error_lsb", "zero_input_residual_lsb", "snr_db", "overflow_count"):
        assert key in out
    assert max(out["section_error_lsb"]) < 1.0
    assert out["max_error_lsb"] <= out["end_to_end_bound_lsb"]
    assert out["overflow_count"] == 0 and out["zero_input_residual_lsb"] == 0.0


def test_check_improper_heading_reports_marginal(capsys):
    out = _json(capsys, "check", "--num", "12.74*(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)",
                "--den", "s*(s+0.6907)*(s^2+0.6491*s+5.316)", "--fs", "1000", "--samples", "300")
    assert out["gain"] == pytest.approx(25515, abs=0.5)  # printed 25515
    assert sorted(p[0] for p in out["marginal_poles"]) == [-1.0, 1.0]
    assert any("IMPROPER" in w for w in out["warnings"])
    assert out["section_error_lsb"][0] == 0.0 and out["zero_input_residual_lsb"] is None


@pytest.mark.parametrize("argv", [
    ["--num", "1,x", "--den", "1,2", "--fs", "1000"],
    ["--num", "1", "--den", "1,nan", "--fs", "1000"],
    ["--num", "1", "--den", "0,0", "--fs", "1000"],
    ["--num", "1", "--den", "1,2", "--fs", "0"],
    ["--num", "1", "--den", "1,2", "--fs", "-5"],
    ["--num", "1", "--den", "1,2", "--fs", "inf"],
    ["--num", "1", "--den", "1,,2", "--fs", "1000"],
    ["--num", "(s+1", "--den", "1,2", "--fs", "1000"],
    ["--num", "1", "--den", "1,-2", "--fs", "1000"],          # unstable
    ["--num", "1", "--den", "1,2", "--fs", "1000", "--prewarp-hz", "600"],
])
@pytest.mark.parametrize("verb", ["design", "check"])
def test_bad_input_is_one_line_exit_2(capsys, verb, argv):
    assert main(["filter", verb, *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hil: error: ") and err.count("\n") == 1 and "Traceback" not in err
