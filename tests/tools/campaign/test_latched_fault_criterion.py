"""A latched safe state as a fault requirement: ``fault_recovered = false``.

Since fix 11d a run not back in its pre-fault mode by its end has ``fault_recover_ms`` missing
(None), not -1; ``campaigns/rollout_faults.toml`` required ``fault_recover_ms = -1.0`` for the
steering hard-over and runaway (the steering monitor latches DEGRADED: fsw/apps/rollout, the
file's comments), so after that fix its four rows failed on a reaction that was right (found by
flying the file whole: 32 of 36). The requirement is now the boolean ``fault_recovered``, and a
negative latency requirement, which no run can meet, is refused when the campaign is checked.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.campaign import execute, runlist, spec
from tools.errors import UsageError

ROOT = Path(__file__).resolve().parents[3]

FILE = """
[campaign]
scenario = "rollout_normal"
set = {{ "run.duration_s" = 0.8 }}
scenario_criteria = false
[[sweep]]
name = "hardover"
grid = {{ "fault.from_s" = [0.1] }}
set = {{ "fault.kind" = "hardover", "fault.actuator" = "STEER_CMD.DELTA_S", "fault.hardover" = "max", "fault.for_s" = 0.5 }}
run_criteria = {{ fault_detected = true, fault_safe_state = "DEGRADED", {recovery} }}
"""


def _campaign(tmp_path, recovery):
    path = tmp_path / "latched.toml"
    path.write_text(FILE.format(recovery=recovery))
    c = spec.load(path)
    return c, runlist.build(c)


def test_a_negative_latency_requirement_is_refused_with_the_key_to_use(tmp_path):
    c, rows = _campaign(tmp_path, "fault_recover_ms = -1.0")
    with pytest.raises(UsageError) as exc:
        runlist.check(c, rows)
    assert "\n" not in str(exc.value)
    assert "fault_recovered = false" in str(exc.value)


def test_the_latched_steering_hardover_passes_fault_recovered_false_and_fails_true(tmp_path):
    # rollout_faults.toml: STR_FAIL_TIME 0.3 s after the hard-over at 0.1 s -> DEGRADED, latched
    c, rows = _campaign(tmp_path, "fault_recovered = false")
    runlist.check(c, rows)
    (row,) = rows
    result = execute.fly(row.as_task(), "inprocess", c.sweeps[0].run_criteria, None, False, c.scenario_criteria)
    assert result["passed"], result["summary"].get("criteria")
    assert result["summary"]["fault_recovered"] is False
    assert result["summary"]["fault_recover_ms"] is None
    flipped = {**c.sweeps[0].run_criteria, "fault_recovered": True}
    again = execute.fly(row.as_task(), "inprocess", flipped, None, False, c.scenario_criteria)
    assert not again["passed"]


def test_no_shipped_fault_campaign_requires_a_negative_latency():
    for path in sorted((ROOT / "campaigns").glob("*_faults.toml")):
        c = spec.load(path)
        for s in c.sweeps:
            for key in ("fault_detect_ms", "fault_safe_ms", "fault_recover_ms"):
                want = s.run_criteria.get(key)
                top = max(want) if isinstance(want, list) else want
                assert top is None or top >= 0, (path.name, s.name, key, want)
