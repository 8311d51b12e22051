"""The spin-up track demand (fsw/apps/rollout/track_demand.py): -sat(K_v dy/dt) from the INS
offset's 1 mm counts every 10 ms (Table 4.1's 100 Hz), through a first-order lag.

Oracles are physics and the lag's closed form, not the code: a constant lateral velocity v gives
``-K_v v`` (rad) in steady state; a step of the velocity reaches ``1 - exp(-n dt / tau)`` of it
after n samples; a 3 deg track error at 50 m/s (50 sin 3 deg = 2.62 m/s) is far beyond the 1 deg
clamp at K_v = 0.02 rad/(m/s) (0.052 rad).
"""

from __future__ import annotations

import math

import pytest

from fsw.apps.rollout.heading import PSI_FINE_LSB_RAD
from fsw.apps.rollout.track_demand import TrackDemand

DT = 0.01      # guidance period (s)
TAU = 0.05     # the chain's smoothing lag (s)
KV = 0.02      # the flight default TRK_KV, rad per m/s
LIM = math.radians(1.0)


def _fly(td: TrackDemand, v_mps: float, n: int, y0_m: float = 0.0) -> list[int]:
    """Feed the INS offset of a constant lateral velocity, as INS_NAV.Y rounds it (1 mm)."""
    return [td.step(round((y0_m + v_mps * DT * k) / 1e-3)) for k in range(n)]


@pytest.mark.parametrize("v", [0.5, -0.3, 0.1])
def test_a_constant_lateral_velocity_gives_minus_kv_v(v):
    out = _fly(TrackDemand(KV, LIM, TAU, DT), v, 100, y0_m=1.0)
    want = -KV * v / PSI_FINE_LSB_RAD
    # 1 s = 20 lag constants: settled; the offset counts repeat every few samples, so average
    # the last 20 (0.2 s); 0.5 % of the value plus a count
    got = sum(out[-20:]) / 20
    assert got == pytest.approx(want, rel=5e-3, abs=1.0)


def test_three_degrees_of_track_error_is_clamped_at_one_degree():
    v = 50.0 * math.sin(math.radians(3.0))
    td = TrackDemand(KV, LIM, TAU, DT)
    out = _fly(td, v, 60)
    assert out[-1] == -round(LIM / PSI_FINE_LSB_RAD)       # moving right (+y): heading left
    assert _fly(TrackDemand(KV, LIM, TAU, DT), -v, 60)[-1] == round(LIM / PSI_FINE_LSB_RAD)
    assert td.limit_count > 0


def test_the_lag_reaches_one_minus_exp_minus_one_after_tau():
    # 1 m/s from rest: y counts 0, 0, 10, 20, ... (the first sample is the start, no velocity)
    td = TrackDemand(KV, LIM, TAU, DT)
    out = _fly(td, 1.0, 1 + 5)                 # then 5 samples = one tau of velocity 1 m/s
    want = -KV * 1.0 * (1.0 - math.exp(-5 * DT / TAU)) / PSI_FINE_LSB_RAD
    assert out[0] == 0
    assert out[-1] == pytest.approx(want, rel=2e-3)


def test_zero_gain_is_no_demand_and_reset_takes_the_next_offset_as_start():
    assert set(_fly(TrackDemand(0.0, LIM, TAU, DT), 2.0, 30)) == {0}
    td = TrackDemand(KV, LIM, TAU, DT)
    _fly(td, 0.5, 30)
    td.reset()
    assert td.step(5000) == 0                  # a 5 m jump across a reset is not a velocity
    assert td.step(5000) == 0


def test_bad_configuration_is_refused():
    for args in ((-0.1, LIM, TAU, DT), (KV, 0.0, TAU, DT), (KV, LIM, 0.0, DT), (KV, LIM, TAU, 0.0)):
        with pytest.raises(ValueError):
            TrackDemand(*args)
