"""Review 15b (issue 15, "hil export RUN_DIR --mcap OUT.mcap"): an output path that is one of the
run's own files destroys it.

`hil export` opens OUT for writing before it reads the run (``tools/export_cmd.py``), and takes
any OUT (no extension, no check against the run's files). `--mcap RUN/can.log` (a slip of
tab completion) truncates the CAN log it is about to read, the recording `hil replay` needs:
the run's regression reference is gone, replaced by an MCAP header. Reproduced on a copy of a
finished run:

    hil export R --mcap R/timeseries.csv  ->  Traceback ... StopIteration; R/timeseries.csv
                                              (2,144 lines) is now 44 bytes: "\\x89MCAP0\\r\\n..."

A user's tool refuses that in one line (exit 2) and leaves the run as it was.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


@pytest.mark.parametrize("name", ["can.log", "summary.json"])
def test_export_onto_a_file_of_the_run_is_refused_and_the_run_kept(name, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(FIXTURES / "rv_roll", run)
    before = (run / name).read_bytes()
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "export", str(run), "--mcap", str(run / name)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert (run / name).read_bytes() == before, f"hil export overwrote the run's {name}"
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, (proc.returncode, proc.stderr[-400:])
