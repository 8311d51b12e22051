"""Review 11e: ``hil campaign refly`` refuses a campaign whose rows are still in the journal only.

Fix 11d records each finished run in ``DIR/results.journal.jsonl`` and writes
``results.parquet`` at the end and at most every ``COMPACT_S`` = 60 s (tools/campaign/results.py).
A campaign killed in its first minute (``kill -9``, a lost ssh session, the OOM killer) leaves
the journal and no parquet file. ``hil campaign report DIR`` and ``--resume`` read the journal
(``results.exists``, ``results.read``), and the report's "Worst runs" table prints
``hil campaign refly DIR RUN_ID`` for each; but ``refly`` looks for ``results.parquet`` only and
answers "DIR: no results.parquet there", exit 2, for a row the report has just listed.
Reproduced on 2329d34.

What must hold: a row in the journal of a killed campaign re-flies (and matches: the same
in-process run). Fails on 2329d34 (exit 2).
"""

from __future__ import annotations

import shutil

from tools import cli
from tools.campaign import engine, execute, runlist, spec
from tools.campaign.results import ResultTable

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_a_row_of_the_journal_of_a_killed_campaign_re_flies(tmp_path, capsys):
    src = tmp_path / "small.toml"
    src.write_text(FILE)
    out = tmp_path / "out"
    out.mkdir()
    shutil.copyfile(src, out / f"small{spec.COPY_SUFFIX}")      # as hil campaign leaves DIR
    c = spec.load(src)
    (row,) = runlist.build(c)
    result = execute.fly(row.as_task(), "inprocess", {}, None, False, True)
    ResultTable(out / "results.parquet").append(engine.record(c, row, result, []))   # then killed: no close
    assert cli.main(["campaign", "report", str(out)]) == 0     # the report reads the journal ...
    assert f"hil campaign refly {out} {row.run_id}" in (out / "report.md").read_text()
    capsys.readouterr()
    rc = cli.main(["campaign", "refly", str(out), row.run_id, "--out", str(tmp_path / "refly")])
    text = capsys.readouterr()
    assert rc == 0, f"exit {rc}: {text.err.strip() or text.out.strip()}"   # ... refly does not
