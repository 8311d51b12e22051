"""Review 15b (issue 15, "--can-log PATH with the format from the extension"): a CAN log path that
is one of the run's own files.

`hil run --can-log PATH` takes any path with a known extension (``interfaces/can/canlog.py``
``check_can_log_path``: extension and directory). ``RUN_DIR/timeseries.csv`` is the run's truth
log, which the plant writes too; python-can's CSV writer and the truth-log writer then share the
file. Reproduced by hand:

    hil run rv_roll_const_q --duration 0.3 --mavlink none --no-plots --out R \
        --can-log R/timeseries.csv        ->  "PASSED", exit 0
    head R/timeseries.csv                 ->  truth rows and "0.057,0x80,0,0,0,8,mxoAAAAAAAA=" mixed
    hil export R --mcap R.mcap            ->  Traceback ... ValueError: could not convert string
                                              to float: '0.00300.057'
    hil replay R                          ->  Traceback ... csv.py ... too many values to unpack

The run's data is destroyed, the run still says PASSED, and both readers end in a traceback. A
user's tool refuses such a path in one line (exit 2) before it starts, or keeps the two logs
apart; either way the truth log stays a truth log.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _hil(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_can_log_onto_the_runs_own_truth_log_is_refused_or_kept_apart(tmp_path):
    out = tmp_path / "run"
    proc = _hil("run", "rv_roll_const_q", "--duration", "0.3", "--mavlink", "none", "--no-plots",
                "--out", str(out), "--can-log", str(out / "timeseries.csv"))
    said = proc.stdout + proc.stderr
    assert "Traceback" not in said, said[-800:]
    if proc.returncode == 2:  # refused before the run: one line, nothing flown
        assert "--can-log" in said, said[-400:]
        return
    # flown: the truth log must still be the truth log (its header's columns, numbers in every row)
    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[0] == "t_s", header
    bad = [r for r in rows[1:] if len(r) != len(header)]
    assert not bad, f"{len(bad)} of {len(rows) - 1} rows of the truth log are not truth rows, e.g. {bad[0]}"
    export = _hil("export", str(out), "--mcap", str(tmp_path / "run.mcap"))
    assert "Traceback" not in export.stdout + export.stderr, export.stderr[-800:]


def test_can_log_onto_an_existing_directory_is_a_usage_error(tmp_path):
    # `--can-log D.log` where D.log is a directory: accepted (extension known, parent exists), the
    # run flown, the plant dies at start with IsADirectoryError in plant.stderr, and `hil run`
    # says only "RUN FAILED: plant exited with status 1 near tick 0: LocalBus was not properly
    # shut down" (exit 3): the user's mistake reported as a bench failure. The README: "an unknown
    # extension or a missing directory is a usage error"; a path that cannot be a file is one too.
    target = tmp_path / "frames.log"
    target.mkdir()
    out = tmp_path / "run"
    proc = _hil("run", "rv_roll_const_q", "--duration", "0.05", "--mavlink", "none", "--no-plots",
                "--out", str(out), "--can-log", str(target))
    assert proc.returncode == 2 and "--can-log" in proc.stderr and "Traceback" not in proc.stderr, \
        (proc.returncode, proc.stdout[-400:], proc.stderr[-400:])
    assert not out.exists()  # refused before the run directory is made, as the other --can-log errors
