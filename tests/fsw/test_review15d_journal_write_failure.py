"""Review 15d: a parameter journal (``fsw/param_journal.py``) that cannot be written.

The journal is bookkeeping for ``hil replay``; the flight software must not stop flying because
its disk is full. ``/dev/full`` opens for append and fails every write with ENOSPC, as a full
disk does, so it stands in for one here.

* ``fsw.main --param-journal /dev/full``: the start line's flush raises OSError outside the
  ``try`` that guards the open: a traceback and exit 1, where a journal path that cannot be
  opened gets a one-line ``fsw: --param-journal ...`` and exit 2 (STYLE: bad input is one line,
  exit 2). Failed on h-review15d's base (6eb5fc4): traceback, exit 1.
* a journal whose writes start failing in flight (disk filled during the run): an accepted
  PARAM_SET makes ``apply_param_changes`` raise OSError out of the executive's between-ticks
  hook, i.e. the fsw process dies of its log. Failed on 6eb5fc4: OSError from ``run_tick``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fsw.apps.rv_roll import app as rv
from fsw.param_journal import ParamJournal
from interfaces.can.codec import E2ECodec, dbc_path

ROOT = Path(__file__).resolve().parents[2]
FULL = "/dev/full"

pytestmark = pytest.mark.skipif(not os.path.exists(FULL), reason="needs /dev/full (Linux)")


def test_a_journal_that_cannot_be_written_at_start_is_a_one_line_error(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "fsw.main", "--app", "rv_roll", "--can", f"localbus:{tmp_path / 'bus'}",
         "--mavlink", "none", "--tick-timeout", "1", "--param-journal", FULL],
        cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stderr.strip().startswith("fsw: --param-journal"), proc.stderr


def test_an_in_flight_change_with_the_disk_full_does_not_stop_the_law():
    app = rv.build(rv.new_param_table(), None, E2ECodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES))
    journal = ParamJournal(FULL)   # opens; every write fails (ENOSPC)
    app.param_journal = journal
    for k in range(3):
        app.executive.run_tick(k)
    assert app.params.set("CTRL_PD", 27.0) is None  # an accepted PARAM_SET (seed 000 pd 25 -> 27 rad/s)
    for k in range(3, 6):
        app.executive.run_tick(k)   # must keep flying: the change applied, the journal's failure not fatal
    assert app.params.get("CTRL_PD") == 27.0
    assert app.param_changes == [(3, {"CTRL_PD": 27.0})]
    assert app.executive.tick == 5
