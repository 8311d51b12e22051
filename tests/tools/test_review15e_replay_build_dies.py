"""Review 15e (issue 15, "hil replay ... a readable diff (first differing tick, signal, values) when a
law changed"): a build whose fsw dies during the replay is reported without the tick it died in.

``tools/replay_cmd.py`` ``_replay`` feeds the recording tick by tick and knows which tick it is
waiting on when the fsw exits, but the result is only "FAILED: the fsw exited (STATUS)" and the
fsw's last stderr line. Reproduced (a copy of ``fsw/`` whose rv_roll control task raises
``ZeroDivisionError('division by zero')`` at tick 200, the stored rv_roll reference run):

    hil replay tests/data/replay/rv_roll --build COPY
        ->  "hil replay tests/data/replay/rv_roll: FAILED: the fsw exited (1) (ZeroDivisionError:
             division by zero)", exit 1

A regression that crashes is the most drastic difference a build can show; the engineer is told
neither the tick (here 200 of 400) nor the simulated time, which every DIFFERENT result gives
("first at tick N (T s)"). Acceptable: the tick the replayed fsw died in named in the result.
"""

from __future__ import annotations

from tests.tools.patched_tree import ROOT, law_raises_at, replay

FIXTURE = ROOT / "tests" / "data" / "replay" / "rv_roll"   # 0.4 s of rv_roll_const_q: ticks 0-399
CRASH_TICK = 257   #: [C] chosen: mid-run, a number that appears nowhere else in the result line


def test_a_build_that_dies_in_the_replay_is_told_the_tick(tmp_path):
    build = law_raises_at(tmp_path, CRASH_TICK, "division by zero")   # a real bug's message names no tick
    proc = replay(FIXTURE, "--build", build)
    said = proc.stdout + proc.stderr
    assert proc.returncode == 1 and "Traceback" not in said, (proc.returncode, said[-800:])
    assert f"tick {CRASH_TICK}" in said, f"the result does not name the tick the build died in: {said.strip()!r}"
