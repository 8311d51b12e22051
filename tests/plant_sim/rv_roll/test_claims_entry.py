"""README "q'(t) and V(t): the Castor entry" and the eq-23 column of the Figures 22-27 table,
to the digits the README prints (the module's own tests bound the same numbers loosely).

Document values: peak 76.5e3 lbf/ft^2 at 33 s (eq 20), the points of Examples 1-2 and eq 20
(2.65e3 at 20 s, 17.0e3 at 25.5 s, 19.56e3 at 26 s), the Gaussian integral of eqs 21-22.
"""

from __future__ import annotations

import math

import pytest

from plant_sim.rv_roll.entry_trajectory import default_profile, document_residuals, q_integral
from plant_sim.rv_roll.io import make_profile
from tools.rv_roll import analysis as ra

CN, S, RM = 1.433, 0.852, 0.5  # Table I: CN_theta /rad, reference area ft^2, nozzle arm ft


@pytest.fixture(scope="module")
def profile():
    return default_profile()


def test_peak_time_and_ground_time_as_printed(profile):
    # README: the peak falls at 31.8 s, the ground is reached at 47.4 s (printed to 0.1 s)
    assert profile.t_peak_s == pytest.approx(31.8, abs=0.05)
    assert profile.t_ground_s == pytest.approx(47.4, abs=0.05)
    assert profile.beta_lb_ft2 == pytest.approx(1260, abs=0.5)  # "beta = 1260 lbf/ft^2"


@pytest.mark.parametrize("label, printed_pct, q_model", [
    ("Example 1", +5, 2.78e3),           # "+5% at 20 s (2.78e3 vs 2.65e3)"
    ("Example 2", +31, None),            # "+31% at 25.5 s"
    ("eq 20 second point", +35, None),   # "+35% at 26 s"
    ("peak (eq 20)", -8, None),          # "-8% at 33 s"
])
def test_residuals_as_printed(label, printed_pct, q_model):
    # README residuals are printed to whole percent: each within half a percent of its value
    res = {r.label: r for r in document_residuals().points}[label]
    assert 100 * res.rel_error == pytest.approx(printed_pct, abs=0.5)
    if q_model is not None:
        assert res.q_model_psf == pytest.approx(q_model, abs=0.005e3)


def test_our_eq23_minimum_is_10_percent_above_the_gaussian_one(profile):
    # README: our eq-23 minimum integrates our q'(t), 8.97e5 lbf s/ft^2, where the document used
    # its Gaussian fit, 8.14e5 (eqs 21-22: 76.5e3 * 6.0 * sqrt(pi)); eq 23 is linear in the
    # integral, so the minimum is 10 % above (not 9 %, as the README said before)
    ours = q_integral(profile, 0.0, profile.duration_s)
    assert ours == pytest.approx(8.97e5, abs=0.005e5)
    assert ra.Q_INTEGRAL_GAUSSIAN_PSF_S == pytest.approx(76.5e3 * 6.0 * math.sqrt(math.pi), rel=1e-3)
    ratio = (ra.impulse_min(CN, S, 0.002, -0.0087, RM, ours)
             / ra.impulse_min(CN, S, 0.002, -0.0087, RM))
    assert 100 * (ratio - 1) == pytest.approx(10, abs=0.5)


@pytest.mark.parametrize("y0, alpha, printed", [
    (0.002, -0.0087, 38.1),   # Figures 22, 26, 27
    (0.005, +0.0174, 190.5),  # Figure 23
    (0.01, -0.0174, 381.0),   # Figures 24, 25
])
def test_eq23_column_of_the_figures_table(profile, y0, alpha, printed):
    # README table, "eq 23 min over our q'": eq 23 with Table I and our q' integral, 0.1 lbf s
    ours = q_integral(profile, 0.0, profile.duration_s)
    assert ra.impulse_min(CN, S, y0, alpha, RM, ours) == pytest.approx(printed, abs=0.05)


def test_env_profile_setting_selects_the_profile():
    # README: env.profile=gaussian flies eq 20 (peak 76.5e3 at 33 s), constant flies env.q_psf
    base = {"env.q_psf": 20e3, "env.V_fps": 2e4, "run.duration_s": 5.0}
    g = make_profile({**base, "env.profile": "gaussian"}, 1e-3)
    assert g.at_time(33.0)[0] == pytest.approx(76.5e3, rel=1e-9)
    assert g.at_time(20.0)[0] == pytest.approx(76.5e3 * math.exp(-0.0278 * 13.0 ** 2), rel=1e-3)  # eq 20
    c = make_profile({**base, "env.profile": "constant"}, 1e-3)
    assert c.at_tick(0)[0] == c.at_tick(4000)[0] == 20e3
    b = make_profile({**base, "env.profile": "ballistic"}, 1e-3)
    assert b.t_peak_s == default_profile().t_peak_s


def test_the_documents_analog_runs_spent_17_to_37_percent_more_than_its_bound():
    # README: "The document's analog runs spent 17-37% more than its own bound": Figures 22,
    # 23, 26 printed impulses (48, 204, 44 lb s) over their printed eq-23 minima (35, 174, 35)
    excess = [100 * (spent / bound - 1) for spent, bound in ((48, 35), (204, 174), (44, 35))]
    assert min(excess) == pytest.approx(17, abs=0.5) and max(excess) == pytest.approx(37, abs=0.5)
