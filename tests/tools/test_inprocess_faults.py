"""tools.inprocess skips FrameFaults when no fault is set: the run is the same either way.

README "Benchmarks": without faults the in-process loop encodes the sensor frames itself and
does not call :class:`plant_sim.faults.FrameFaults` (which, with no fault set, passes every
frame through unchanged). The oracle is the run digest (:mod:`interfaces.can.digest`): the
same run through FrameFaults with a fault that is set but never reached (its window starts
after the run's end) must give the same digests, tick for tick; and a fault that is reached
must change them (so the comparison can fail).
"""

from __future__ import annotations

from tools import scenario
from tools.inprocess import InProcessRun

TICKS = 1500  #: 1.5 s of rv_roll_const_q: 1500 RATE_SENSOR and 150 THRUST_AIR frames


def _digests(overrides: dict) -> tuple[str, str, bool]:
    run = InProcessRun(scenario.load("rv_roll_const_q", overrides))
    assert run.run(TICKS) == TICKS
    return run.digest_fsw.hexdigest, run.digest_plant.hexdigest, run.faults.active


def test_fault_free_bypass_gives_the_digests_of_the_faults_path():
    plain = _digests({})
    # a bias fault from t = 5 s: FrameFaults is active (every frame goes through it) but alters nothing
    unreached = _digests({"fault.kind": "bias", "fault.bias": 1.0, "fault.from_s": 5.0, "fault.for_s": 1.0})
    assert not plain[2] and unreached[2]
    assert plain[:2] == unreached[:2]


def test_a_reached_fault_changes_the_digests():
    plain = _digests({})
    # the same bias from t = 0.5 s: the roll-rate frames differ from then on
    reached = _digests({"fault.kind": "bias", "fault.bias": 1.0, "fault.from_s": 0.5, "fault.for_s": 0.5})
    assert reached[2]
    assert plain[0] != reached[0] and plain[1] != reached[1]
