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
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HANG_TICK = 200   #: [C] chosen: mid-run of a 0.4 s run (400 ticks of 1 ms)
TIMEOUT_S = "1"   #: [C] chosen: the liveness watchdog of run and replay, short to keep the test quick
HOOK = "        self.tick = tick\n        healthy = self.rate_in.update(tick) and self.rate_valid\n"


@pytest.fixture(scope="module")
def hung(tmp_path_factory):
    """(run directory, build directory): a run flown with an fsw whose law hangs at HANG_TICK."""
    tmp = tmp_path_factory.mktemp("hang")
    build = tmp / "build"
    shutil.copytree(ROOT / "fsw", build / "fsw", ignore=shutil.ignore_patterns("__pycache__"))
    app = build / "fsw" / "apps" / "rv_roll" / "app.py"
    text = app.read_text()
    assert HOOK in text, "setup: rv_roll's control task changed; update HOOK"
    app.write_text(text.replace(HOOK, HOOK.replace(
        "        healthy", f"        if tick == {HANG_TICK}:\n"
                          "            while True:\n"
                          "                pass\n"
                          "        healthy", 1), 1))
    run = tmp / "run"
    # python -m puts the working directory first on sys.path: the fsw package comes from the copy
    env = {**os.environ, "PYTHONPATH": str(ROOT) + (os.pathsep + os.environ["PYTHONPATH"]
                                                    if os.environ.get("PYTHONPATH") else "")}
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "0.4",
                           "--mavlink", "none", "--no-plots", "--timeout", TIMEOUT_S, "--out", str(run)],
                          cwd=build, env=env, capture_output=True, text=True, timeout=120)
    summary = json.loads((run / "summary.json").read_text())
    assert f"did not acknowledge tick {HANG_TICK}" in (summary.get("failure") or ""), (
        proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def _replay(*args):
    return subprocess.run([sys.executable, "-m", "tools.cli", "replay", *map(str, args), "--timeout", TIMEOUT_S],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_replay_gives_the_tick_the_fsw_hung_in_and_tells_the_builds_apart(hung):
    run, build = hung
    fixed = _replay(run)                     # this tree: answers tick 200
    buggy = _replay(run, "--build", build)   # the build that flew the run: hangs at tick 200
    assert "Traceback" not in fixed.stdout + fixed.stderr, fixed.stderr[-600:]
    assert (fixed.returncode, fixed.stdout) != (buggy.returncode, buggy.stdout.replace(f", build {build}", "")), (
        "a build that answers the tick the fsw hung in and the build that hung there get the same "
        f"verdict: {fixed.returncode} {fixed.stdout.strip()!r}")
    assert f"tick {HANG_TICK}" in fixed.stdout, fixed.stdout
