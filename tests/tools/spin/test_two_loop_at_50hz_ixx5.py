"""The two-loop at 50 Hz roll with Ixx 5 is stable, as the document says, but not usable (h-spin4).

Document (section IX, Figs 27-28): the two-loop "none [unstable] until > 50 Hz"; notes section
3: with Ixx 5 its onset is 103.3 Hz at 1 kHz. Stable is not the same as useful: the sampled LTI
loop's DC response there is -0.4648 in-plane and +0.2607 out of plane (the acceleration settles
*against* the command). Flown on the bench code path in process (spin_50hz_ixx, 2B, atan aero):
it settles where the LTI says (agrees_with_lti: DC_TOL 0.01), and that is a reversal.
"""

from __future__ import annotations

import io

import numpy as np

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.spin import summary as S


def test_two_loop_at_50hz_with_ixx5_settles_against_the_command():
    sc = scenarios.load("spin_50hz_ixx", {"control.topology": "2B", "run.duration_s": "4.0"})
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    s = S.metrics({n: d[n] for n in d.dtype.names}, sc.all_settings())
    assert s["lti_stable"] and not s["diverged"] and s["agrees_with_lti"]
    # DC_TOL of the summary (0.01) against the LTI's DC; the reversal itself: in-plane below -0.4
    assert abs(s["final_inplane_frac"] - s["lti_dc_inplane"]) <= S.DC_TOL
    assert s["final_inplane_frac"] < -0.4 and s["final_outofplane_frac"] > 0.2, s
