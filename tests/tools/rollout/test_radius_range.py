"""No false nose-wheel failure over the rolling-radius design range (+-12 %, issue 9).

The plant's unloaded rolling radius scaled by 0.88-1.12 (``plant.wheel_radius_scale``) while the
flight software keeps its nominal ``AS_RE`` / ``AS_RN``: its nose-wheel cross-check must judge
against the radius it learned (``fsw/apps/rollout/wheel_reference.py``). Before the fix, at 0.88
and 0.90 the healthy nose wheel was declared FAILED 1.7 s after touchdown (the conversion was
still being learned while the main wheels spun up) and the app ran DEGRADED to the end.
In process (tools.inprocess), 3.5 s each: touchdown, learning, brake-on at ~2.06 s and 1.4 s
of braking with the check judging.
"""

from __future__ import annotations

import pytest

from tests.tools.rollout.flights import fly


@pytest.mark.parametrize("scale", [0.88, 0.90, 1.10, 1.12])
def test_no_false_nose_wheel_failure_over_the_radius_range(scale):
    s = fly(**{"plant.wheel_radius_scale": scale, "run.duration_s": 3.5})
    assert s["failures_declared"] == 0 and s["nose_failure_declared_at_s"] is None, scale
    assert s["fsw_degraded_ticks"] == 0 and s["fsw_safe_ticks"] == 0, scale
    assert s["wheel_lock_events"] == 0 and s["plant_wheel_lock_events"] == 0, scale


def test_a_nose_sensor_failing_to_zero_is_still_declared():
    # the cross-check still works once settled: the nose wheel reading 0 from 2.5 s (valid bit
    # set) is declared within its 0.1 s up/down counter (plus the INS's 10 ms hold)
    s = fly(**{"fault.nose_speed_zero_s": 2.5, "run.duration_s": 3.0, "plant.wheel_radius_scale": 0.88})
    assert s["failures_declared"] == 1
    assert 2.5 < s["nose_failure_declared_at_s"] <= 2.62
