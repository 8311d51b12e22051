"""Review 11e: a fault of zero magnitude "happens" and verifies the absence of a reaction.

Fix 11d closed review 11d's "a fault that never happens passes": a fault row whose run criteria
require a reaction also needs ``fault_injected``, true when any of the plant's
``faults_injected`` counts is non-zero (``faults.nothing_injected``). But those counts are of
frames the fault *touched*, not of frames it *changed*: ``fault.bias``, ``fault.drift_per_s``
and ``fault.noise`` default to 0 (plant_sim/faults.py), and a ``bias`` / ``drift`` / ``noise``
sweep that forgets its magnitude adds 0 to each of its 100 frames, counts them ``altered``,
passes ``fault_injected`` and so "verifies" ``fault_detected = false``. The run is bit for bit
the run without any fault (the same ``digest_fsw``, ``digest_plant`` and truth log: the oracle
below), so nothing was injected. Reproduced on 2329d34 with seed 000 over [0.1, 0.2) s of a
0.3 s run: each of the three rows passes, ``injected_altered`` 100.

What must hold: such a fault set is refused when the campaign is checked (one line), or its row
does not pass a reaction requirement. Fails on 2329d34.
"""

from __future__ import annotations

import pytest

from tools.campaign import execute, runlist, spec
from tools.errors import UsageError

FILE = """
[campaign]
scenario = "rv_roll_const_q"
set = {{ "run.duration_s" = 0.3 }}
scenario_criteria = false
[[sweep]]
name = "{kind}"
grid = {{ "fault.from_s" = [0.1] }}
set = {{ "fault.kind" = "{kind}", "fault.for_s" = 0.1, "fault.signal" = "RATE_SENSOR.ROLL_RATE" }}
run_criteria = {{ fault_detected = false }}
"""


def _fly(task: dict, criteria: dict) -> dict:
    return execute.fly(task, "inprocess", criteria, None, False, False)


@pytest.mark.parametrize("kind", ["bias", "drift", "noise"])
def test_a_fault_that_changes_nothing_does_not_verify_no_reaction(tmp_path, kind):
    path = tmp_path / f"{kind}.toml"
    path.write_text(FILE.format(kind=kind))
    c = spec.load(path)
    (row,) = runlist.build(c)
    try:
        runlist.check(c, [row])
    except UsageError as exc:
        assert "\n" not in str(exc)
        return                                                    # refused at check: fine
    result = _fly(row.as_task(), c.sweeps[0].run_criteria)
    clean = _fly({"run_id": "clean", "scenario": c.scenario, "settings": {"run.duration_s": 0.3}}, {})
    for key in ("digest_fsw", "digest_plant"):                    # nothing was injected: the same run
        assert result["summary"][key] == clean["summary"][key]
    assert result["timeseries_sha256"] == clean["timeseries_sha256"]
    assert not result["passed"], (
        f"{kind} of magnitude 0 (the run without a fault, bit for bit) passed fault_detected = false; "
        f"injected {({k: v for k, v in result['summary'].items() if k.startswith('injected_')})}")
