"""Review of issue 12 (c): a step that never reaches 90 % is left out of the t90 criterion.

The issue's ``roll_steps`` / ``beta_steps`` carry ``t90_s`` and ``t90_model_s`` per step, and
the scenarios judge ``beta_t90_ratio_min`` / ``_max`` (and the roll ones) in [0.8, 1.3]: the
notes' section 4 table, "t90 within 0.8-1.3 x model". Since review 12b each step is measured to
the next manoeuvre step; a step that does not reach 90 % of its change in that window gets
``t90_s = None`` and ``tools.mrv.summary`` drops it from the min / max (``ratios = [... if
st["t90_s"] is not None]``), so the criterion reads the other steps only and passes.

``mrv_sideslip --set vehicle.cg_frac=0.68`` (the 69 % tables on the stable 68 % airframe: the
moment error's low-frequency gain 1/(1 - 2 zeta Delta/(k wn)) is below 1, README seed 003 proof
(b)) holds beta at 8.86 deg for the +10 deg command over the whole 4 s window (5.7 x the model's
t90 of 0.70 s): that step's t90 is beyond 5.7 x the model's, yet ``beta_t90_ratio_min`` and
``_max`` both read the -15 deg step alone (1.085 in the scenario's 10 s, 1.096 in the 6 s
flown here) and pass [0.8, 1.3]. (The roll steps are summarised the same way.)

In process (``tools.inprocess``), 6 s of the scenario (the -15 deg step at 4.5 s reaches its
90 % at 5.28 s); about 3 s of CPU.
"""

from __future__ import annotations

import io

import numpy as np

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.mrv.summary import metrics
from tools.summary import check_criteria, load_timeseries


def test_a_step_that_never_reaches_ninety_percent_fails_the_t90_criterion():
    sc = scenarios.load("mrv_sideslip", {"vehicle.cg_frac": "0.68", "run.duration_s": "6.0"})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    s = metrics(ts, sc.all_settings(), {"app": run.app.stats()})
    first, second = s["beta_steps"]
    # the truth: over the +10 deg step's window [0.5, 4.5) s beta stays below 90 % of the step
    # (9 deg from 0); the window is > 1.3 x the model's t90, so the step's ratio is > 1.3
    t, beta = ts["t_s"], ts["beta_deg"]
    window = (t >= first["t_s"]) & (t < second["t_s"])
    assert np.max(beta[window]) < 0.9 * first["to_deg"]
    assert second["t_s"] - first["t_s"] > 1.3 * first["t90_model_s"]
    # the -15 deg step does reach its 90 %: the criterion has something to drop the first for
    assert second["t90_s"] is not None
    # the scenario's own t90 criterion (notes: 0.8-1.3 x model) must not pass on this run
    crit = {k: sc.criteria[k] for k in ("beta_t90_ratio_min", "beta_t90_ratio_max")}
    result = check_criteria(s, crit)
    assert not result["beta_t90_ratio_max"]["ok"], result
