"""Review 15b (issue 15, "hil replay RUN_DIR: feed a recorded run's sensor frames and ticks to a
fresh fsw"): the run a team most wants to replay, one whose fsw died, is refused.

When the fsw process dies (killed by the OOM killer or a watchdog, SIGKILL), `hil run` still
writes `summary.json` (failure: "flight software exited ...") and the plant's CAN log up to the
end; only `fsw_stats.json` is missing. `hil replay` then refuses: "no fsw_stats.json: not the
directory of a finished hil run" (exit 2), though every frame and the run's parameters are
there (the summary's `settings`: `control.*` are the fsw's parameters, ``tools/scenario.py``
``fsw_params``). Reproduced:

    hil run rollout_normal --duration 20 --mavlink none --no-plots --out R &   # lockstep
    sleep 6; kill -9 <the run's fsw.main>                                      # "NOT PASSED"
    hil replay R  ->  "hil: error: R: no fsw_stats.json: not the directory of a finished hil run"

Here that run directory is made from the stored rv_roll reference without its fsw_stats.json
(what the killed fsw leaves); the same build must replay it (identical, exit 0), as the
README's "recording without its STOP tick is replayed as far as it goes" does for a killed
`hil run`.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


def test_replay_of_a_run_whose_fsw_died_is_replayed(tmp_path):
    run = tmp_path / "fsw_died"
    shutil.copytree(FIXTURES / "rv_roll", run)
    (run / "fsw_stats.json").unlink()
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(run)], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0 and "identical" in proc.stdout, (proc.returncode, proc.stdout, proc.stderr[-400:])
