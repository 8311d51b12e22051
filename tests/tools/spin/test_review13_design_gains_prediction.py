"""Review of issue 13: the summary's LTI prediction with ``control.gains=design`` off the default airframe.

``hil design spin`` has one design parameter, ``CTRL_GAINS``: the LQR tables the fsw flies with
``control.gains=design`` are always designed for the default airframe (U = 50 m/s; the run's
coefficient SOURCE says so), while ``tools.spin.summary.lti_prediction`` predicts with
``design_gains(run's vehicle)``, i.e. gains redesigned for the run's speed, which nobody flies.
With U = 70 m/s the flown three-loop's K_SS (made for 50 m/s) no longer cancels the turn-rate
feedback, so the roll-stabilized three-loop settles at 1.0791 of the command (the LTI loop of
the flown gains) while the summary predicts 1.0 and reports ``agrees_with_lti`` false on a run
that did exactly what its gains imply. Bench code path in this process (tools.inprocess),
linear aero (the LTI model is then exact), 2 Hz roll, 3 s (the slowest mode decays at -5.3 /s).
"""

from __future__ import annotations

import pytest

from tests.tools.spin.test_bench_properties import DC_TOL, fly  # the bench proof's own runner and tolerance


@pytest.mark.xfail(strict=True, reason="issue 13 open: with control.gains=design off the default airframe the summary's LTI prediction redesigns gains the fsw does not fly")
def test_lti_prediction_is_for_the_gains_the_fsw_flies():
    s = fly({"control.topology": "3R", "control.gains": "design", "vehicle.U_mps": 70.0}, 3.0)
    assert not s["diverged"]
    assert s["final_inplane_frac"] == pytest.approx(s["lti_dc_inplane"], abs=DC_TOL), \
        f"flown {s['final_inplane_frac']} vs predicted {s['lti_dc_inplane']}"
    assert s["agrees_with_lti"]
