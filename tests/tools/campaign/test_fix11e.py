"""Fix 11e: the holes review 11e named without a test (each test says what it failed with before).

* ``**`` in a classify or derive expression ran unbounded integer powers (``9 ** 9 ** 9``: the
  client hung) and text arithmetic built huge strings: bounded / refused (tools/campaign/expr.py).
* ``--workers`` had no upper bound (a LocalCluster of 10^6 processes).
* "Worst runs" ranked a run without a value (a fault never detected) as the least bad.
* rows of several builds in one table: said in report.md (tools/campaign/provenance.py).
* a killed invocation that left its start mark is counted in the whole campaign's throughput,
  timed from its start to its last row.
* ``hil campaign report`` of rows judged by another version of DIR's file is refused.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

from tools import cli
from tools.campaign import population, report, runlist, spec
from tools.campaign.results import ResultTable

ROOT = Path(__file__).resolve().parents[3]
SMALL = """
[campaign]
scenario = "rv_roll_const_q"
runs = 2
set = { "run.duration_s" = 0.05 }
criteria = ["max(fault_detect_ms) <= 10"]
"""


def test_a_huge_integer_power_or_text_product_does_not_hang_the_client():
    # in a subprocess with a timeout: before the fix 9 ** 9 ** 9 (369 million digits) ran for
    # minutes (TimeoutExpired here) and "x" * 10**9 built a 1 GB string
    code = """
from pathlib import Path
from types import SimpleNamespace
from tools.campaign import engine, expr, runlist, spec
from tools.errors import UsageError
c = SimpleNamespace(classify=[(n, t, expr.parse(t)) for n, t in (
    ("huge", "9 ** 9 ** 9 > 1"), ("text", "fault_safe_state * 1000000000 == 'x'"), ("other", "true"))])
errors = []
assert engine.classify(c, {"fault_safe_state": "FAILSAFE"}, errors) == "other"
assert errors == ["huge: OverflowError"], errors
assert expr.evaluate(expr.parse("2 ** 1000 > 1"), {})            # 1000 bits: still computed
sweep = spec.Sweep("s", {"n": [9]}, {}, {"x.y": ("n ** n ** n", expr.parse("n ** n ** n"))}, None)
try:
    runlist.point_settings(SimpleNamespace(fixed={}, path=Path("c.toml")), sweep, {"n": 9})
except UsageError as exc:
    assert "\\n" not in str(exc) and "bits" in str(exc), exc
else:
    raise AssertionError("derive n ** n ** n accepted")
