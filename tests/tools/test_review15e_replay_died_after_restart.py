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
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RESTART_S = 0.2   #: [C] chosen: mid-run of a 0.4 s run; the new fsw's first tick is 200
HOOK = "        self.tick = tick\n        healthy = self.rate_in.update(tick) and self.rate_valid\n"


@pytest.fixture(scope="module")
def crashed(tmp_path_factory):
    """(run directory, build directory): a run whose restarted fsw died in its first tick."""
    tmp = tmp_path_factory.mktemp("restart_bug")
    build = tmp / "build"
    shutil.copytree(ROOT / "fsw", build / "fsw", ignore=shutil.ignore_patterns("__pycache__"))
    app = build / "fsw" / "apps" / "rv_roll" / "app.py"
    text = app.read_text()
    assert HOOK in text, "setup: rv_roll's control task changed; update HOOK"
    # the process's first tick, kept in a module list (the app's state is in __slots__)
    app.write_text(text.replace(HOOK, HOOK.replace(
        "        healthy", "        if not _FIRST_TICK:\n"
                          "            _FIRST_TICK.append(tick)\n"
                          "        if _FIRST_TICK[0] > 0:\n"
                          "            raise ZeroDivisionError('restart bug')\n"
                          "        healthy", 1), 1) + "\n\n_FIRST_TICK = []\n")
    run = tmp / "run"
    # python -m puts the working directory first on sys.path: the fsw package comes from the copy
    env = {**os.environ, "PYTHONPATH": str(ROOT) + (os.pathsep + os.environ["PYTHONPATH"]
                                                    if os.environ.get("PYTHONPATH") else "")}
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "0.4",
                           "--mavlink", "none", "--no-plots", "--set", f"fault.fsw_restart_s={RESTART_S}",
                           "--out", str(run)], cwd=build, env=env, capture_output=True, text=True, timeout=120)
    summary = json.loads((run / "summary.json").read_text())
    assert "restart bug" in (summary.get("failure") or ""), (proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def _replay(*args):
    return subprocess.run([sys.executable, "-m", "tools.cli", "replay", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_the_restart_before_the_died_in_tick_is_replayed(crashed):
    run, build = crashed
    fixed, buggy = _replay(run), _replay(run, "--build", build)
    assert "Traceback" not in fixed.stdout + fixed.stderr + buggy.stdout + buggy.stderr
    assert (fixed.returncode, fixed.stdout) != (buggy.returncode, buggy.stdout.replace(f", build {build}", "")), (
        "the build with the restart bug and this tree get the same verdict: " + buggy.stdout.strip())
    assert "restart" in buggy.stdout, buggy.stdout
