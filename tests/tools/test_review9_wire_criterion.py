"""Review of issue 9: ``wire_clean`` with an injected fault accepts a receiver that counted nothing.

README: "Every lockstep run also has the automatic criterion ``wire_clean`` ... (with an injected
fault: exactly the frames the fault accounts for)". ``tools.summary.wire_criterion`` requires
``frames_lost`` in ``[0, dropped + silenced]``, so a run with 50 frames dropped one at a time
(``fault.drop_every=10``: every drop is an isolated gap the alive counter sees) passes with 0
lost frames counted, i.e. with a flight software whose lost-frame counter is broken. Measured
(``hil run rv_roll_const_q --duration 0.5 --set fault.drop_every=10``, 0bbe9dc): dropped 50,
frames_lost 49 (the last drop has no later frame to reveal it). FAILS on the current code.
"""

from __future__ import annotations

from tools.summary import wire_criterion


def _summary(frames_lost: int) -> dict:
    # the fields of that run's summary.json that wire_criterion reads
    return {"frames_lost": frames_lost, "integrity_errors": 0, "duplicates": 0, "out_of_order": 0, "tick_gaps": 0,
            "faults_injected": {"silenced": 0, "corrupted": 0, "dropped": 50, "altered": 0, "delayed": 0,
                                "duplicated": 0, "hardover": 0},
            "settings": {"fault.drop_every": 10, "fault.sensor_frame": "RATE_SENSOR"}}


def test_the_measured_run_passes():
    assert wire_criterion(_summary(49))["ok"]


def test_isolated_drops_that_nobody_counted_fail_the_wire_criterion():
    assert not wire_criterion(_summary(0))["ok"], "50 isolated drops, 0 counted, and wire_clean passed"
