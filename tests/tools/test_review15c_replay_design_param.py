"""Review 15c (issue 15, "hil replay", and the common brief's "clear one-line errors for bad input
(exit 2)"): ``hil replay --param`` of a parameter the coefficient tables are designed for is a
"FAILED" replay, exit 1, the exit status of a changed law.

The README ("Replay and export") offers ``hil replay runs/fig22 --param CTRL_PD=24`` to see "what
a change does, tick by tick"; ``tools/replay_cmd.py`` checks the value against the app's table
(out of range: exit 2, one line) but not whether the parameter is a DESIGN one (an input of the
designed coefficient tables: mrv's CTRL_CG, the roll-out's four). The fresh fsw then refuses it
at start-up and replay reports that as a failed replay, exit 1, with the fsw's advice for
``python -m fsw.main`` ("use hil design ... --coefficients FILE"), an option replay does not have:

    hil replay tests/data/replay/mrv --param CTRL_CG=0.70
      ->  "hil replay tests/data/replay/mrv: FAILED: the fsw exited (2) (fsw: parameter refused:
           CTRL_CG=0.7 needs coefficient tables designed for it (these are for 0.69): ...)", exit 1

A script that runs replay as the regression check reads exit 1 as "the build's outputs differ".
Acceptable: the replay flown with tables designed for the value (as ``hil run`` does: a verdict,
exit 0 or 1 with "identical" / "DIFFERENT"), or a one-line usage error, exit 2.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


def test_replay_param_of_a_designed_table_input_is_a_verdict_or_a_usage_error():
    # CTRL_CG: the trim tables' CG, 0.60-0.75 of the length (fsw/apps/mrv/app.py; section 7: 69 %)
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(FIXTURES / "mrv"), "--param",
                           "CTRL_CG=0.70"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    said = proc.stdout + proc.stderr
    assert "Traceback" not in said, said[-800:]
    verdict = proc.returncode in (0, 1) and ("identical" in proc.stdout or "DIFFERENT" in proc.stdout)
    usage = proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and "CTRL_CG" in proc.stderr
    assert verdict or usage, (proc.returncode, said[-800:])
