"""Review of issue 13: the summary's LTI prediction with ``control.gains=design`` off the default airframe.

``hil design spin`` has one design parameter, ``CTRL_GAINS``: the LQR tables the fsw flies with
``control.gains=design`` are always designed for the default airframe (U = 50 m/s; the run's
coefficient SOURCE says so), while ``tools.spin.summary.lti_prediction`` predicted with
``design_gains(run's vehicle)``, i.e. gains redesigned for the run's speed, which nobody flies
(the first test failed then); it now reads the gains back from the tables the fsw loads
(``tools.spin.flown``; in a bench run, those the fsw reports in its stats).
With U = 70 m/s the flown three-loop's K_SS (made for 50 m/s) no longer cancels the turn-rate
feedback, so the roll-stabilized three-loop settles at 1.0791 of the command (the LTI loop of
the flown gains) while the summary predicts 1.0 and reports ``agrees_with_lti`` false on a run
that did exactly what its gains imply. Bench code path in this process (tools.inprocess),
linear aero (the LTI model is then exact), 2 Hz roll, 3 s (the slowest mode decays at -5.3 /s).
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from fsw.apps.spin import app as spin_app
from fsw.apps.spin import coefficients as C
from fsw.apps.spin.laws import GAIN_NAMES
from interfaces.can.codec import E2ECodec, dbc_path
from plant_sim.spin.params import DEFAULT
from tests.tools.spin.test_bench_properties import DC_TOL, fly  # the bench proof's own runner and tolerance
from tools import scenario as scenarios
from tools.spin import design
from tools.spin.flown import flown_gains

_FIELDS = ("K_A", "K_q2", "K_SS2", "K_IA", "K_theta", "K_q3", "K_SS3")


def test_lti_prediction_is_for_the_gains_the_fsw_flies():
    s = fly({"control.topology": "3R", "control.gains": "design", "vehicle.U_mps": 70.0}, 3.0)
    assert not s["diverged"]
    assert s["final_inplane_frac"] == pytest.approx(s["lti_dc_inplane"], abs=DC_TOL), \
        f"flown {s['final_inplane_frac']} vs predicted {s['lti_dc_inplane']}"
    assert s["agrees_with_lti"]


def test_the_flown_gains_are_the_loaded_tables_not_a_redesign():
    # gains=design off the default airframe: the tables (made for U = 50 m/s) are what is flown;
    # a redesign for 70 m/s differs by far more than the tables' 2**-30 quantization
    values = scenarios.load("spin_2hz", {"control.gains": "design", "vehicle.U_mps": "70"}).all_settings()
    flown = flown_gains(values)
    at_50, at_70 = design.design_gains(DEFAULT.vehicle), design.design_gains(replace(DEFAULT.vehicle, U_mps=70.0))
    for f in _FIELDS:
        assert getattr(flown, f) == pytest.approx(getattr(at_50, f), rel=2 ** -29), f
    assert abs(flown.K_SS3 / at_70.K_SS3 - 1.0) > 1e-3
    # the app reports the tables it built its laws with, and those are read before any others
    table = spin_app.new_param_table()
    app = spin_app.build(table, None, E2ECodec(dbc_path(spin_app.APP), rx_names=spin_app.RX_NAMES), C)
    stats = app.stats()
    assert stats["gains"] == {n: list(getattr(C, n)) for n in GAIN_NAMES}
    doc = design.document_gains()
    # as fsw.main writes fsw_stats.json ("app": app.stats()); the document tables, whatever the
    # settings say
    reported = flown_gains(values, {"app": stats})
    for f in _FIELDS:
        assert getattr(reported, f) == pytest.approx(getattr(doc, f), rel=2 ** -29), f
