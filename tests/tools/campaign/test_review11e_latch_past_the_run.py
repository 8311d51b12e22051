"""Review 11e: ``fault_recovered = false`` (a latched safe state) is met by a fault that is still
on when the run ends, whatever the fsw would do after it.

Session 7 added the boolean reaction key ``fault_recovered`` for latched safe states
(``campaigns/rollout_faults.toml``: the steering hard-over, DEGRADED "latched"). It is false
whenever ``fault_recover_ms`` is missing (tools/campaign/faults.py), and that is missing too
when the run ends before the fault's window does (``n - 1 >= k_off`` fails): nothing after the
fault was seen, yet the key says "not recovered", so a latch requirement holds for a fault
that recovers. ``faults.outside_the_run`` refuses only a window that *starts* at or after the
run's end. Reproduced on 2329d34 with seed 000's roll-rate silence (FAILSAFE 5 ms after the
onset, ACTIVE again once the frames are back: README, "Fault kinds and fault campaigns"): over
[0.1, 0.2) s of a 0.3 s run it recovers (``fault_recovered`` true, a latch requirement fails:
right); over [0.2, 0.5) s of the same run the row passes ``fault_recovered = false``.

What must hold: a latch requirement on a fault whose window outlasts the run is refused when
the campaign is checked (one line), or the row does not pass it (not known: the run ended
first). Fails on 2329d34.
"""

from __future__ import annotations

from tools.campaign import execute, runlist, spec
from tools.errors import UsageError

FILE = """
[campaign]
scenario = "rv_roll_const_q"
set = {{ "run.duration_s" = 0.3 }}
scenario_criteria = false
[[sweep]]
name = "silence"
grid = {{ "fault.silence_from_s" = [{onset}] }}
set = {{ "fault.silence_for_s" = {length} }}
run_criteria = {{ fault_detected = true, fault_safe_state = "FAILSAFE", fault_recovered = false }}
"""


def _fly(tmp_path, onset: float, length: float):
    """The row of a one-row campaign (None when the campaign is refused at check), and its result."""
    path = tmp_path / f"latch_{onset}.toml"
    path.write_text(FILE.format(onset=onset, length=length))
    c = spec.load(path)
    rows = runlist.build(c)
    try:
        runlist.check(c, rows)
    except UsageError as exc:
        assert "\n" not in str(exc)
        return None
    (row,) = rows
    return execute.fly(row.as_task(), "inprocess", c.sweeps[0].run_criteria, None, False, c.scenario_criteria)


def test_the_silence_recovers_when_the_run_outlasts_it(tmp_path):
    result = _fly(tmp_path, 0.1, 0.1)
    assert result is not None
    s = result["summary"]
    assert s["fault_detected"] and s["fault_detect_ms"] == 5.0     # HLTH_RATE_TMO = 5 ms (README)
    assert s["fault_recovered"] is True and not result["passed"]   # not a latch: the requirement fails


def test_a_latch_requirement_is_not_met_by_a_fault_still_on_at_the_end_of_the_run(tmp_path):
    result = _fly(tmp_path, 0.2, 0.3)          # [0.2, 0.5) s of a 0.3 s run
    if result is None:
        return                                  # refused at check: fine
    s = result["summary"]
    assert not result["passed"], (
        f"a silence still on at the run's end passed 'fault_recovered = false' (fault_recover_ms "
        f"{s['fault_recover_ms']}, fault_recovered {s['fault_recovered']}); over [0.1, 0.2) s it recovers")
