"""Review 11c: runs with no value for a criterion's key vanish from the verdict without a word.

tools/campaign/population.py: "Runs where the key is missing (None, NaN) are left out of a
statistic and counted." ``Criterion.value`` returns that count, but ``report.verdicts`` drops it
(``value, _ = cr.value(column)``): neither report.md nor the command's output says how many runs
the statistic left out. A run that raises before its figures of merit exist (``failure`` set, every
collected key None) is then simply absent from ``p99(KEY) <= LIMIT``: on 398f724 the 10 runs
below, 3 of them crashed, give "| `p99(roll_rate_max_rad_s) <= 30.5` | 11 | yes |", as if the
population were the 7 that flew. The report must say, at the criterion, that 3 runs had no value.
"""

from __future__ import annotations

import re

from tools.campaign import report, results, spec

CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
runs = 10
collect = ["roll_rate_max_rad_s"]
criteria = ["p99(roll_rate_max_rad_s) <= 30.5"]
"""


def _record(i: int, value) -> dict:
    crashed = value is None
    return {"run_id": f"r{i:02d}", "index": i, "scenario": "rv_roll_const_q", "sweep": "", "settings_json": "{}",
            "seed": i, "passed": not crashed, "class": "", "wall_s": 1.0, "worker": "w", "how": "inprocess",
            "timeseries_sha256": None, "failure": "RuntimeError: boom" if crashed else None,
            "failed_criteria": "completed" if crashed else "", "roll_rate_max_rad_s": value}


def test_the_report_counts_the_runs_a_criterion_left_out(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    c = spec.load(path)
    table = results.ResultTable(tmp_path / "results.parquet")
    for i, value in enumerate([11.0] * 7 + [None] * 3):
        table.append(_record(i, value))
    report.write(c, tmp_path)
    text = (tmp_path / "report.md").read_text()
    line = next(ln for ln in text.splitlines() if "p99(roll_rate_max_rad_s) <= 30.5" in ln)
    rest = line.split("30.5", 1)[1]
    assert re.search(r"\b3\b", rest), f"no count of the 3 runs without a value in {line!r}"
