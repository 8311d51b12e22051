"""A campaign row records a criterion that holds only because it is not judged on such a run.

``max_deadline_miss_fraction`` is judged in realtime runs only (tools/summary.py
``deadline_criterion``: a row flown in process is not paced on the wall clock); elsewhere it holds,
marked ``judged: False``. Review 15e: the row's ``criteria`` said plain True, its table row
nothing, so a campaign's "passed" could not be told from one judged. The row now names it:
``not_judged`` in the result, ``not_judged_criteria`` in the table (tools/campaign/results.py).
"""

from __future__ import annotations

from tools.campaign import engine, runlist, spec
from tests.tools.test_review15b_campaign_deadline_criterion import _with_criterion

SMALL = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_a_criterion_not_judged_in_process_is_named_in_the_row(tmp_path, monkeypatch):
    from tools.campaign.execute import fly

    name = _with_criterion(tmp_path, monkeypatch, "max_deadline_miss_fraction = 0.0")
    result = fly({"run_id": "r15e-0", "scenario": name, "settings": {"run.duration_s": 0.05}}, "inprocess", {}, None)
    assert result["criteria"]["max_deadline_miss_fraction"] is True   # holds: not judged in process
    assert result["not_judged"] == ["max_deadline_miss_fraction"], result
    path = tmp_path / "c.toml"
    path.write_text(SMALL)
    c = spec.load(path)
    (row,) = runlist.build(c)
    assert engine.record(c, row, result, [])["not_judged_criteria"] == "max_deadline_miss_fraction"
    judged = {**result, "not_judged": []}   # a row where every criterion was judged names none
    assert engine.record(c, row, judged, [])["not_judged_criteria"] == ""
