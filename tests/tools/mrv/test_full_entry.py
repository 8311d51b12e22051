"""A whole seed 003 entry flown by a test: ``mrv_nominal`` (300 kft, 12,500 ft/s, gamma -15 deg,
230 s: pull-out to 80 kft, rolls 90 / -45 / 0 deg, sideslips +10 / -15 / 0 deg) in process
(:class:`tools.inprocess.InProcessRun`: the fixed-point app, the 6-DOF plant, every frame
through both codecs with E2E; no bus), 230,000 ticks of 1 ms.

Its figures of merit are computed as ``hil run`` computes them (the truth log through
``tools.mrv.summary.metrics`` with the app's own ``fsw_stats`` command record) and checked
against the scenario's own criteria (the design notes' section 4 table, calibrated once on the
first two-process run: ``plant_sim/mrv/scenarios/mrv_nominal.toml``), plus the trajectory
figures the README quotes against the float reference (``python -m tools.mrv.sim entry``:
h_min 68,473 ft, qbar_max 10,081 psf, level at 88.8 s).

CI cost: one run, 39-46 s of CPU for this module (pytest's start-up included; measured at load
8-12 on the 2-core machine, where it took 3-6 min of wall time).
"""

from __future__ import annotations

import io

import pytest

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.mrv.summary import metrics
from tools.summary import check_criteria, load_timeseries

pytestmark = pytest.mark.slow   # a whole entry, in process (CPU cost in the docstring)


@pytest.fixture(scope="module")
def nominal():
    sc = scenarios.load("mrv_nominal")
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    ts = load_timeseries(io.StringIO(buf.getvalue()))
    summary = metrics(ts, sc.all_settings(), {"app": run.app.stats()})
    # the bench's "completed": both sides ran to the plant's end (in process: no failure,
    # every tick of run.duration_s flown)
    summary["completed"] = run.ticks == run.model.n_ticks and not run.model.diverged
    return sc, run, summary


def test_nominal_entry_passes_its_criteria(nominal):
    sc, run, s = nominal
    assert run.ticks == 230_000
    result = check_criteria(s, sc.criteria)
    assert set(result) == set(sc.criteria)          # every criterion was evaluated
    failed = {k: c for k, c in result.items() if not c["ok"]}
    assert not failed, failed


def test_nominal_entry_follows_the_float_reference(nominal):
    _, run, s = nominal
    # float reference of the same DI law and plant (tools/mrv/sim.py entry, README seed 003
    # table): h_min 68,473 ft, qbar_max 10,081 psf, level at 88.8 s; the fixed-point app flew
    # 68,472 / 10,081 / 88.8 over the bus. Tolerances: 50 ft, 20 psf, 0.5 s (the fixed-point
    # chain's closed-loop difference, test_proofs: elevons within 0.05 deg).
    assert s["h_min_ft"] == pytest.approx(68_473.0, abs=50.0)
    assert s["qbar_max_psf"] == pytest.approx(10_081.0, abs=20.0)
    assert s["t_level_s"] == pytest.approx(88.8, abs=0.5)
    assert not s["diverged"]
    # the wire was clean: nothing lost, nothing corrupt, no rate group over its budget
    rx_p, rx_f = run.plant_codec.counters(), run.fsw_codec.counters()
    assert rx_p.lost + rx_f.lost == 0 and rx_p.integrity_errors + rx_f.integrity_errors == 0
