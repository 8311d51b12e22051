"""Fix 11d: the journal, the lock on DIR, fault rows that injected nothing, kept artifacts, the
throughput record over invocations, colliding seeds and ``wilson_lo`` (each test says whether
it failed before the fix)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

from tools import cli
from tools import scenario as scenarios
from tools.campaign import engine, execute, population, report, results, runlist, spec
from tools.campaign.engine import Outcome
from tools.campaign.results import ResultTable

ROOT = Path(__file__).resolve().parents[3]
SMALL = """
[campaign]
scenario = "rv_roll_const_q"
runs = 2
set = { "run.duration_s" = 0.05 }
"""


def _record(run_id: str, index: int) -> dict:
    return {"run_id": run_id, "index": index, "scenario": "rv_roll_const_q", "sweep": "", "settings_json": "{}",
            "seed": index, "passed": True, "class": "", "wall_s": 1.0, "worker": "w", "how": "inprocess",
            "timeseries_sha256": None, "digest_fsw": None, "digest_plant": None, "failure": None,
            "failed_criteria": "", "fault_detect_ms": None, "x": 0.1 * index}


def test_rows_of_a_campaign_killed_between_two_compactions_are_kept(tmp_path):
    # a writer killed by SIGKILL after two appends and before any parquet write: both rows are
    # read back (journal), a torn last line is skipped, and closing the table compacts it
    path = tmp_path / "results.parquet"
    code = ("import json, os, sys; from tools.campaign.results import ResultTable; t = ResultTable(sys.argv[1]); "
            "[t.append(json.loads(r)) for r in sys.argv[2:]]; os.kill(os.getpid(), 9)")
    proc = subprocess.run([sys.executable, "-c", code, str(path), json.dumps(_record("a", 0)),
                           json.dumps(_record("b", 1))], cwd=ROOT)
    assert proc.returncode == -9 and not path.exists()
    with open(results.journal_path(path), "a") as fh:
        fh.write('{"run_id": "c", "ind')          # a line cut by the kill
    table = ResultTable(path)
    assert table.done == {"a", "b"}
    table.close()
    assert path.exists() and results.journal_path(path).stat().st_size == 0
    rows = results.read(path)
    assert [r["run_id"] for r in rows] == ["a", "b"] and rows[1]["x"] == 0.1 and rows[0]["fault_detect_ms"] is None


def test_a_second_invocation_on_a_locked_dir_is_refused_in_one_line(tmp_path, capsys):
    # failed before the fix: no lock, the second invocation flew into the same DIR
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    out = tmp_path / "out"
    out.mkdir()
    fd = results.lock(out)
    try:
        rc = cli.main(["campaign", str(path), "--out", str(out)])
    finally:
        os.close(fd)
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and f"pid {os.getpid()}" in err, err
    assert not results.exists(out)


def test_a_fault_row_whose_plant_injected_nothing_does_not_pass_a_reaction_requirement():
    # failed before the fix: a run whose fault never happened "verified" fault_detected = false
    sc = scenarios.load("rv_roll_const_q", {"run.duration_s": "0.3", "fault.kind": "delay", "fault.ticks": "20",
                                            "fault.from_s": "0.1", "fault.for_s": "0.1"})
    summary = {"completed": True, "faults_injected": {"delayed": 0, "dropped": 0}, "fault_detected": False,
               "frames_lost": 0, "integrity_errors": 0, "duplicates": 0, "out_of_order": 0, "tick_gaps": 0}
    criteria, passed = execute.judge(sc, summary, {"fault_detected": False}, scenario_criteria=False)
    assert not passed and criteria["fault_injected"]["ok"] is False
    summary["faults_injected"]["delayed"] = 100
    criteria, _ = execute.judge(sc, summary, {"fault_detected": False}, scenario_criteria=False)
    assert criteria["fault_injected"]["ok"] is True
    criteria, _ = execute.judge(sc, {**summary, "faults_injected": {}}, {}, scenario_criteria=False)
    assert "fault_injected" not in criteria  # no reaction required: no fault requirement to judge


def _spy(row: dict, mode: str, run_criteria: dict, artifacts, keep_all=False, *_args) -> dict:
    """Flies nothing: returns, as a collected key, whether the engine asked for its artifacts."""
    return {"run_id": row["run_id"], "summary": {"kept": bool(keep_all)}, "criteria": {}, "passed": True,
            "how": "spy", "worker": "spy", "timeseries_sha256": None, "wall_s": 0.0}


def test_keep_asks_for_the_named_runs_artifacts_only(tmp_path):
    # failed before the fix: no way to select runs whose artifacts are kept
    from distributed import Client

    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    c = spec.load(path)
    c.collect = ["kept"]
    rows = runlist.build(c)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        engine.run(c, rows, tmp_path / "out", task=_spy, progress=None, client=client, keep={rows[1].run_id})
    kept = {r["run_id"]: r["kept"] for r in results.read(tmp_path / "out")}
    assert kept == {rows[0].run_id: False, rows[1].run_id: True}


def test_the_throughput_record_adds_up_over_invocations(tmp_path):
    # 3 runs in 6 s, then a resume with nothing (kept), then 1 run in 2 s: 4 runs in 8 s over 2
    report.write_meta(tmp_path, Outcome(finished=3, wall_s=6.0, workers=2))
    report.write_meta(tmp_path, Outcome(skipped=3))
    report.write_meta(tmp_path, Outcome(finished=1, skipped=3, wall_s=2.0, workers=1))
    meta = json.loads((tmp_path / "campaign_run.json").read_text())
    assert (meta["finished"], meta["total_finished"], meta["total_wall_s"], meta["flights"]) == (1, 4, 8.0, 2)


def test_a_colliding_seed_changes_that_row_only(tmp_path):
    # the review's case (seed 972: draws 388 and 897 share a 31-bit seed): draw 897 re-derives
    # its seed with salt 1; all other 999 rows keep row_seed(972, '', 0, i)
    path = tmp_path / "mc.toml"
    path.write_text(SMALL.replace("runs = 2", "runs = 1000\nseed = 972")
                    + '[dispersions]\n"vehicle.y0_ft" = { dist = "uniform", lo = 0.002, hi = 0.008 }\n')
    rows = runlist.build(spec.load(path))
    moved = [r.index for r in rows if r.seed != runlist.row_seed(972, "", 0, r.index)]
    assert moved == [897] and rows[897].seed == runlist.row_seed(972, "", 0, 897, 1)
    assert runlist.row_seed(972, "", 0, 388) == runlist.row_seed(972, "", 0, 897)


def test_wilson_lo_is_the_lower_end_of_the_wilson_interval():
    # Wilson (JASA 1927) with k = n: lower end n / (n + z^2), z = 1.959964 for 95 %
    cr = population.parse("wilson_lo(pass) >= 0.997")
    value, missing = cr.value([True] * 1000 + [None])
    assert missing == 1 and math.isclose(value, 1000 / (1000 + 1.959964 ** 2), rel_tol=1e-6)
    assert not cr.holds(value) and population.parse("fraction(pass) >= 0.997").holds(1.0)


def test_a_classify_rule_whose_arithmetic_fails_is_named_in_the_row(tmp_path):
    # the row is classified by the next rule (test_review11d_classify_arithmetic.py) and says
    # which rule failed for it, and how; a rule that only lacks a key is not an error
    path = tmp_path / "c.toml"
    path.write_text(SMALL + '[classify]\nratio = "a / b > 1"\nmissing = "nokey > 1"\nok = "true"\n')
    c = spec.load(path)
    (row, _) = runlist.build(c)
    result = {"summary": {"a": 1.0, "b": 0}, "criteria": {}, "passed": True, "wall_s": 0.1, "worker": "w",
              "how": "inprocess", "timeseries_sha256": None}
    rec = engine.record(c, row, result, [])
    assert rec["class"] == "ok" and rec["class_errors"] == "ratio: ZeroDivisionError"
    assert "class_errors" not in engine.record(c, row, {**result, "summary": {"a": 1.0, "b": 2}}, [])
