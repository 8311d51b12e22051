"""Review 15e (issue 15, "hil replay RUN_DIR [--build ...]" of a run whose fsw died): a run whose
fsw died in its FIRST tick is refused as a usage error (exit 2), for every build.

The fix round of review 15c replays "the tick a recorded fsw died in" (README, "Replay and
export": "a build that answers it is DIFFERENT there ..., the build that died there is
identical, and the result names the tick"). ``tools/replay_cmd.py::_load`` still raises
``UsageError("... holds no complete tick")`` before it looks at the died-in tick, so when that
tick is tick 0 (a law that raises on its first call, the commonest start-up bug: an
uninitialised table, a bad scale) there is nothing to replay at all:

    COPY = fsw/ whose rv_roll control task raises at tick 0
    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --duration 0.4 --out R
        ->  "RUN FAILED: flight software exited with status 1 near tick 0: ZeroDivisionError ..."
            (can.log: the fsw's announce, the plant's frames of tick 0, no FSW_ACK)
    hil replay R                ->  "hil: error: R/can.log holds no complete tick", exit 2
    hil replay R --build COPY   ->  the same, exit 2

The fixed build and the build that died get the same verdict, and exit 2 tells a CI script
"usage error" for a real recorded run. Acceptable: as for a death at tick 200
(tests/tools/test_review15c_replay_fsw_crash.py): this tree, which answers tick 0, is
DIFFERENT there (exit 1, tick 0 named), and the build that died in it is not told the same.
"""

from __future__ import annotations

import json

import pytest

from tests.tools.patched_tree import hil, law_raises_at, replay, verdict

CRASH_TICK = 0   #: the first tick the fsw runs (fsw/node.py: ticks count from 0)


@pytest.fixture(scope="module")
def crashed(tmp_path_factory):
    """(run directory, build directory): a 0.4 s run flown with an fsw whose law raises at tick 0."""
    tmp = tmp_path_factory.mktemp("crash0")
    build = law_raises_at(tmp, CRASH_TICK, f"law bug at tick {CRASH_TICK}")
    run = tmp / "run"
    proc = hil(build, "run", "rv_roll_const_q", "--duration", "0.4", "--mavlink", "none", "--no-plots",
               "--out", str(run))
    summary = json.loads((run / "summary.json").read_text())
    assert "law bug at tick 0" in (summary.get("failure") or ""), (proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def test_a_run_whose_fsw_died_in_tick_0_is_replayed_not_refused(crashed):
    run, _ = crashed
    fixed = replay(run)   # this tree answers tick 0: the recording has no answer there
    assert "Traceback" not in fixed.stdout + fixed.stderr, fixed.stderr[-600:]
    assert fixed.returncode == 1 and "DIFFERENT" in fixed.stdout and "tick 0" in fixed.stdout, (
        fixed.returncode, fixed.stdout + fixed.stderr)


def test_the_build_that_died_in_tick_0_gets_another_verdict(crashed):
    run, build = crashed
    fixed, buggy = replay(run), replay(run, "--build", build)
    assert verdict(fixed, build) != verdict(buggy, build), (
        f"the build that answers tick 0 and the one that died there get the same verdict: "
        f"{fixed.returncode} {(fixed.stdout + fixed.stderr).strip()!r}")
