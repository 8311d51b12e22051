"""Review of issue 13: ``growth_rate_per_s`` of a run that settles.

Issue 13: ``growth_rate_per_s`` is the "fit of the error envelope". In ``spin_20hz`` the body-axis
three-loop is stable (the sampled LTI loop's slowest mode decays at -0.116 /s, notes section 3:
"20 Hz: 2L and 3B stable"), the run does settle to the LTI's DC response (agrees_with_lti), and
yet the summary reports growth_rate_per_s = +1.264 /s: a growing envelope on a run whose every
mode decays (the README's Not done yet names it, no test pins it). A user reading summary.json
sees a settled run that "grows". Physics: the error of a stable linear loop is a sum of decaying
modes, so its fitted rate cannot be positive. Bench code path in this process, the scenario as
``hil run spin_20hz --set control.topology=3B`` flies it (8 s, atan aero). The +1.26 /s was a
fitted mode sized 0.017 at the end of the window against an error of 0.0023 there, cancelled by
the others; the fit now counts only modes the data show at the end of the window
(``tools.spin.summary.SUPPORT``) and reads -2.843 /s, a mode of the loop (the LTI's -2.835).
The loop's slowest mode (-0.116 /s) is 3e-4 of the command there, under one accelerometer
count: the fit finds it (-0.114) but it does not dominate the window's end.
"""

from __future__ import annotations

import io

import numpy as np

from plant_sim.spin.params import from_values
from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.spin import lti
from tools.spin import summary as S
from tools.spin.flown import flown_gains


def test_a_settling_run_does_not_report_a_growing_envelope():
    sc = scenarios.load("spin_20hz", {"control.topology": "3B"})
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    s = S.metrics({n: d[n] for n in d.dtype.names}, sc.all_settings())
    assert s["lti_stable"] and not s["diverged"] and s["agrees_with_lti"]  # it did settle
    assert s["growth_rate_per_s"] is None or s["growth_rate_per_s"] <= 0.0, \
        f"growth_rate_per_s {s['growth_rate_per_s']} /s on a settled run (LTI slowest {s['lti_max_real_per_s']} /s)"
    # and it is the decay of a mode of the loop: within 2 % of the real part of one eigenvalue of
    # the sampled LTI loop (tools.spin.lti, 1 kHz; -2.835 /s here)
    v = sc.all_settings()
    s_tree = from_values({k: v[k] for k in v if k.split(".", 1)[0] in ("vehicle", "actuator")})
    rates = lti.eigenvalues(s_tree, flown_gains(v), "3B", discrete=True).real
    assert np.min(np.abs(rates - s["growth_rate_per_s"]) / np.abs(rates)) <= 0.02, (s["growth_rate_per_s"], rates)
