"""Review 15c (common brief: "clear one-line errors for bad input (exit 2, no traceback)"):
``hil replay --timeout`` takes 0, a negative number or nan and reports a FAILED replay, exit 1,
the exit status of a build whose outputs differ.

``hil run`` refuses a ``--timeout`` outside 0.1-3600 s in one line, exit 2
(``tools/run_cmd.py`` ``MIN_TIMEOUT_S``); ``hil replay`` (``tools/replay_cmd.py``) passes any float
on to the fsw's watchdog and to its own receive timeouts:

    hil replay tests/data/replay/rv_roll --timeout=0     ->  "FAILED: the fsw fell silent", exit 1
    hil replay tests/data/replay/rv_roll --timeout=-1    ->  "FAILED: the fsw fell silent", exit 1
    hil replay tests/data/replay/rv_roll --timeout=nan   ->  "FAILED: the fsw never announced itself", exit 1

A CI script reads exit 1 as a regression of the build.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_bad_replay_timeout_is_a_usage_error(value):
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(FIXTURES / "rv_roll"),
                           f"--timeout={value}"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-400:], proc.stderr[-400:])
    assert "Traceback" not in proc.stderr and "--timeout" in proc.stderr, proc.stderr[-400:]
