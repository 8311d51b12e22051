"""``hil analyze spin``: the JSON contract and the numbers of the design notes (section 3 table,
section 1 closed loops) and the document (bandwidths ~2.0 / ~1.8 Hz, printed gains)."""

from __future__ import annotations

import json

import pytest

from tools.cli import main as hil


def _json(capsys, *sets):
    args = ["analyze", "spin", "--json"]
    for s in sets:
        args += ["--set", s]
    assert hil(args) == 0
    return json.loads(capsys.readouterr().out)


def test_json_contract_and_default_airframe(capsys):
    r = _json(capsys, "roll_hz=2,20")
    assert set(r["airframe"]) == {"m_kg", "I_kgm2", "Ixx_kgm2", "U_mps", "Z_alpha_n_rad", "M_alpha_nm_rad",
                                  "M_delta_nm_rad", "actuator_hz"}
    assert r["airframe"]["actuator_hz"] == 16.0 and r["airframe"]["U_mps"] == 50.0
    # section VIII, printed gains
    assert r["gains"]["two_loop"]["K_A"] == 0.165 and r["gains"]["two_loop"]["K_q"] == 0.2197
    assert r["gains"]["three_loop"]["K_theta"] == 2.42 and r["gains"]["three_loop"]["K_SS"] == 1.345
    # notes section 1: K_SS(2L) = 1.5036, K_IA = 1.3762 (the illegible ones, from the LQR)
    assert r["gains"]["two_loop"]["K_SS"] == pytest.approx(1.5036, abs=1e-4)
    assert r["gains"]["three_loop"]["K_IA"] == pytest.approx(1.3762, abs=1e-4)
    # document: bandwidths ~2.0 Hz and ~1.8 Hz; notes: design-model pairs 2.18 Hz and 1.85 Hz
    assert r["bandwidth_hz"]["two_loop"] == pytest.approx(2.18, abs=0.01)
    assert r["bandwidth_hz"]["three_loop"] == pytest.approx(1.85, abs=0.01)
    assert r["bandwidth_hz"]["two_loop"] == pytest.approx(2.0, rel=0.10)
    assert r["bandwidth_hz"]["three_loop"] == pytest.approx(1.8, rel=0.05)
    assert set(r["topologies"]) == {"2B", "2R", "3B", "3R"}
    assert r["topologies"]["2B"] == r["topologies"]["2R"]
    row = {t: {a["roll_hz"]: a for a in r["topologies"][t]["at"]} for t in r["topologies"]}
    # notes section 3: DC at 1 kHz, 2 Hz: 2L (0.9997, 0.0212), 3B (0.7346, 0.4681); 3R 20 Hz unstable
    assert row["2B"][2.0]["dc_inplane"] == pytest.approx(0.9997, abs=1e-4)
    assert row["2B"][2.0]["dc_outofplane"] == pytest.approx(0.0212, abs=1e-4)
    assert row["3B"][2.0]["dc_inplane"] == pytest.approx(0.7346, abs=1e-4)
    assert row["3B"][2.0]["dc_outofplane"] == pytest.approx(0.4681, abs=1e-4)
    assert row["3R"][20.0]["dc_inplane"] is None and row["3R"][20.0]["max_real_per_s"] > 0
    assert row["3R"][20.0]["growth_1khz_per_s"] == pytest.approx(1.65, abs=0.01)
    # 3R: DC exactly 1 in continuous time; sampled with the body ZOH it is 1 to 1.5e-6 at 2 Hz
    assert row["3R"][2.0]["dc_inplane"] == pytest.approx(1.0, abs=1e-5)
    assert row["3R"][2.0]["dc_outofplane"] == pytest.approx(0.0, abs=1e-5)


@pytest.mark.parametrize("ixx, onsets", [
    # notes section 3 table: (continuous, 1 kHz) onset per topology; None = stable to 150 Hz
    (0.0, {"2B": (28.8, 24.07), "3B": (None, None), "3R": (15.85, 14.71)}),
    (5.0, {"2B": (None, 103.3), "3B": (None, 86.6), "3R": (7.27, 7.11)}),
])
def test_onsets_of_the_notes(capsys, ixx, onsets):
    r = _json(capsys, f"Ixx_kgm2={ixx}", "roll_hz=0")
    for top, (cont, disc) in onsets.items():
        got = r["topologies"][top]
        for have, want in ((got["onset_hz_continuous"], cont), (got["onset_hz_1khz"], disc)):
            if want is None:
                assert have is None, (top, have)
            else:
                assert have == pytest.approx(want, abs=0.02), top


def test_plots_and_usage_errors(tmp_path, capsys):
    locus, dc = tmp_path / "locus.png", tmp_path / "dc.png"
    fly = tmp_path / "fly.png"
    assert hil(["analyze", "spin", "--set", "roll_hz=10", "--locus", str(locus), "--dc", str(dc),
                "--fly", str(fly)]) == 0
    assert locus.stat().st_size > 1000 and dc.stat().st_size > 1000 and fly.stat().st_size > 1000
    assert "onset" in capsys.readouterr().out
    assert hil(["analyze", "spin", "--set", "nosuch=1"]) == 2
    assert hil(["analyze", "spin", "--set", "gains=maybe"]) == 2
    assert hil(["analyze", "spin", "--set", "U_mps=fast"]) == 2
    r = _json(capsys, "gains=design", "roll_hz=0")
    assert r["gains"]["source"] == "design" and r["gains"]["two_loop"]["K_A"] == pytest.approx(0.165, rel=1e-4)
