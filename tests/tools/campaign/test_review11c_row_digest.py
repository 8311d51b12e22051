"""Review 11c: a campaign row must carry the run's digests, not only the truth log's SHA-256.

Issue 11: "The run of any row can be re-flown with `hil run` and gives the same digest." The
bench's digests are ``digest_fsw`` and ``digest_plant`` of ``hil run``'s summary.json (every
frame a node accepted, every tick it ran, the plant's float64 state each tick:
``interfaces/can/digest.py``). A row of ``results.parquet`` keeps only ``timeseries_sha256``,
the hash of ``timeseries.csv``, whose values are printed to 9 significant digits: two runs
whose plant state differs in the 13th digit write the same CSV bytes (shown below), so
``hil campaign refly`` saying "matches the row" does not prove the re-flown run is the row's
run. Failed on 398f724: the row has no ``digest_plant`` / ``digest_fsw`` at all.
"""

from __future__ import annotations

from tools import scenario
from tools.campaign import engine, execute, runlist, spec
from tools.inprocess import InProcessRun

CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.3, "vehicle.y0_ft" = 0.005 }
collect = ["roll_rate_max_rad_s"]
"""


def _fly(settings: dict) -> dict:
    return execute.fly({"run_id": "r", "scenario": "rv_roll_const_q", "settings": settings}, "inprocess", {}, None)


def test_the_truth_log_hash_cannot_tell_two_different_runs_apart():
    # the premise: y0 changed by 2e-13 relative changes the plant's float64 state (its digest),
    # not one printed digit of timeseries.csv
    a = _fly({"run.duration_s": 0.3, "vehicle.y0_ft": 0.005})
    b = _fly({"run.duration_s": 0.3, "vehicle.y0_ft": 0.005000000000001})
    assert a["timeseries_sha256"] == b["timeseries_sha256"]
    runs = []
    for y0 in ("0.005", "0.005000000000001"):
        run = InProcessRun(scenario.load("rv_roll_const_q", {"run.duration_s": "0.3", "vehicle.y0_ft": y0}))
        run.run()
        runs.append(run.digest_plant.hexdigest)
    assert runs[0] != runs[1]


def test_a_row_records_the_digests_hil_run_reports(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    c = spec.load(path)
    (row,) = runlist.build(c)
    result = execute.fly(row.as_task(), "inprocess", {}, None)
    rec = engine.record(c, row, result, engine.varied_keys(c))
    # InProcessRun's digests are those of `hil run` over two processes (tests/tools/campaign/test_fault_rows.py)
    run = InProcessRun(scenario.load("rv_roll_const_q", {k: execute.setting_text(v) for k, v in row.settings.items()}))
    run.run()
    assert rec.get("digest_plant") == run.digest_plant.hexdigest
    assert rec.get("digest_fsw") == run.digest_fsw.hexdigest
