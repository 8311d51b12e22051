"""The stored reference runs (``tests/data/replay/APP``) re-flown from their own settings give
their recorded digests, both sides (README Benchmarks: "every run digest ... unchanged" by a speed
pass). ``hil replay`` re-flies only the fsw against recorded sensor frames, so a change in the
plant's arithmetic (a speed pass on the roll-out plant, the brakes' ZOH computed at build) would
pass it; this flies the plant too, in process (whose digests equal two processes':
``tests/tools/test_digest.py``), and compares ``digest_plant`` and ``digest_fsw`` with the
fixture's ``summary.json``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools import scenario as scenarios
from tools.campaign.execute import setting_text
from tools.inprocess import InProcessRun

FIXTURES = Path(__file__).resolve().parents[1] / "data" / "replay"


@pytest.mark.parametrize("app", sorted(p.name for p in FIXTURES.iterdir() if p.is_dir()))
def test_a_reference_run_reflown_gives_its_recorded_digests(app):
    recorded = json.loads((FIXTURES / app / "summary.json").read_text())
    sc = scenarios.load(recorded["scenario"], {k: setting_text(v) for k, v in recorded["settings"].items()})
    run = InProcessRun(sc)
    ticks = run.run()
    assert ticks == recorded["ticks"]
    assert run.digest_plant.hexdigest == recorded["digest_plant"]
    assert run.digest_fsw.hexdigest == recorded["digest_fsw"]
