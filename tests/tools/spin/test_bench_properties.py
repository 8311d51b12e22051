"""Issue 13 proofs on the bench's own code path (the app and plant IO of a scenario coupled frame
by frame in this process, E2E codecs included, ``tools.inprocess``), with linear aerodynamics:
where the sampled LTI loop is stable the run settles to its DC response, where it is unstable
the run diverges at its growth rate (within 10 %). Drawn over U in [40, 70] m/s, Ixx in
[0, 5] kg m^2, roll rate in [0, 60] Hz and the four topologies; kept to stable loops whose
slowest mode settles within a few seconds (decay 1.0-3.0 /s) and to unstable loops growing at
0.5-5.0 /s over the whole 0-60 Hz (the fit of the loop's modes in tools/spin/summary.py; the
single log slope it replaced read the roll-stabilized three-loop 6-15 % low above ~20 Hz with
Ixx 5, where a stable mode of similar size shares the short linear range, so this proof was
kept below 30 Hz)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.spin import summary as S

DC_TOL = 2e-3  # linear aero: the accelerometer count (1e-3 of 0.5 G) averaged, and the tail of the slowest mode


def fly(sets: dict, duration_s: float) -> dict:
    sc = scenarios.load("spin_2hz", {**{k: str(v) for k, v in sets.items()}, "vehicle.aero": "linear",
                                     "run.duration_s": str(duration_s)})
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    data = np.genfromtxt(buf, delimiter=",", names=True)
    ts = {n: data[n] for n in data.dtype.names}
    return S.metrics(ts, sc.all_settings())


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(top=st.sampled_from(["2B", "2R", "3B", "3R"]), hz=st.floats(0.0, 60.0), U=st.floats(40.0, 70.0),
       ixx=st.floats(0.0, 5.0))
def test_bench_follows_the_lti_prediction(top, hz, U, ixx):
    sets = {"control.topology": top, "vehicle.roll_hz": hz, "vehicle.U_mps": U, "vehicle.Ixx_kgm2": ixx}
    values = scenarios.load("spin_2hz", {k: str(v) for k, v in sets.items()}).all_settings()
    pred = S.lti_prediction(values)
    rate = pred["lti_max_real_per_s"]
    assume((pred["lti_stable"] and 1.0 <= -rate <= 3.0) or (not pred["lti_stable"] and 0.5 <= rate <= 5.0))
    if pred["lti_stable"]:
        s = fly(sets, min(8.0, 9.0 / abs(rate)))   # 9 time constants of the slowest mode
        assert not s["diverged"]
        assert s["final_inplane_frac"] == pytest.approx(pred["lti_dc_inplane"], abs=DC_TOL)
        assert s["final_outofplane_frac"] == pytest.approx(pred["lti_dc_outofplane"], abs=DC_TOL)
    else:
        s = fly(sets, 5.0)
        assert s["diverged"]
        assert s["growth_rate_per_s"] == pytest.approx(rate, rel=0.10)
