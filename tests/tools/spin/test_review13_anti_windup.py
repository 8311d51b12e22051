"""Review of issue 13: the three-loop integrators' anti-windup on the bench when the plant's fin
limit is not the default 90 deg.

Issue 13 asks for "integrators with anti-windup"; ``fsw/apps/spin/laws.py`` says the integrator
"is clamped at the fin limit (anti-windup: the integrator alone can hold a fin at its limit, no
further)". The app built its laws with ``FIN_MAX_DEFAULT`` (90 deg) whatever the plant's
``actuator.limit_deg`` was (both tests failed then: 78.5 deg behind a 10 deg limit); now the
fsw parameter ``CTRL_FIN_LIM`` is the laws' limit, and the scenario gives it the plant's
``actuator.limit_deg`` (``PLANT_KEYS``: one key, so the two cannot disagree). The proofs in
``tests/tools/spin/`` build their laws from the plant's limit (``tools.spin.sim.fixed_law``), so
they never see the bench's clamp. Here: the bench's own code path (``tools.inprocess``: app and
plant IO of a scenario, frame by frame), no roll, linear aero, a 10 deg fin limit, a 5 G command
the fins cannot reach (the steady fin for 5 G is ~19 deg, spin_2hz_5g.toml), then at 1.0 s the
command back to 0 G (CMD_G in flight).
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from fsw.apps.spin.laws import SUM_FRAC
from tools import scenario as scenarios
from tools.inprocess import InProcessRun

LIMIT_DEG = 10.0


def _fly(top: str):
    sc = scenarios.load("spin_nonrolling", {"control.topology": top, "actuator.limit_deg": str(LIMIT_DEG),
                                            "control.cmd_g": "5.0", "run.duration_s": "1.6",
                                            "vehicle.aero": "linear"})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run(1000)                       # 1 s at the (unreachable) 5 G command
    xi_deg = math.degrees(abs(run.app.law.xp) * 2.0 ** -SUM_FRAC)
    assert run.app.params.set("CMD_G", 0.0) is None
    run.run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    return xi_deg, d


@pytest.mark.parametrize("top", ["3B", "3R"])
def test_integrator_is_clamped_at_the_plants_fin_limit(top):
    xi_deg, d = _fly(top)
    # the plant really limits the fins (the body fin position never leaves +-10 deg)
    assert np.abs(d["dp_deg"]).max() <= LIMIT_DEG + 1e-9
    # laws.py: "the integrator alone can hold a fin at its limit, no further"; 1e-3 deg is
    # ~140 counts of FIN_Q (2**-20 rad). Measured on this code: 78.5 deg.
    assert xi_deg <= LIMIT_DEG + 1e-3, f"{top}: integrator {xi_deg:.1f} deg behind a {LIMIT_DEG:g} deg fin limit"


@pytest.mark.parametrize("top", ["3B", "3R"])
def test_no_windup_delay_after_the_command_is_removed(top):
    _, d = _fly(top)
    t, az = d["t_s"], d["az_stab_g"]
    # With the integrator clamped at the 10 deg limit (the same laws built with fin_max = 10 deg
    # in this run) |A_z| is below 0.25 G from 1.268 s on (0.27 s after the command drops, about
    # the non-rolling three-loop's step-response time, t90 0.278 s, Figs 3-6). 0.4 s allows
    # 50 % on that. Measured on this code: 3.35 G at 1.2 s and above 0.25 G until 1.64 s.
    late = t[(t > 1.4) & (np.abs(az) > 0.25)]
    assert late.size == 0, f"{top}: |A_z| still {np.abs(az[t.searchsorted(1.4)]):.2f} G 0.4 s after the command went to 0"


def test_the_fsw_is_given_the_plants_fin_limit_and_keeps_it_in_flight():
    # one scenario key for both sides (tools/scenario.py PLANT_KEYS); a BOOT parameter: refused
    # in flight, since the plant's limit cannot change in flight either
    sc = scenarios.load("spin_nonrolling", {"actuator.limit_deg": "12.5"})
    assert sc.plant["actuator.limit_deg"] == sc.fsw_params["CTRL_FIN_LIM"] == 12.5
    assert scenarios.load("spin_nonrolling").fsw_params["CTRL_FIN_LIM"] == 90.0   # the plant's default
    run = InProcessRun(sc, io.StringIO())
    # FIN_Q is Q11.20 rad: the clamp is 12.5 deg to the nearest 2**-20 rad, for the xi of the
    # three-loops at 2**-40 rad (laws.py: SUM_FRAC)
    assert all(law.fin_max == round(math.radians(12.5) * 2 ** 20) for law in run.app.laws)
    assert run.app.laws[3].xi_max == run.app.fin_max << (SUM_FRAC - 20)
    assert run.app.params.set("CTRL_FIN_LIM", 30.0) is not None
