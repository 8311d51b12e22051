"""Review 11c: a fault from t = 0 is reported "not recovered" although the fsw recovered.

tools/campaign/faults.py: ``fault_recover_ms`` is -1 "when it is not back by the end of the
run", measured to the mode "the run was in just before the onset". With the onset at tick 0
there is no tick before it, and both readers (``_from_timeline``: ``pre`` stays None;
``_from_log``: no row before) then give -1. A fault set gridded over ``fault.from_s`` from 0 (a
natural grid) fails a ``fault_recover_ms = [0, 50]`` requirement at its first point. On 398f724,
rv_roll, 50 ms of frame silence: from 0.001 s FAILSAFE 5 ms after the onset for 45 ms and
``fault_recover_ms`` 0.0; from 0.0 s the same 45 ms of FAILSAFE, ACTIVE again to the end of
the run, and ``fault_recover_ms`` -1.0. Every app starts in its mode 0 and rv_roll's fsw enters
ACTIVE at tick 0 (its events), so the mode to come back to is known.
"""

from __future__ import annotations

from tools.campaign import execute


def _keys(from_s: float) -> dict:
    st = {"run.duration_s": 0.5, "fault.silence_from_s": from_s, "fault.silence_for_s": 0.05}
    r = execute.fly({"run_id": "z", "scenario": "rv_roll_const_q", "settings": st}, "inprocess", {}, None)
    return {k: v for k, v in r["summary"].items() if k.startswith("fault_")}


def test_a_fault_from_the_first_tick_that_ends_in_the_nominal_mode_is_recovered():
    late, first = _keys(0.001), _keys(0.0)
    assert late["fault_recover_ms"] == 0.0 and late["fault_safe_ms"] == first["fault_safe_ms"] == 45.0  # premise
    assert first["fault_recover_ms"] >= 0.0
