"""Review 11c: a campaign row passes where ``hil run`` of the same settings does not.

Issue 11: "Each run is the same lockstep run as `hil run`". ``hil run`` adds to every lockstep
run the criterion ``wire_clean`` (tools/run_cmd.py, ``tools.summary.wire_criterion``: the
receivers counted exactly the injected faults, no tick gap); the campaign's ``execute.fly``
judges a row by the scenario's ``[criteria]`` and the campaign's run criteria only, in process
and with ``--bus`` alike (it recomputes the verdict from ``hil run``'s summary). Reproduced on
398f724: ``hil run rv_roll_const_q --set run.duration_s=1.0 --set fault.for_s=0.1 --set
fault.from_s=0.3 --set fault.kind=reorder --set fault.every=12 --set fault.ticks=9`` prints
"criterion wire_clean ... FAILED (actual {'frames_lost': 128, ..., 'out_of_order': 8})", "NOT
PASSED", exit 1 (a frame 9 ticks late is past the E2E sequence window: the codec docstring);
the same row in a campaign: ``passed = True``. ``hil campaign refly`` does not compare
``passed``, so it says "matches the row".
"""

from __future__ import annotations

import pytest

from tools.campaign import execute

TASK = {"run_id": "reorder9", "scenario": "rv_roll_const_q",
        "settings": {"run.duration_s": 1.0, "fault.for_s": 0.1, "fault.from_s": 0.3, "fault.kind": "reorder",
                     "fault.every": 12, "fault.ticks": 9}}


def test_an_in_process_row_is_judged_as_hil_run_judges_it():
    result = execute.fly(TASK, "inprocess", {}, None)
    assert result["summary"]["frames_lost"] == 128          # the premise: 8 late frames x 16 (plant_sim/faults.py)
    assert result["passed"] is False                         # hil run: wire_clean FAILED, NOT PASSED


@pytest.mark.slow
def test_a_bus_row_is_judged_as_its_own_hil_run_judged_it():
    result = execute.fly(TASK, "bus", {}, None)
    assert result["how"] == "bus" and result["summary"]["frames_lost"] == 128
    assert result["passed"] is False