print("ok")
"""
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr[-2000:]


def test_workers_beyond_four_per_core_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(SMALL)
    # before the fix: accepted (a LocalCluster of a million worker processes would start)
    assert cli.main(["campaign", str(path), "--workers", "1000000", "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "per core" in err


def test_worst_runs_rank_a_run_without_a_value_worst(tmp_path):
    # three passed rows, max(fault_detect_ms) <= 10: never detected (None) is the worst, then
    # 50 ms, then 5 ms; before the fix None was ranked last (-inf, the least bad)
    c = SimpleNamespace(criteria=[population.parse("max(fault_detect_ms) <= 10")])
    rows = [{"run_id": rid, "passed": True, "class": "", "failed_criteria": "", "failure": None,
             "fault_detect_ms": v} for rid, v in (("a5", 5.0), ("bnone", None), ("c50", 50.0))]
    lines = [x for x in report._worst(c, rows, tmp_path) if x.startswith("| ") and "run_id" not in x]
    assert [x.split()[1] for x in lines] == ["bnone", "c50", "a5"]


def _dir_with_rows(tmp_path, builds):
    """A campaign directory (SMALL, its copy) with one journalled row per build of ``builds``."""
    tmp_path.mkdir(exist_ok=True)
    src = tmp_path / "small.toml"
    src.write_text(SMALL)
    out = tmp_path / "out"
    out.mkdir()
    shutil.copyfile(src, out / f"small{spec.COPY_SUFFIX}")
    c = spec.load(src)
    table = ResultTable(out / "results.parquet")
    for row, build in zip(runlist.build(c), builds):
        table.append({"run_id": row.run_id, "index": row.index, "scenario": row.scenario, "sweep": "",
                      "settings_json": row.settings_json, "seed": row.seed, "passed": True, "class": "",
                      "wall_s": 0.1, "worker": "w", "how": "inprocess", "fault_detect_ms": 5.0, "build": build,
                      "scenario_sha256": "ab" * 32,
                      "judged_by": json.dumps({"run_criteria": {}, "scenario_criteria": True, "classify": []})})
    table.close()
    return src, out


def test_the_report_says_its_rows_are_of_two_builds(tmp_path, capsys):
    a, b = "1" * 40, "2" * 40 + "+dirty"
    _, out = _dir_with_rows(tmp_path, (a, b))
    assert cli.main(["campaign", "report", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert f"builds {'1' * 12} (1 rows), {'2' * 12}+dirty (1 rows)" in text, text[:1500]
    _, out1 = _dir_with_rows(tmp_path / "one", (a, a))
    assert cli.main(["campaign", "report", str(out1)]) == 0
    assert "builds" not in (out1 / "report.md").read_text()        # one build: nothing to say


def test_the_report_refuses_rows_judged_by_another_version_of_its_file(tmp_path, capsys):
    # the rows were judged with no run criteria; DIR's copy now has one: exit 2, one line naming it
    _, out = _dir_with_rows(tmp_path, ("1" * 40, "1" * 40))
    copy = out / f"small{spec.COPY_SUFFIX}"
    copy.write_text(copy.read_text() + "[run_criteria]\nroll_rate_max_rad_s = [0.0, 15.0]\n")
    capsys.readouterr()
    assert cli.main(["campaign", "report", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "roll_rate_max_rad_s" in err, err


def test_a_killed_invocations_rows_and_time_count_in_the_whole_campaign(tmp_path):
    # invocation 1 ends: 3 runs in 6 s. Invocation 2 marks its start at t0, journals 2 rows, its
    # last at t0 + 4 s, and is killed. Invocation 3 starts: the totals get 5 runs, 10 s, 2 flights
    # (1 killed); it flies 1 run in 1 s: 6 runs in 11 s over 3
    out = tmp_path
    (out / "results.parquet").touch()
    report.write_meta(out, SimpleNamespace(finished=3, skipped=0, lost=[], wall_s=6.0, workers=1, runs_per_s=0.5))
    report.start_meta(out, 3)
    t0 = json.loads((out / "campaign_run.json").read_text())["open"]["started"]
    journal = out / "results.journal.jsonl"
    journal.write_text("{}\n{}\n")
    os.utime(journal, (t0 + 4.0, t0 + 4.0))
    os.utime(out / "results.parquet", (t0 - 100.0, t0 - 100.0))
    report.start_meta(out, 5)
    meta = json.loads((out / "campaign_run.json").read_text())
    assert (meta["total_finished"], meta["flights"], meta["killed"], meta["untimed"]) == (5, 2, 1, 0)
    assert abs(meta["total_wall_s"] - 10.0) < 0.01
    report.write_meta(out, SimpleNamespace(finished=1, skipped=5, lost=[], wall_s=1.0, workers=1, runs_per_s=1.0))
    meta = json.loads((out / "campaign_run.json").read_text())
    assert (meta["total_finished"], meta["flights"], meta["killed"]) == (6, 3, 1) and "open" not in meta
    assert abs(meta["total_wall_s"] - 11.0) < 0.01


def test_a_resume_over_rows_of_another_build_says_so(tmp_path, capsys, monkeypatch):
    # one row flown by build 111..., the resume (this checkout's build) flies the other: stderr
    # names both builds, and report.md says the population is of two (before the fix: nothing)
    from distributed import Client

    from tools.campaign import engine, provenance

    monkeypatch.setattr(engine, "open_client", lambda workers, scheduler: (
        Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None), None))
    src, out = _dir_with_rows(tmp_path, ("1" * 40,))
    assert cli.main(["campaign", str(src), "--out", str(out), "--resume"]) == 0
    err = capsys.readouterr().err
    here = provenance.build()
    assert f"builds {'1' * 12} (1 rows); this one is {here[:12] + here[40:]}" in err, err
    text = (out / "report.md").read_text()
    assert f"{'1' * 12} (1 rows)" in text and f"{here[:12] + here[40:]} (1 rows)" in text, text[:1500]


def test_refly_of_a_row_of_another_build_says_so(tmp_path, capsys):
    # the row (flown here, in process) relabelled as build 000...: the re-flight matches it
    # (exit 0) and says the builds differ; before the fix refly said nothing of the build
    from tools.campaign import engine, execute

    src = tmp_path / "small.toml"
    src.write_text(SMALL.replace("runs = 2", "runs = 1"))
    out = tmp_path / "out"
    out.mkdir()
    shutil.copyfile(src, out / f"small{spec.COPY_SUFFIX}")
    c = spec.load(src)
    (row,) = runlist.build(c)
    rec = engine.record(c, row, execute.fly(row.as_task(), "inprocess", {}, None, False, True), [])
    table = ResultTable(out / "results.parquet")
    table.append({**rec, "build": "0" * 40})
    table.close()
    capsys.readouterr()
    assert cli.main(["campaign", "refly", str(out), row.run_id, "--out", str(tmp_path / "refly")]) == 0
    assert f"the row was flown by build {'0' * 40}, this is " in capsys.readouterr().out
