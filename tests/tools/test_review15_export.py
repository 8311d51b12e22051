"""Review 15 (issue 15, `hil export --mcap` and `hil replay`): a run whose CAN log was written
elsewhere with `hil run --can-log PATH` (README: "writes the plant's CAN log ... to PATH";
RUN_DIR/can.log is then not written, and nothing in the run directory says where it went).

* `hil export RUN_DIR --mcap OUT` then writes an MCAP without a single CAN frame and exits 0
  ("wrote ...: 200 messages on 1 channels (timeseries.csv 200)"): the issue's "the CAN frames
  (decoded signals) ... in one MCAP file" silently not met. Either the frames are there or the
  user is told (exit 2, one line).
* `hil replay RUN_DIR` says "no can.log: not the directory of a finished hil run" of a finished
  run (exit 2): the message is false; the user is not told that the log is elsewhere.

Reproduction: `hil run rv_roll_const_q --duration 0.2 --no-plots --out R --can-log /tmp/r.asc;
hil export R --mcap /tmp/r.mcap` (exit 0, no /can/ channel); `hil replay R`.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import pytest
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]


def _hil(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="module")
def run_with_log_elsewhere(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("elsewhere")
    run, log = tmp / "run", tmp / "frames.asc"
    proc = _hil("run", "rv_roll_const_q", "--duration", "0.1", "--mavlink", "none", "--no-plots",
                "--out", str(run), "--can-log", str(log))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return run, log


def test_export_of_a_run_with_its_can_log_elsewhere_has_its_frames_or_says_why(run_with_log_elsewhere, tmp_path):
    run, log = run_with_log_elsewhere
    out = tmp_path / "run.mcap"
    proc = _hil("export", str(run), "--mcap", str(out))
    if proc.returncode == 2:   # refused: one line, no traceback
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr
        return
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out, "rb") as fh:
        topics = [c.topic for _, c, _ in make_reader(fh).iter_messages()]
    n_frames = sum(1 for _ in can.LogReader(str(log)))
    assert sum(t.startswith("/can/") for t in topics) == n_frames > 0, proc.stdout


def test_replay_does_not_call_a_finished_run_unfinished(run_with_log_elsewhere):
    run, _ = run_with_log_elsewhere
    proc = _hil("replay", str(run))
    assert "not the directory of a finished hil run" not in proc.stderr, proc.stderr
