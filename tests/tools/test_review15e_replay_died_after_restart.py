"""Review 15e (issue 15, "hil replay"; review 15c's fix, "the tick a recorded fsw died in is
replayed"): when the fsw that died is the one a planned restart (``fault.fsw_restart_s``) had just
started, in its first tick, the replay gives that tick to the OLD replayed process: the restart
is not replayed, and the build with the bug answers the tick like a fixed one.

``tools/replay_cmd.py`` ``_replay`` restarts the replayed fsw before every tick marked
``restart`` in its loop over the complete ticks, but the died-in tick (``rec.died_in``, also
marked ``restart`` by ``_load`` when the new fsw's announce came before it) is fed after the
loop with no such check. A restart bug (a law whose first tick is not tick 0, the very thing a
restart fault is flown to find) then never shows in replay. Reproduced (a copy of ``fsw/`` whose
rv_roll control task raises when the first tick its process runs is not 0):

    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --duration 0.4 \\
        --set fault.fsw_restart_s=0.2 --out R
        ->  "RUN FAILED: flight software exited with status 1 near tick 200: ZeroDivisionError: restart bug"
    hil replay R --build COPY   (the build that flew R)
        ->  "... (rv_roll, 200 ticks, 400 fsw frames, build COPY) [the recorded fsw died in tick 200
             (no answer recorded): given to the replayed fsw, which answered it]: DIFFERENT ...", exit 1
    hil replay R                (this tree, no such bug): the same verdict, exit 1

(no "1 fsw restart replayed" in either). Acceptable: the new fsw started before the died-in tick,
as for every other restart tick, so the build that flew the run dies there too and gets another
verdict than this tree, and the result says the restart was replayed.
"""

from __future__ import annotations

import json

import pytest

from tests.tools.patched_tree import LAW_ANCHOR, LAW_FILE, hil, patched, replay, verdict

RESTART_S = 0.2   #: [C] chosen: mid-run of a 0.4 s run; the new fsw's first tick is 200


@pytest.fixture(scope="module")
def crashed(tmp_path_factory):
    """(run directory, build directory): a run whose restarted fsw died in its first tick."""
    tmp = tmp_path_factory.mktemp("restart_bug")
    # the process's first tick, kept in a module list (the app's state is in __slots__)
    build = patched(tmp, LAW_FILE, LAW_ANCHOR, "        if not _FIRST_TICK:\n"
                                               "            _FIRST_TICK.append(tick)\n"
                                               "        if _FIRST_TICK[0] > 0:\n"
                                               "            raise ZeroDivisionError('restart bug')\n",
                    tail="\n\n_FIRST_TICK = []\n")
    run = tmp / "run"
    proc = hil(build, "run", "rv_roll_const_q", "--duration", "0.4", "--mavlink", "none", "--no-plots",
               "--set", f"fault.fsw_restart_s={RESTART_S}", "--out", str(run))
    summary = json.loads((run / "summary.json").read_text())
    assert "restart bug" in (summary.get("failure") or ""), (proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def test_the_restart_before_the_died_in_tick_is_replayed(crashed):
    run, build = crashed
    fixed, buggy = replay(run), replay(run, "--build", build)
    assert "Traceback" not in fixed.stdout + fixed.stderr + buggy.stdout + buggy.stderr
    assert verdict(fixed, build) != verdict(buggy, build), (
        "the build with the restart bug and this tree get the same verdict: " + buggy.stdout.strip())
    assert "restart" in buggy.stdout, buggy.stdout
