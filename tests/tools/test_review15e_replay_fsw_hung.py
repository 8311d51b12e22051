"""Review 15e (issue 15, "hil replay ... the regression check"; review 15c's fix, "the tick a
recorded fsw died in is replayed"): the tick a recorded fsw HUNG in (an endless loop, a deadlock:
it never answered and the plant's ACK watchdog ended the run) is not replayed, so a build that
hangs there and a build that answers it both replay "identical".

``tools/replay_cmd.py`` ``_load`` takes the last, unanswered tick as the died-in tick only when
the summary's failure matches ``FSW_DIED`` ("flight software exited ..." / "... was killed ...").
A hung fsw's run fails with the PLANT's line ("plant exited with status 3 ...: plant: flight
software did not acknowledge tick N within T s"), so the tick is dropped as for a run cut short
by Ctrl-C. Reproduced (a copy of ``fsw/`` whose rv_roll control task loops forever at tick 200):

    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --duration 0.4 --timeout 1 --out R
        ->  "RUN FAILED: plant exited with status 3 near tick 0: plant: flight software did not
             acknowledge tick 200 within 1 s"
    hil replay R --timeout 1               ->  "... [recording ends without STOP at tick 199: the
                                               ticks recorded replayed]: identical to the recording", exit 0
    hil replay R --timeout 1 --build COPY  ->  the same, exit 0

(``replay_cmd``'s own docstring: "a build that dies there too (exits or falls silent) is
identical" -- the recorded fsw that fell silent is not recognised.) Acceptable: the two builds
get different verdicts, and the one that answers tick 200 is told so (tick 200 named).
"""

from __future__ import annotations

import json

import pytest

from tests.tools.patched_tree import LAW_ANCHOR, LAW_FILE, hil, patched, replay, verdict

HANG_TICK = 200   #: [C] chosen: mid-run of a 0.4 s run (400 ticks of 1 ms)
TIMEOUT_S = "1"   #: [C] chosen: the liveness watchdog of run and replay, short to keep the test quick


@pytest.fixture(scope="module")
def hung(tmp_path_factory):
    """(run directory, build directory): a run flown with an fsw whose law hangs at HANG_TICK."""
    tmp = tmp_path_factory.mktemp("hang")
    build = patched(tmp, LAW_FILE, LAW_ANCHOR, f"        if tick == {HANG_TICK}:\n"
                                               "            while True:\n"
                                               "                pass\n")
    run = tmp / "run"
    proc = hil(build, "run", "rv_roll_const_q", "--duration", "0.4", "--mavlink", "none", "--no-plots",
               "--timeout", TIMEOUT_S, "--out", str(run))
    summary = json.loads((run / "summary.json").read_text())
    assert f"did not acknowledge tick {HANG_TICK}" in (summary.get("failure") or ""), (
        proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def test_replay_gives_the_tick_the_fsw_hung_in_and_tells_the_builds_apart(hung):
    run, build = hung
    fixed = replay(run, "--timeout", TIMEOUT_S)                     # this tree: answers tick 200
    buggy = replay(run, "--build", build, "--timeout", TIMEOUT_S)   # the build that flew the run: hangs there
    assert "Traceback" not in fixed.stdout + fixed.stderr, fixed.stderr[-600:]
    assert verdict(fixed, build) != verdict(buggy, build), (
        "a build that answers the tick the fsw hung in and the build that hung there get the same "
        f"verdict: {fixed.returncode} {fixed.stdout.strip()!r}")
    assert f"tick {HANG_TICK}" in fixed.stdout, fixed.stdout
