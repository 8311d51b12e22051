"""Review of issue 12 (c): a level start whose trim iteration did not converge is accepted.

A level start (``entry.level = 1``: ``mrv_roll90``, ``mrv_sideslip``, ``mrv_imu_loss``) trims
level flight at ``entry.h_ft`` / ``entry.v_fps`` (``plant_sim.mrv.level.level_flight_state``:
20 fixed-point steps on the lift, slope CN_alpha(0) = 2.47 /rad) and is refused with one line
when there is no trim ("the vehicle has no level trim there", ``plant_sim.mrv.io``): but only
when the elevon trim of the last iterate raises; the lift balance itself is never checked.
At 80 kft and 1000 ft/s (the range's lower edge; qbar 43 psf) the required lift is far beyond
the airframe's: 1050-2500 ft/s are refused, yet at 1000 ft/s the iterate lands, by its large
steps, on alpha = -20.35 deg, which trims in pitch, and the run starts there: negative lift,
the flight path falling at once (gamma -0.61 deg after 0.3 s; a trimmed start holds gamma 0,
e.g. 0.000 at 3000 and 9000 ft/s).

Physics: below orbital speed (here 1000 ft/s against ~25,900) the weight exceeds the
centrifugal relief, so a level trim needs positive lift, alpha > 0, and holds gamma at 0.
Either refuse the start (``UsageError``, ``hil run`` exit 2) or start trimmed.
"""

from __future__ import annotations

import io

from tools import scenario as scenarios
from tools.errors import UsageError
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries


def test_a_level_start_without_a_lift_balance_is_refused_or_trimmed():
    try:
        sc = scenarios.load("mrv_roll90", {"entry.v_fps": "1000", "run.duration_s": "0.3"})
        run = InProcessRun(sc, (buf := io.StringIO()))
    except UsageError:
        return                                   # refused with its one line: acceptable
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    # trimmed level flight: positive lift below orbital speed, and the flight path held
    # (tolerance 0.05 deg over 0.3 s; the 3000 / 9000 ft/s starts hold 0.000 deg)
    assert ts["alpha_deg"][0] > 0.0
    assert abs(ts["gamma_deg"][-1]) < 0.05
