"""Review 11e: a ``[classify]`` rule ``not (...)`` holds for a run that has no value for its key.

``engine.classify`` says "a rule that cannot be evaluated for this run (a key it lacks or has no
value for ...) does not hold for it". Fix 11d made the fault latencies missing values (None) for
a fault nothing detected; ``expr`` answers a comparison with None False (tools/campaign/expr.py,
``left is None or right is None``), and ``not`` turns that False into True. So
``in_time = "not (fault_detect_ms > 10)"`` classifies an *undetected* fault as detected in
time, the first class of the report and of the sweep maps. ``fault_detect_ms <= 10`` (no
``not``) is correctly not in_time. Reproduced on 2329d34: ``in_time``.

What must hold: a rule over a key with no value for the run does not hold for it (the next rule
classifies it). Fails on 2329d34.
"""

from __future__ import annotations

from types import SimpleNamespace

from tools.campaign import engine, expr


def _campaign(*rules):
    return SimpleNamespace(classify=[(name, text, expr.parse(text)) for name, text in rules])


def test_a_negated_comparison_on_a_missing_latency_does_not_hold():
    undetected = {"fault_detected": False, "fault_detect_ms": None}     # faults.py: a missing value
    plain = _campaign(("in_time", "fault_detect_ms <= 10"), ("other", "true"))
    assert engine.classify(plain, undetected) == "other"                # right on 2329d34
    negated = _campaign(("in_time", "not (fault_detect_ms > 10)"), ("other", "true"))
    assert engine.classify(negated, {"fault_detect_ms": 50.0}) == "other"
    assert engine.classify(negated, undetected) == "other", "an undetected fault classified as detected in time"
