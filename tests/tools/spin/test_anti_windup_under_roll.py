"""The roll-stabilized three-loop's anti-windup under roll (h-spin4; review 13b, item 5).

3R's integrators hold a stabilized-frame fin vector that reaches the body fins rotated by the
roll angle (``dP = c xi_P + s xi_Y``). Clamped per axis they allowed ``|xi|`` up to sqrt(2) x
the limit: the square of the clamp turns with the roll against the body fins' own square, and
at 45 deg of roll the body fins cannot deliver that vector. The magnitude clamp
(``fsw/apps/spin/laws.py`` ``ThreeLoopStabilized``) keeps ``|xi|`` at the limit at every roll
angle. Here: the bench's own code path (``tools.inprocess``), spin_10hz (10 Hz roll), linear
aero, a 10 deg fin limit and a 5 G command the fins cannot reach (the steady fin for 5 G is ~19
deg, spin_2hz_5g.toml), 3R stable at 10 Hz (notes section 3: onset 14.7 Hz at 1 kHz).
"""

from __future__ import annotations

import io
import math

from fsw.apps.spin.laws import SUM_FRAC
from tools import scenario as scenarios
from tools.inprocess import InProcessRun

LIMIT_DEG = 10.0


def test_3r_integrator_magnitude_stays_at_the_limit_under_roll():
    sc = scenarios.load("spin_10hz", {"control.topology": "3R", "actuator.limit_deg": str(LIMIT_DEG),
                                      "control.cmd_g": "5.0", "run.duration_s": "0.6", "vehicle.aero": "linear"})
    run = InProcessRun(sc, io.StringIO())
    law = run.app.law
    worst, at_limit = 0.0, 0
    for k in range(5, 601, 5):         # 0.6 s, sampled every 5 ticks (a quarter of a 10 Hz roll turn = 25)
        run.run(k)
        size = math.degrees(math.hypot(law.xp, law.xy) * 2.0 ** -SUM_FRAC)
        worst = max(worst, size)
        at_limit += size > LIMIT_DEG - 0.01
    # laws.py: "the integrator alone can hold a fin at its limit, no further"; 1e-3 deg is ~140
    # counts of FIN_Q. Measured with the per-axis clamp: 10.38 deg.
    assert worst <= LIMIT_DEG + 1e-3, f"3R: |xi| {worst:.2f} deg behind a {LIMIT_DEG:g} deg fin limit at 10 Hz roll"
    assert at_limit >= 60              # and it is at the limit (the command is unreachable): not vacuous
