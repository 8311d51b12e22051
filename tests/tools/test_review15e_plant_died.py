"""Review 15e: review 15c's two findings about a dead fsw, fixed for the fsw only, hold for a dead
PLANT: ``hil run``'s failure line names the plant's last progress line (every 1000 ticks), not
the tick it died in, and ``plant_stats.json`` says ``"error": null`` for a plant that died of an
exception.

Review 15c (tests/tools/test_review15c_replay_fsw_crash.py) found "near tick 0" for an fsw that
died at tick 200 and ``"error": null`` in its stats; the fix (commit 7dad90b) gave the fsw's stats
``last_tick`` and ``error`` and ``tools/run_cmd.py`` reads them (``_fsw_last_tick``), but the plant's
death still goes through ``_died("plant", ..., progress.tick)``. Reproduced (a copy of
``plant_sim/`` whose rv_roll model raises in its 200th step; the run flown with that copy):

    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --duration 0.4 --out R
        ->  "RUN FAILED: plant exited with status 1 near tick 0: ZeroDivisionError: plant bug"
    R/plant_stats.json  ->  "ticks": 199, "completed": false, "error": null
    R/summary.json      ->  "ticks": 199

A user reading the failure looks 200 ticks away (up to 999 in a longer run); a script reading
the plant's stats reads a clean end. Acceptable: the tick named within 10 of the one the plant
died in, and the plant's stats naming the exception.
"""

from __future__ import annotations

import json

import pytest

from tests.tools.patched_tree import PLANT_ANCHOR, PLANT_FILE, hil, patched

CRASH_STEP = 200   #: [C] chosen: mid-run of a 0.4 s run (400 ticks of 1 ms)


@pytest.fixture(scope="module")
def crashed(tmp_path_factory):
    """The run directory of a 0.4 s run whose plant's model raises in its CRASH_STEP-th step."""
    tmp = tmp_path_factory.mktemp("plant_crash")
    build = patched(tmp, PLANT_FILE, PLANT_ANCHOR, "        self._n_steps = getattr(self, '_n_steps', 0) + 1\n"
                                                   f"        if self._n_steps == {CRASH_STEP}:\n"
                                                   "            raise ZeroDivisionError('plant bug')\n")
    run = tmp / "run"
    proc = hil(build, "run", "rv_roll_const_q", "--duration", "0.4", "--mavlink", "none", "--no-plots",
               "--out", str(run))
    summary = json.loads((run / "summary.json").read_text())
    assert "plant bug" in (summary.get("failure") or ""), (proc.stdout[-600:], proc.stderr[-600:])
    return run


def test_the_failure_line_names_the_tick_the_plant_died_near(crashed):
    summary = json.loads((crashed / "summary.json").read_text())
    died = summary["ticks"]   # the plant's ticks done before the one whose step raised
    assert abs(died - CRASH_STEP) <= 2, summary["ticks"]
    said = int(summary["failure"].split("near tick ")[1].split(":")[0])
    assert abs(said - died) <= 10, summary["failure"]


def test_the_plant_stats_of_a_plant_that_raised_name_the_error(crashed):
    stats = json.loads((crashed / "plant_stats.json").read_text())
    assert stats["completed"] is False
    assert stats["error"] and "plant bug" in stats["error"], stats["error"]
