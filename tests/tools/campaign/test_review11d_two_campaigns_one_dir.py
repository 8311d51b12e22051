"""Review 11d: two invocations on one DIR overwrite each other's finished rows.

``--resume`` is the command after a campaign that seems dead (a closed terminal, a hung
console); nothing stops it while the first invocation still runs: there is no lock on DIR
(tools/campaign_cmd.py), and each invocation keeps its own copy of the table in memory and
rewrites ``results.parquet`` from it after every run (``ResultTable.append``,
tools/campaign/results.py). The last writer wins: the other invocation's finished rows vanish
from the file, so the issue's "loses no finished run and repeats none" fails (a later
``--resume`` flies them again). Reproduced on 440f690 with two tables of one path: a row
appended by the first, then one by the second: the file holds only the second's.

Either the second table on a path in use is refused (the table is where every invocation
opens DIR: the natural place of a lock), or the file keeps every row of both.
Fails on 440f690: the first row is gone.
"""

from __future__ import annotations

from tools.campaign import results
from tools.campaign.results import ResultTable
from tools.errors import UsageError


def _record(run_id: str, index: int) -> dict:
    return {"run_id": run_id, "index": index, "scenario": "rv_roll_const_q", "sweep": "", "settings_json": "{}",
            "seed": index, "passed": True, "class": "", "wall_s": 1.0, "worker": "w", "how": "inprocess",
            "timeseries_sha256": None, "digest_fsw": None, "digest_plant": None, "failure": None,
            "failed_criteria": ""}


def test_a_second_table_on_a_path_in_use_is_refused_or_keeps_every_row(tmp_path):
    path = tmp_path / "results.parquet"
    first = ResultTable(path)
    try:
        second = ResultTable(path)
    except (UsageError, OSError) as exc:  # refused (a lock on the file): fine, if said in one line
        assert str(exc) and "\n" not in str(exc)
        return
    first.append(_record("0000000000000001", 0))
    second.append(_record("0000000000000002", 1))
    assert sorted(r["run_id"] for r in results.read(path)) == ["0000000000000001", "0000000000000002"]
