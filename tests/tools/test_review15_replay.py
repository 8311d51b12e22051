"""Review 15 (issue 15, "hil replay"): holes found by a user's reading of the issue.

1. The issue asks for the replay regression check in CI "for one recorded run per app (stored
   small, in the repo)"; the README says "One reference run per app is stored in
   tests/data/replay/". Every app `hil` knows (tools.apps.names(): rv_roll, rollout, spin, mrv)
   must have its reference run, replayed identically by this build.
2. A recording without its STOP tick (a run ended by SIGTERM / Ctrl-C: summary.json and the CAN
   log up to the last tick are written, README "hil run exit status") made `hil replay` end in a
   `subprocess.TimeoutExpired` traceback: after the last recorded tick it waits `--timeout` for
   the fsw to exit, while the fsw, given no STOP, waits the same `--timeout` for the next TICK.
   A user's tool must give one line and its documented exit status (0 identical, 1 not), no
   traceback. Reproduced with a real run: `timeout -s TERM 2.5 hil run rv_roll_const_q
   --duration 60 --mavlink none --no-plots --out R; hil replay R` -> traceback, 6.7 s.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tools import apps

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


def _hil(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("app", apps.names())
def test_every_app_has_a_stored_replay_reference(app):
    # the issue: "add it to CI for one recorded run per app"; only rv_roll and rollout are stored
    run = FIXTURES / app
    for name in ("can.log", "summary.json", "fsw_stats.json"):
        assert (run / name).is_file(), f"no replay reference for {app}: {run / name} missing"


def test_a_recording_without_its_stop_tick_gives_no_traceback(tmp_path):
    # the first 800 of the 1,641 lines of the stored rv_roll reference: about 0.2 s of ticks,
    # no STOP (what a run ended by SIGTERM leaves; the same traceback was reproduced with one)
    run = tmp_path / "cut"
    shutil.copytree(FIXTURES / "rv_roll", run)
    lines = (FIXTURES / "rv_roll" / "can.log").read_text().splitlines(keepends=True)
    (run / "can.log").write_text("".join(lines[:800]))
    proc = _hil("replay", str(run), "--timeout", "1")
    assert "Traceback" not in proc.stderr, proc.stderr[-600:]
    assert proc.returncode in (0, 1), (proc.returncode, proc.stdout, proc.stderr[-300:])
