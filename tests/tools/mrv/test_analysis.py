"""Seed 003 design analysis: the (7-1) schedule, loop margins against closed forms and the
notes' numbers, and the analyze() report."""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from plant_sim.mrv.settings import MrvSettings
from tools.mrv import analysis as A


@pytest.fixture(scope="module")
def report():
    return A.analyze(MrvSettings.from_overrides({"actuator.wn_hz": 15.0}))


def test_desired_wn_schedule_reading_a():
    # (7-1) reading A (notes section 1): 3 below 1000 psf, 3 sqrt(qbar / 1000) between,
    # 3 sqrt(10) = 9.487 above 10,000 psf (the surviving "3JIo")
    assert A.desired_wn(500.0) == pytest.approx(3.0)
    assert A.desired_wn(1000.0) == pytest.approx(3.0)
    assert A.desired_wn(4000.0) == pytest.approx(6.0)
    assert A.desired_wn(10_000.0) == pytest.approx(9.486833, abs=1e-6)
    assert A.desired_wn(11_000.0) == pytest.approx(3.0 * math.sqrt(10.0))


def _inner_pm_closed_form(k, hz, zeta, delay):
    """Independent of python-control: crossover of |k A(jw) / jw| = 1 by Brent, exact delay."""
    wn = 2 * math.pi * hz

    def servo(w):
        return wn * wn / complex(wn * wn - w * w, 2 * zeta * wn * w)

    wc = brentq(lambda w: k * abs(servo(w)) / w - 1.0, 1.0, 1e3)
    phase = -90.0 + math.degrees(np.angle(servo(wc))) - math.degrees(wc * delay)
    return 180.0 + phase


@pytest.mark.parametrize("hz, k, notes_pm", [(20.0, 30.0, 57.0), (10.0, 30.0, 37.0), (10.0, 40.0, 21.0)])
def test_inner_loop_phase_margin(hz, k, notes_pm):
    # notes section 1 [N]: inner PM 57 deg with 20 Hz actuators, 37 deg with 10 Hz at 7.5 ms
    # effective delay, kp = kq = kr = 30 rad/s; "40 leaves 21 deg at 10 Hz"
    design = A.LoopDesign(k_rate=k)
    pm = A.phase_margin_deg(A.inner_loop(hz, 0.707, design))
    assert pm == pytest.approx(_inner_pm_closed_form(k, hz, 0.707, design.fast_delay_s), abs=0.05)
    assert pm == pytest.approx(notes_pm, abs=1.0)


def test_outer_loop_phase_margins():
    # ideal inner loop: L = wn^2 / (s (s + 2 wn)) (zeta = 1) crosses over at
    # w^2 / wn^2 = sqrt(5) - 2 with PM = 90 - atan(w / (2 wn)) = 76.35 deg at every wn
    x = math.sqrt(math.sqrt(5.0) - 2.0)
    ideal = 90.0 - math.degrees(math.atan(x / 2.0))
    for wn in (3.0, 6.0, 9.487):
        assert A.phase_margin_deg(A.outer_loop(wn, None)) == pytest.approx(ideal, abs=1e-6)
    # the inner loop's lag and the slow loop's delay take margin away, more at higher wn
    pms = [A.phase_margin_deg(A.outer_loop(A.desired_wn(q), 20.0)) for q in (1000, 4000, 11000)]
    assert ideal > pms[0] > pms[1] > pms[2] > 60.0


def test_report_keys_and_document_numbers(report):
    json.dumps(report)  # JSON-able
    # notes section 2: NP / l_v at phi_a = 0
    nps = {(r["alpha_deg"], r["phia_deg"]): r["value"] for r in report["neutral_point_frac"]}
    for a, v in ((0, 0.6900), (5, 0.6907), (8, 0.6813), (10, 0.6750), (12, 0.6697), (15, 0.6633),
                 (20, 0.6555)):
        assert nps[(a, 0.0)] == pytest.approx(v, abs=5e-4)
    cma = report["cm_alpha_per_rad"]
    assert set(cma) == {"0.68", "0.69", "0.70"}
    assert all(v > 0 for v in cma["0.70"])  # section 8: unstable at all angles of attack
    assert all(v < 0 for v in cma["0.68"][:8])  # stable at small alpha
    assert abs(cma["0.69"][0]) < 1e-3 and cma["0.69"][10] > 0.03  # neutral, then unstable
    # notes: worst trim |d_i| for aT <= 15 deg: 1.9 / 6.3 / 12.5 deg
    for cg, v in (("0.68", 1.9), ("0.69", 6.3), ("0.70", 12.5)):
        assert report["trim_max_abs_deg"][cg] == pytest.approx(v, abs=0.4)
    # notes: det N in [1.000, 1.008], max |N - I| 0.13 for aT <= 16 deg
    assert 1.0 - 1e-9 <= report["det_N_min"] <= 1.0 + 1e-6
    assert report["det_N_max"] <= 1.008
    assert report["max_abs_N_minus_I"] == pytest.approx(0.13, abs=0.01)
    assert set(report["interp_error_max"]) == set(A.tables.FIELDS)
    assert math.degrees(report["interp_error_max"]["daatk_ref"]) < 0.05
    # margins: the document's qbar points and actuators plus the settings' 15 Hz
    rows = {(r["qbar_psf"], r["actuator_hz"]): r for r in report["margins"]}
    assert set(rows) == {(q, h) for q in (1000.0, 4000.0, 11000.0) for h in (20.0, 15.0, 10.0)}
    assert rows[(1000.0, 20.0)]["inner_pm_deg"] == pytest.approx(57.0, abs=1.0)
    assert rows[(1000.0, 10.0)]["inner_pm_deg"] == pytest.approx(37.0, abs=1.0)
    assert rows[(11000.0, 20.0)]["wn_rad_s"] == pytest.approx(9.487, abs=1e-3)
    assert 37.0 < rows[(4000.0, 15.0)]["inner_pm_deg"] < 57.0
    geo = report["geometry"]
    assert geo["s_ref_ft2"] == pytest.approx(5.410, abs=5e-4)
    assert geo["weight_lbm"] == pytest.approx(1687, abs=1)
