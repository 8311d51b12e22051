"""Review 11e: the verdict line ``hil campaign`` prints hides the runs a statistic left out.

Fix 11d made a fault nothing detected a missing ``fault_detect_ms`` (not -1), left out of a
population statistic "and counted" (tools/campaign/population.py): counted in report.md's
"runs without a value" column only. The lines the command prints, and its exit status, say
``criterion max(fault_detect_ms) <= 10: ok (actual 5)``, exit 0, for a campaign in which half
the faults were never detected: the user at the terminal (or a CI job on the exit status) sees
every fault detected within 5 ms. Reproduced on 2329d34 with two rows, detected at 5 ms and
undetected (the values of ``test_review11d_undetected_latency.py``: seed 000's silence and a
stuck roll rate).

What must hold: the printed line of such a criterion says that runs were left out (how many,
or "without a value" / "missing"). Fails on 2329d34.
"""

from __future__ import annotations

import shutil

from tools import cli
from tools.campaign import runlist, spec
from tools.campaign.results import ResultTable

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 2
set = { "run.duration_s" = 0.05 }
criteria = ["max(fault_detect_ms) <= 10"]
"""


def test_the_printed_verdict_says_runs_were_left_out(tmp_path, capsys):
    src = tmp_path / "lat.toml"
    src.write_text(FILE)
    out = tmp_path / "out"
    out.mkdir()
    shutil.copyfile(src, out / f"lat{spec.COPY_SUFFIX}")
    rows = runlist.build(spec.load(src))
    table = ResultTable(out / "results.parquet")
    for row, latency in zip(rows, (5.0, None)):     # detected at 5 ms; never detected
        table.append({"run_id": row.run_id, "index": row.index, "scenario": row.scenario, "sweep": "",
                      "settings_json": row.settings_json, "seed": row.seed, "passed": True, "class": "",
                      "wall_s": 0.1, "worker": "w", "how": "inprocess", "fault_detect_ms": latency,
                      "fault_detected": latency is not None})
    table.close()
    rc = cli.main(["campaign", "report", str(out)])
    line = next(x for x in capsys.readouterr().out.splitlines() if "max(fault_detect_ms)" in x)
    assert "1 of 2" in line or "without" in line or "missing" in line or "left out" in line, (
        f"exit {rc}, printed {line.strip()!r}: nothing says 1 of the 2 faults has no detection")
