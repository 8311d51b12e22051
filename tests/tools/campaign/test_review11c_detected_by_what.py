"""Review 11c: the fault x outcome table does not say by what a fault was detected.

Issue 11: "The report is a table fault x outcome: detected (by what, in how many ms), the safe
state reached, the run's criteria." The table of tools/campaign/faults.py has the ms, the safe
mode's name and the E2E / duplicate counters, but not what detected the fault, although the fsw
says it in the event that changed its mode (rv_roll: "FAILSAFE: roll rate stale, thrusters off"
for a silence, "FAILSAFE: roll rate corrupt or invalid, thrusters off" for a value it refused;
fsw/apps/rv_roll/app.py). On 398f724 a 50 ms silence's row reads
"| silence | fault.silence_from_s=0.2 | 5 | FAILSAFE | 45 | 0 | 0 | 0 | fault_detected True | yes |": a stale input
and a corrupt one look the same.
"""

from __future__ import annotations

from tools.campaign import engine, execute, report, results, runlist, spec

CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
set = { "run.duration_s" = 0.4, "fault.silence_for_s" = 0.05 }
collect = ["fault_detected", "fault_detect_ms", "fault_safe_state", "fault_safe_ms", "fault_recover_ms",
           "integrity_errors", "duplicates"]
[[sweep]]
name = "silence"
grid = { "fault.silence_from_s" = [0.2] }
run_criteria = { fault_detected = true }
"""


def test_the_fault_table_names_what_detected_the_fault(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    c = spec.load(path)
    (row,) = runlist.build(c)
    result = execute.fly(row.as_task(), "inprocess", c.sweeps[0].run_criteria, None)
    assert result["summary"]["fault_safe_state"] == "FAILSAFE"      # the premise: detected
    results.ResultTable(tmp_path / "results.parquet").append(engine.record(c, row, result, engine.varied_keys(c)))
    report.write(c, tmp_path)
    line = next(ln for ln in (tmp_path / "report.md").read_text().splitlines() if ln.startswith("| silence |"))
    assert "stale" in line, f"no detecting reason in {line!r}"
