"""Review 11e: a campaign row does not say which build of the bench flew it, so a ``--resume``
after a change of the flight software or the plant mixes two builds in one population, silently.

A row's run_id is a hash of (scenario name, settings, seed) (tools/campaign/runlist.py) and its
columns (tools/campaign/results.py) name neither the source revision nor the scenario file's
contents. ``--resume`` skips every run_id already in the table, so a campaign half flown, then
resumed after a change of the law (session 7 did exactly that to the roll-out: the axis share,
then the 1000 runs re-flown), reports old-law and new-law rows as one population with one pass
fraction, Wilson interval and p99; nothing warns (the report's "another version of the bench,
whose run ids differ" holds only when the settings changed). ``hil campaign refly`` of an old
row at a new revision prints DIFFERS with no hint that the build, not the run, changed. The
README's "each row reproducible from (scenario, settings, seed) alone" needs "and the build".
Reproduced on 2329d34 by reading the row below: no value of it names the revision.

What must hold: a row records the revision it was flown from (``git rev-parse HEAD`` here, in
any column), so a resume or a refly can tell a row of another build. Fails on 2329d34.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from tools.campaign import engine, execute, runlist, spec

ROOT = Path(__file__).resolve().parents[3]
FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_a_row_names_the_revision_that_flew_it(tmp_path):
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: no revision to compare with")
    path = tmp_path / "c.toml"
    path.write_text(FILE)
    c = spec.load(path)
    (row,) = runlist.build(c)
    rec = engine.record(c, row, execute.fly(row.as_task(), "inprocess", {}, None, False, True), [])
    named = [k for k, v in rec.items() if isinstance(v, str) and head[:12] in v]
    assert named, f"no column of the row names revision {head[:12]}: {sorted(rec)}"
