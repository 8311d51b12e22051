"""Review 11e: two campaigns on one Dask cluster that fly the same row share one task, so the
second gets the first's run (its mode, run criteria and artifact directory).

``engine.run`` submits each row under the key ``run-<run_id>`` (tools/campaign/engine.py), and
run_id is a hash of (scenario, settings, seed) only. Dask's scheduler identifies a task by its
key: a second client submitting a key that is in flight is handed the existing task, and the
function and arguments it sent are dropped. So with ``--scheduler`` (the issue's "existing
cluster", shared by a team), a campaign flown with ``--bus``, or with edited ``[run_criteria]``,
into DIR_B while a colleague flies the same file in process into DIR_A records DIR_A's runs:
``how = inprocess``, verdicts by A's criteria, B's failed-run artifacts written into DIR_A.
Reproduced on 2329d34 with two clients of one in-process cluster and a task that reports the
mode and criteria it was given: B's row says A's ("inprocess", A's limit).

What must hold: each campaign's rows are flown with its own arguments (mode, run criteria).
Fails on 2329d34.
"""

from __future__ import annotations

import json
import threading
import time

from tools.campaign import engine, results, runlist, spec

SMALL = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""
STARTED = threading.Event()


def _spy(row: dict, mode: str, run_criteria: dict, artifacts, keep_all=False, *_args) -> dict:
    """Flies nothing; reports the mode and run criteria it was handed, after 1 s."""
    STARTED.set()
    time.sleep(1.0)
    return {"run_id": row["run_id"], "summary": {"judged_by": json.dumps(run_criteria, sort_keys=True)},
            "criteria": {}, "passed": True, "how": mode, "worker": "spy", "timeseries_sha256": None, "wall_s": 1.0}


def test_a_second_campaign_on_a_shared_cluster_flies_its_rows_with_its_own_arguments(tmp_path):
    from distributed import Client, LocalCluster

    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    mine, theirs = spec.load(path), spec.load(path)
    for c, top in ((theirs, 25.0), (mine, 15.0)):
        c.collect, c.run_criteria = ["judged_by"], {"roll_rate_max_rad_s": [0.0, top]}
    rows = runlist.build(mine)
    assert [r.run_id for r in rows] == [r.run_id for r in runlist.build(theirs)]   # the same row
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as a, Client(cluster) as b:
        first = threading.Thread(target=engine.run, args=(theirs, rows, tmp_path / "A"),
                                 kwargs={"task": _spy, "progress": None, "client": a, "mode": "inprocess"})
        first.start()
        assert STARTED.wait(10.0)
        engine.run(mine, rows, tmp_path / "B", task=_spy, progress=None, client=b, mode="bus")
        first.join(10.0)
    (row,) = results.read(tmp_path / "B")
    assert (row["how"], json.loads(row["judged_by"])) == ("bus", mine.run_criteria), (
        f"campaign B's row was flown with A's arguments: how {row['how']}, criteria {row['judged_by']}")
