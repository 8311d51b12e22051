"""Review 15c (issue 15, "hil replay RUN_DIR [--build ...]" of a run whose fsw died): the tick
the fsw died in is not replayed, so the regression check cannot tell a fixed build from the bug.

The issue: replay "compare[s] its commands frame by frame with the recording ... This is the
regression check a team runs on every change". The README ("Replay and export") says a run whose
fsw died is "replayed ... as far as the recording goes". The recording of such a run holds the
plant's frames of the tick the fsw died in (its sensor frames and its TICK; the plant sent them,
the fsw never answered), but ``tools/replay_cmd.py::_load`` keeps a tick only once it has seen
the fsw's FSW_ACK, so that last tick is dropped: the replayed fsw is never given it. A build
whose law raises at that tick and a build that answers it both replay "identical".

Reproduced (a copy of ``fsw/`` whose rv_roll control task raises at tick 200; the run flown with
that copy, then replayed with this tree and with the copy):

    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --duration 0.4 --out R
        ->  "RUN FAILED: flight software exited with status 1 near tick 0: ZeroDivisionError ..."
    hil replay R                ->  "... (rv_roll, 200 ticks ...) [recording ends without STOP at
                                     tick 199 ...]: identical to the recording", exit 0
    hil replay R --build COPY   ->  the same line, "identical to the recording", exit 0

(can.log ends with the plant's frames of tick 200.) Acceptable: the two builds get different
verdicts and the one that answers tick 200 is told that the recording has no answer there (tick
200 named). Also here: the run's failure line says "near tick 0" for an fsw that died at tick
200 (the summary's own ``ticks`` is 200): the plant's progress lines come every 1000 ticks; and
the fsw's ``fsw_stats.json`` says ``"error": null`` for an fsw that died of its law's exception.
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
CRASH_TICK = 200   #: [C] chosen: mid-run of a 0.4 s run (400 ticks of 1 ms)
HOOK = "        self.tick = tick\n        healthy = self.rate_in.update(tick) and self.rate_valid\n"


@pytest.fixture(scope="module")
def crashed(tmp_path_factory):
    """(run directory, build directory): a run flown with an fsw whose law raises at CRASH_TICK."""
    tmp = tmp_path_factory.mktemp("crash")
    build = tmp / "build"
    shutil.copytree(ROOT / "fsw", build / "fsw", ignore=shutil.ignore_patterns("__pycache__"))
    app = build / "fsw" / "apps" / "rv_roll" / "app.py"
    text = app.read_text()
    assert HOOK in text, "setup: rv_roll's control task changed; update HOOK"
    app.write_text(text.replace(HOOK, HOOK.replace(
        "        healthy", f"        if tick == {CRASH_TICK}:\n"
                          f"            raise ZeroDivisionError('law bug at tick {CRASH_TICK}')\n"
                          f"        healthy", 1), 1))
    run = tmp / "run"
    # python -m puts the working directory first on sys.path: the fsw process (and only the fsw
    # package) comes from the copy; tools, interfaces and plant_sim from this tree
    env = {**os.environ, "PYTHONPATH": str(ROOT) + (os.pathsep + os.environ["PYTHONPATH"]
                                                    if os.environ.get("PYTHONPATH") else "")}
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "0.4",
                           "--mavlink", "none", "--no-plots", "--out", str(run)], cwd=build, env=env,
                          capture_output=True, text=True, timeout=120)
    summary = json.loads((run / "summary.json").read_text())
    assert "law bug" in (summary.get("failure") or ""), (proc.stdout[-600:], proc.stderr[-600:])
    return run, build


def _replay(*args):
    return subprocess.run([sys.executable, "-m", "tools.cli", "replay", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_replay_gives_the_tick_the_fsw_died_in_and_tells_the_builds_apart(crashed):
    run, build = crashed
    fixed = _replay(run)                    # this tree: answers tick 200
    buggy = _replay(run, "--build", build)  # the build that flew the run: raises at tick 200
    assert "Traceback" not in fixed.stdout + fixed.stderr, fixed.stderr[-600:]
    verdict = (fixed.returncode, fixed.stdout.replace(f", build {build}", ""))
    assert verdict != (buggy.returncode, buggy.stdout.replace(f", build {build}", "")), (
        "a build that answers the tick the fsw died in and the build that died there get the same "
        f"verdict: {fixed.stdout.strip()!r}")
    assert str(CRASH_TICK) in fixed.stdout, fixed.stdout


def test_the_failure_line_names_the_tick_the_fsw_died_near(crashed):
    run, _ = crashed
    summary = json.loads((run / "summary.json").read_text())
    # the fsw took ticks 0..199 and died in 200: "near tick 0" points 200 ticks away
    assert summary["ticks"] == CRASH_TICK
    said = int(summary["failure"].split("near tick ")[1].split(":")[0])
    assert abs(said - CRASH_TICK) <= 10, summary["failure"]


def test_the_fsw_stats_of_an_fsw_that_raised_name_the_error(crashed):
    # fsw/main.py: "However it ends once running ... it writes --stats"; it does, with "error": null
    # for an exception of the law (only PeerLost, ProtocolError and Terminated are named), so the
    # stats (and hil replay, which takes a run with fsw_stats.json for one whose fsw lived) read as
    # a clean end
    run, _ = crashed
    stats = json.loads((run / "fsw_stats.json").read_text())
    assert stats["ticks"] == CRASH_TICK
    assert stats["error"] and "law bug" in stats["error"], stats["error"]
