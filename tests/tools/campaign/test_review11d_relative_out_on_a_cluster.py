"""Review 11d: with ``--scheduler`` and a relative ``--out``, failed runs' artifacts land in the
worker's working directory, not in DIR.

The engine hands each task ``str(out / "runs")`` as given on the command line
(tools/campaign/engine.py); a worker of an existing cluster resolves a relative path against its
own working directory. Reproduced on 440f690 on loopback, one machine and one filesystem:
``dask scheduler`` + ``dask worker`` started in /tmp/r11d, ``hil campaign failrow.toml
--scheduler tcp://127.0.0.1:8798 --out rel-out`` from /tmp/r11d/client: results.parquet and
report.md in /tmp/r11d/client/rel-out, the failed run's ``timeseries.csv`` and ``summary.json``
in /tmp/r11d/rel-out/runs/RUN_ID (DIR/runs does not exist). The issue keeps artifacts exactly
for the failed runs; here they are lost from the campaign's directory.

The test runs the engine with a relative ``out`` on an in-process Dask client and a spy task
that records the artifacts directory it is handed; that directory must name DIR/runs whatever
the worker's working directory (an absolute path). Fails on 440f690: it is ``out/runs``.
"""

from __future__ import annotations

import os

from tools.campaign import engine, results, runlist, spec

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def spy(row: dict, mode: str, run_criteria: dict, artifacts, *_args, **_kwargs) -> dict:
    """Flies nothing: returns, as a collected key, the artifacts directory it was handed."""
    return {"run_id": row["run_id"], "summary": {"artifacts": artifacts}, "criteria": {}, "passed": False,
            "how": "spy", "worker": "spy", "timeseries_sha256": None, "wall_s": 0.0}


def test_the_artifacts_directory_handed_to_a_worker_is_absolute(tmp_path, monkeypatch):
    from distributed import Client

    path = tmp_path / "c.toml"
    path.write_text(FILE)
    monkeypatch.chdir(tmp_path)
    c = spec.load(path)
    c.collect = ["artifacts"]
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        engine.run(c, runlist.build(c), type(tmp_path)("out"), task=spy, progress=None, client=client)
    (row,) = results.read(tmp_path / "out")
    assert os.path.isabs(row["artifacts"]) and os.path.samefile(os.path.dirname(row["artifacts"]), tmp_path / "out"), \
        row["artifacts"]
