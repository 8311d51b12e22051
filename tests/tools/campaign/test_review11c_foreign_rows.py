"""Review 11c: after an edited campaign is resumed, the report judges rows it no longer flies.

``hil campaign FILE --out DIR --resume`` with a FILE that differs from DIR's copy prints "note:
... rows are matched by run_id" (tools/campaign_cmd.py) and flies the new run list's missing
rows; the rows of the old file stay in results.parquet, and ``report.write`` takes every row of
the table: the pass fraction, its intervals and the population criteria are then computed over
two populations (e.g. a dispersion narrowed after a first flight: the old, wider draws still
count). On 398f724, 3 rows of the current run list that pass and 2 rows of an earlier version
of the file that failed give "3 of 5 runs passed: **0.6000**" and ``fraction(pass) >= 0.9``
fails; the campaign the file describes passed 3 of 3.
"""

from __future__ import annotations

from tools.campaign import report, results, runlist, spec

CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
runs = 3
seed = 4
set = { "run.duration_s" = 0.2 }
collect = ["roll_rate_max_rad_s"]
criteria = ["fraction(pass) >= 0.9"]
[dispersions]
"vehicle.y0_ft" = { dist = "uniform", lo = 0.002, hi = 0.004 }
"""


def _record(i: int, run_id: str, passed: bool) -> dict:
    return {"run_id": run_id, "index": i, "scenario": "rv_roll_const_q", "sweep": "", "settings_json": "{}",
            "seed": i, "passed": passed, "class": "", "wall_s": 1.0, "worker": "w", "how": "inprocess",
            "timeseries_sha256": None, "failure": None, "failed_criteria": "" if passed else "roll_rate_max_rad_s",
            "roll_rate_max_rad_s": 20.0 if passed else 40.0}


def test_the_report_judges_only_the_rows_of_the_campaign_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    c = spec.load(path)
    table = results.ResultTable(tmp_path / "results.parquet")
    for r in runlist.build(c):
        table.append(_record(r.index, r.run_id, True))
    for i, old in enumerate(("0123456789abcdef", "fedcba9876543210")):   # rows of an earlier version of the file
        table.append(_record(3 + i, old, False))
    verdicts = report.write(c, tmp_path)
    assert "3 of 3 runs passed" in (tmp_path / "report.md").read_text()
    assert verdicts["fraction(pass) >= 0.9"] == (1.0, True, 0)   # (value, holds, runs without a value)
