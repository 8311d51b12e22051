"""Sensitivity ranking: Sobol' indices from the campaign's own design, Spearman's rho."""

from __future__ import annotations

import pytest

from tools.campaign import runlist, sensitivity, spec

SOBOL = """
[campaign]
scenario = "rv_roll_const_q"
seed = 5
[dispersions]
"vehicle.y0_ft" = { dist = "uniform", lo = 0.0, hi = 0.01 }
"thruster.F0_lbf" = { dist = "uniform", lo = 5.0, hi = 15.0 }
[sensitivity]
method = "sobol"
sobol_n = 512
"""


def _rows(tmp_path, f) -> list[dict]:
    path = tmp_path / "s.toml"
    path.write_text(SOBOL)
    c = spec.load(path)
    rows = []
    for r in runlist.build(c):
        u1 = r.settings["vehicle.y0_ft"] / 0.01
        u2 = (r.settings["thruster.F0_lbf"] - 5.0) / 10.0
        rows.append({"index": r.index, "set.vehicle.y0_ft": r.settings["vehicle.y0_ft"],
                     "set.thruster.F0_lbf": r.settings["thruster.F0_lbf"], "y": f(u1, u2)})
    return c, rows


def test_sobol_indices_of_a_linear_model(tmp_path):
    # y = 2 u1 + u2, u uniform: Var = (4 + 1) / 12, so S1 = ST = 4/5 and 1/5 (closed form, no interaction)
    c, rows = _rows(tmp_path, lambda u1, u2: 2.0 * u1 + u2)
    assert len(rows) == 512 * (2 + 2)   # Saltelli's design without second order: N (D + 2)
    entries, notes = sensitivity.sobol(rows, runlist.sobol_problem(c), ["y"])
    assert not notes
    by = {e["input"]: e for e in entries}
    assert by["vehicle.y0_ft"]["S1"] == pytest.approx(0.8, abs=0.05)
    assert by["vehicle.y0_ft"]["ST"] == pytest.approx(0.8, abs=0.05)
    assert by["thruster.F0_lbf"]["S1"] == pytest.approx(0.2, abs=0.05)
    assert [e["input"] for e in entries] == ["vehicle.y0_ft", "thruster.F0_lbf"]  # ranked by ST


def test_sobol_refuses_an_incomplete_design(tmp_path):
    c, rows = _rows(tmp_path, lambda u1, u2: u1)
    entries, notes = sensitivity.sobol(rows[:-1], runlist.sobol_problem(c), ["y"])
    assert entries == [] and "every run of the design" in notes[0]


def test_spearman_ranks_the_driving_input_first(tmp_path):
    # y depends on u2 only through a monotone map: |rho| = 1 for it (ranks identical)
    c, rows = _rows(tmp_path, lambda u1, u2: u2 ** 3)
    ranked = sensitivity.spearman(rows, ["vehicle.y0_ft", "thruster.F0_lbf"], ["y"])
    assert ranked[0]["input"] == "thruster.F0_lbf" and ranked[0]["rho"] == pytest.approx(1.0)
    assert abs(ranked[1]["rho"]) < 0.1


def test_spearman_sees_an_effect_even_in_the_setting(tmp_path):
    # y = |u1 - 1/2|: a deviation either way matters (a touchdown crab left or right). The signed
    # rho of u1 is near 0 (the rank correlation of an even function over a symmetric sample);
    # |u1 - median| orders y exactly: rho = 1, ranked first
    c, rows = _rows(tmp_path, lambda u1, u2: abs(u1 - 0.5) + 0.01 * u2)
    ranked = sensitivity.spearman(rows, ["vehicle.y0_ft", "thruster.F0_lbf"], ["y"])
    assert ranked[0]["input"] == "vehicle.y0_ft" and ranked[0]["form"] == "abs(x - median)"
    assert ranked[0]["rho"] > 0.95 and ranked[1]["form"] == "x"


def test_a_text_dispersion_is_named_as_not_ranked(tmp_path):
    # Spearman's rho needs an order: a choice of strings is left out of the ranking, and said
    from tools.campaign import report, results

    path = tmp_path / "c.toml"
    path.write_text('[campaign]\nscenario = "rv_roll_const_q"\nruns = 6\nseed_key = "gust.seed"\n'
                    'collect = ["roll_rate_max_rad_s"]\n[dispersions]\n'
                    '"vehicle.y0_ft" = { dist = "uniform", lo = 0.002, hi = 0.008 }\n'
                    '"control.mode" = { dist = "choice", values = ["a", "b"] }\n')
    c = spec.load(path)
    table = results.ResultTable(tmp_path / "results.parquet")
    for r in runlist.build(c):
        table.append({"run_id": r.run_id, "index": r.index, "scenario": r.scenario, "sweep": "",
                      "settings_json": r.settings_json, "seed": r.seed, "passed": True, "class": "", "wall_s": 1.0,
                      "worker": "w", "how": "inprocess", "set.vehicle.y0_ft": r.settings["vehicle.y0_ft"],
                      "set.control.mode": r.settings["control.mode"],
                      "roll_rate_max_rad_s": 1000.0 * r.settings["vehicle.y0_ft"]})
    report.write(c, tmp_path)
    text = (tmp_path / "report.md").read_text()
    assert "| roll_rate_max_rad_s | 1 | vehicle.y0_ft |" in text
    assert "Not ranked (text values, no order for a rank correlation): control.mode." in text
