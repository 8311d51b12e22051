"""Review 11d: a fault whose window opens after the run has ended is flown, and "passes".

A fault set's row is judged by its required reaction (``run_criteria``, e.g. ``fault_detected =
false`` for the faults an app is documented not to detect: campaigns/*_faults.toml). A
``fault.from_s`` (or ``fault.silence_from_s``) at or beyond ``run.duration_s`` injects nothing,
yet the row is accepted and passes: reproduced on 440f690 with a 0.3 s run, a delay of 20 ticks
from 5.0 s and a silence from 5.0 s, each requiring ``fault_detected = false``: both rows pass,
``fault_detected`` false, ``fault_recover_ms`` 0, ``injected_silenced`` 0, and the report's fault
table lists them as faults not detected. A fault campaign with a time grid that outruns the
scenario (a typo, a shorter scenario) thus reports every "undetected by design" fault as
verified without flying any of them.

A window of zero length (``fault.for_s = 0``) is the same: nothing injected, the row passes.

Either the campaign is refused when its rows are checked (one line: the fault starts after the
run ends) or such a row does not pass its fault requirement. Fails on 440f690: the row passes.
"""

from __future__ import annotations

import pytest

from tools.campaign import execute, runlist, spec
from tools.errors import UsageError

FILE = """
[campaign]
scenario = "rv_roll_const_q"
set = {{ "run.duration_s" = 0.3, "fault.for_s" = 0.2 }}
scenario_criteria = false
[[sweep]]
name = "late"
grid = {{ "{key}" = [5.0] }}
set = {set}
run_criteria = {{ fault_detected = false }}
"""


@pytest.mark.parametrize("key, fixed", [
    ("fault.from_s", '{ "fault.kind" = "delay", "fault.ticks" = 20 }'),
    ("fault.silence_from_s", '{ "fault.silence_for_s" = 0.2 }'),
])
def test_a_fault_after_the_end_of_the_run_is_refused_or_not_passed(tmp_path, key, fixed):
    path = tmp_path / "late.toml"
    path.write_text(FILE.format(key=key, set=fixed))
    c = spec.load(path)
    rows = runlist.build(c)
    try:
        runlist.check(c, rows)
    except UsageError as exc:
        assert "\n" not in str(exc)
        return
    (row,) = rows
    result = execute.fly(row.as_task(), "inprocess", c.sweeps[0].run_criteria, None, False, c.scenario_criteria)
    assert not result["passed"], result["summary"]


EMPTY = """
[campaign]
scenario = "rv_roll_const_q"
set = { "run.duration_s" = 0.3 }
scenario_criteria = false
[[sweep]]
name = "empty_window"
grid = { "fault.from_s" = [0.1] }
set = { "fault.kind" = "delay", "fault.ticks" = 20, "fault.for_s" = 0.0 }
run_criteria = { fault_detected = false }
"""


def test_a_fault_window_of_zero_length_is_refused_or_not_passed(tmp_path):
    # the same vacuous pass: [from, from + 0) injects nothing (reproduced on 440f690: passes)
    path = tmp_path / "empty.toml"
    path.write_text(EMPTY)
    c = spec.load(path)
    rows = runlist.build(c)
    try:
        runlist.check(c, rows)
    except UsageError as exc:
        assert "\n" not in str(exc)
        return
    (row,) = rows
    result = execute.fly(row.as_task(), "inprocess", c.sweeps[0].run_criteria, None, False, c.scenario_criteria)
    assert not result["passed"], result["summary"]
