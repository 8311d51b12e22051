"""Review 11e: what a ``--resume`` says about the rows an earlier, killed invocation flew.

1. Throughput "over invocations" (fix 11d: ``campaign_run.json`` totals, the report's "the whole
   campaign: N runs in T s over K invocations") is written only when an invocation ends
   normally (``report.write_meta`` in ``tools/campaign_cmd.py``). A killed invocation's rows are
   kept (the journal) but never counted, so after a ``kill -9`` and a ``--resume`` the report
   calls the resumed part "the whole campaign". Reproduced on 2329d34: 2 rows from a killed
   invocation, a resume flies the third: "the whole campaign: 1 runs in 0.1 s over 1
   invocations" beside "3 runs in the table".
2. ``--keep RUN_ID`` with ``--resume``, for a row already in the table, does nothing and says
   nothing (the row is not flown again, so there is nothing to keep): the user who asked for a
   passing row's artifacts gets none and no word (``hil campaign refly`` would make them).
   Reproduced on 2329d34: exit 0, no ``DIR/runs/RUN_ID``, nothing on stderr about it.

What must hold: (1) the whole campaign's total counts the killed invocation's rows, or the
report does not call its total the whole campaign's; (2) the ``--keep`` of a row already flown is
refused (exit 2, one line), or the artifacts are there, or stderr names the row. Both fail on
2329d34.
"""

from __future__ import annotations

import json
import shutil

from tools import cli
from tools.campaign import engine, execute, runlist, spec
from tools.campaign.results import ResultTable

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 3
set = { "run.duration_s" = 0.05 }
"""


def _in_process_cluster(workers, scheduler):
    from distributed import Client
    return Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None), None


def _killed_after_two(tmp_path):
    """DIR as an invocation killed after its first two rows leaves it (journal, file copy, no
    parquet, no campaign_run.json); the campaign file and its rows."""
    src = tmp_path / "small.toml"
    src.write_text(FILE)
    out = tmp_path / "out"
    out.mkdir()
    shutil.copyfile(src, out / f"small{spec.COPY_SUFFIX}")
    c = spec.load(src)
    rows = runlist.build(c)
    table = ResultTable(out / "results.parquet")
    for row in rows[:2]:
        table.append(engine.record(c, row, execute.fly(row.as_task(), "inprocess", {}, None, False, True), []))
    return src, out, rows      # killed: no close


def test_the_whole_campaigns_throughput_counts_the_killed_invocations_rows(tmp_path, monkeypatch):
    monkeypatch.setattr(engine, "open_client", _in_process_cluster)
    src, out, _ = _killed_after_two(tmp_path)
    assert cli.main(["campaign", str(src), "--out", str(out), "--resume"]) == 0
    meta = json.loads((out / "campaign_run.json").read_text())
    text = (out / "report.md").read_text()
    assert "3 runs in the table" in text
    claims_whole = "the whole campaign:" in text
    assert meta["total_finished"] == 3 or not claims_whole, (
        f"the report's whole campaign is {meta['total_finished']} runs over {meta['flights']} invocations; "
        "the table has 3")


def test_keep_of_a_row_already_flown_is_not_silently_ignored(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(engine, "open_client", _in_process_cluster)
    src, out, rows = _killed_after_two(tmp_path)
    kept = rows[0].run_id                     # flown (and passed) by the killed invocation
    rc = cli.main(["campaign", str(src), "--out", str(out), "--resume", "--keep", kept])
    err = capsys.readouterr().err
    if rc == 2:
        assert len(err.strip().splitlines()) == 1
        return
    assert (out / "runs" / kept).is_dir() or kept in err, (
        f"exit {rc}: --keep {kept} (already in the table) kept nothing and said nothing")
