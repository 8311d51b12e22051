"""Review 11d: an undetected fault counts as detected at -1 ms in a population statistic.

The fault reaction keys use -1 as "none": ``fault_detect_ms`` is -1 when no safe mode follows
the onset, ``fault_recover_ms`` -1 when the run is not back by its end
(tools/campaign/faults.py). They are "number" keys (``faults.KINDS``), so a population criterion
such as ``max(fault_detect_ms) <= 10`` (every fault detected within 10 ms: the natural
requirement of a fault campaign) is accepted, and the statistic takes the -1 as a latency:
an undetected fault is the *fastest* detection and the criterion holds. Reproduced on 440f690:
a 5 ms silence detection (seed 000: HLTH_RATE_TMO = 5 ms, README "Fault kinds") and a stuck
roll-rate signal (fresh and intact: not detected by design) give ``max(fault_detect_ms)`` = 5,
"holds"; ``p99``, ``mean`` and ``min`` are pulled down the same way, and the histograms plot the
-1 as a value.

Either such a criterion is refused when the campaign is checked (one line), or over these two
runs it does not hold (an undetected fault has no finite latency). Fails on 440f690: it holds.

Adjusted by fix 11d (the lead's brief chose the other way): an undetected fault has *no* latency,
a missing value (None, null in results.parquet), so a latency statistic is judged on the runs
that have one and says how many have none (the report's "runs without a value" column): here
max = 5 ms over 1 run, 1 run without a value. Whether every fault is detected is a criterion of
its own, ``fraction(fault_detected) >= 1`` is refused as one that can never fail, so
``fraction(fault_detected) == 1``: it does not hold here (1 of 2). Fails on 440f690: the stuck
run's latency is -1, entered as a value (0 runs without a value, and min = -1).
"""

from __future__ import annotations

from tools.campaign import execute, population, report, runlist, spec
from tools.errors import UsageError

FILE = """
[campaign]
scenario = "rv_roll_const_q"
set = { "run.duration_s" = 0.4, "fault.for_s" = 0.1 }
scenario_criteria = false
criteria = ["max(fault_detect_ms) <= 10"]
[[sweep]]
name = "silence"
grid = { "fault.silence_from_s" = [0.2] }
set = { "fault.silence_for_s" = 0.1 }
[[sweep]]
name = "stuck"
grid = { "fault.from_s" = [0.2] }
set = { "fault.kind" = "stuck", "fault.signal" = "RATE_SENSOR.ROLL_RATE" }
"""


def test_an_undetected_fault_does_not_meet_a_detection_latency_criterion(tmp_path):
    path = tmp_path / "latency.toml"
    path.write_text(FILE)
    c = spec.load(path)
    rows = runlist.build(c)
    try:
        runlist.check(c, rows)
    except UsageError as exc:
        assert "\n" not in str(exc)
        return
    flown = [execute.fly(r.as_task(), "inprocess", {}, None, False, False)["summary"] for r in rows]
    silence, stuck = flown
    assert silence["fault_detected"] and silence["fault_detect_ms"] == 5.0   # the 5 ms deadline
    assert not stuck["fault_detected"]                                      # by design (README)
    assert stuck["fault_detect_ms"] is None                                 # no latency: missing
    table = [{"passed": True, "fault_detect_ms": s["fault_detect_ms"], "fault_detected": s["fault_detected"]}
             for s in flown]
    ((value, holds, missing),) = report._evaluate(c, table).values()
    assert (value, missing) == (5.0, 1)              # over the detected run only, the other counted
    c.criteria = [population.parse("min(fault_detect_ms) >= 0"), population.parse("fraction(fault_detected) == 1")]
    (low, _, _), (_, every, _) = report._evaluate(c, table).values()
    assert low == 5.0 and not every                  # no -1 latency; and 1 of 2 detected
