"""Review of issue 13 (13b): the growth rate of an unstable loop flown with a larger command.

Issue 13, proofs: "Over U ..., roll rate ..., command direction and size: ... where the LTI
analysis says unstable, the bench diverges with the predicted growth rate (linear aero, within
10 %)". README seed 002: "each unstable one diverges at the predicted rate (agrees_with_lti, a
criterion of every scenario and topology)". The bench proof (test_bench_properties.py) only flies
the scenarios' 0.5 G; the closed-loop proof of divergence (test_closed_loop.py) a 1e-4 G command.

Reproduction (as a user would: ``hil run spin_20hz --set control.topology=3R --set
control.cmd_g=2 --set vehicle.aero=linear``; here the same bench code path in this process):
the run diverges, the sampled LTI loop grows at +1.651 /s (notes section 3: "20 Hz: 3R diverges
(+1.65 /s)"), and the summary reads growth_rate_per_s = -3.69 /s, a *decaying* rate on a diverging
run, so agrees_with_lti is false and the scenario's 3R growth window fails. At 0.5 and 1.0 G the
same run reads +1.651 /s. Cause (tools/spin/summary.py): the fit window ends where |A| passes
LINEAR_G = 1.5 G, an absolute level, so with a command near or above 1.5 G it holds only the first
~0.1 s of the step, where the stable modes dominate. With linear aero the loop is linear far past
1.5 G (fins at 5 deg of trim, 40 deg allowed; accelerometers to 16 G).

Physics: the error of a linear loop at a fixed roll rate is a sum of its modes; the growth of
the unstable mode does not depend on the command's size (linear superposition), so the rate read
at 2 G must be the one read at 0.5 G.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.spin import summary as S


def _fly(sets: dict) -> dict:
    sc = scenarios.load("spin_20hz", sets)
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    return S.metrics({n: d[n] for n in d.dtype.names}, sc.all_settings())


def test_unstable_3r_reads_the_lti_growth_rate_at_a_2g_command():
    s = _fly({"control.topology": "3R", "vehicle.aero": "linear", "control.cmd_g": "2.0",
              "run.duration_s": "4.0"})
    # notes section 3: 3R at 20 Hz, Ixx 0, 1 kHz: +1.65 /s
    assert not s["lti_stable"] and s["lti_max_real_per_s"] == pytest.approx(1.65, abs=0.01)
    assert s["diverged"]
    assert s["growth_rate_per_s"] is not None, "no growth rate on a diverging run"
    # issue 13: within 10 % of the LTI's
    assert s["growth_rate_per_s"] == pytest.approx(s["lti_max_real_per_s"], rel=0.10), \
        f"growth_rate_per_s {s['growth_rate_per_s']} /s at 2 G (LTI {s['lti_max_real_per_s']} /s)"
    assert s["agrees_with_lti"]


def test_a_settling_3r_at_5g_reads_the_decay_of_a_mode_of_the_loop():
    # README seed 002: "In runs that settle the value is the decay of a mode of the loop,
    # negative, left at the end of the window". spin_2hz_5g (Figs 22-23), 3R, linear aero (the
    # loop is then linear: the LTI modes are its modes): the sampled loop's eigenvalues have real
    # parts -5.45, -5.84, -11.06 and -79.3 /s; the summary reads -1.47 /s, slower than the slowest
    # mode of the loop (at 0.5 G the same run reads -5.44 /s). Cause as above: at 5 G the fit
    # window (|A| < 1.5 G) holds a few ms of the rise.
    from plant_sim.spin.params import from_values
    from tools.spin import lti
    from tools.spin.flown import flown_gains

    sc = scenarios.load("spin_2hz_5g", {"control.topology": "3R", "vehicle.aero": "linear"})
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    v = sc.all_settings()
    s = S.metrics({n: d[n] for n in d.dtype.names}, v)
    assert s["lti_stable"] and not s["diverged"] and s["agrees_with_lti"]   # it did settle
    tree = from_values({k: v[k] for k in v if k.split(".", 1)[0] in ("vehicle", "actuator")})
    rates = lti.eigenvalues(tree, flown_gains(v), "3R", discrete=True).real
    # as tests/tools/spin/test_review13_growth_of_a_settling_run.py: within 2 % of one of them
    assert np.min(np.abs(rates - s["growth_rate_per_s"]) / np.abs(rates)) <= 0.02, (s["growth_rate_per_s"], rates)
