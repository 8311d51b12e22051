"""Review 11d: a ``--resume`` that has nothing left to fly erases the campaign's throughput.

The report's cost section ("Last invocation: N runs in T s on W workers = R runs/s") is read
from ``DIR/campaign_run.json``, which every invocation overwrites (``report.write_meta``). A
``--resume`` of a finished campaign (the obvious check that nothing is missing) flies nothing
and writes ``finished 0, wall_s 0.0, workers 0``: reproduced on 440f690, the report then says
"Last invocation: 0 runs in 0.0 s on 0 workers = 0.000 runs/s", and the flight's figure (the
one the README quotes, e.g. 1000 runs in 3299 s on 2 workers) is gone from DIR.

Here a one-row campaign's table and its flight's record are written as the engine leaves them;
the resume must leave the report's figure of that flight. Fails on 440f690.
"""

from __future__ import annotations

import json

from tools import cli
from tools.campaign import engine, runlist, spec
from tools.campaign.results import ResultTable

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_a_resume_with_nothing_to_fly_keeps_the_flights_throughput(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(FILE)
    out = tmp_path / "out"
    out.mkdir()
    c = spec.load(path)
    (row,) = runlist.build(c)
    ResultTable(out / "results.parquet").append(engine.record(
        c, row, {"summary": {"completed": True}, "criteria": {}, "passed": True, "wall_s": 1.5, "worker": "w",
                 "how": "inprocess", "timeseries_sha256": None}, []))
    (out / f"small{spec.COPY_SUFFIX}").write_text(FILE)
    (out / "campaign_run.json").write_text(json.dumps({"finished": 1, "skipped": 0, "lost": 0, "wall_s": 2.0,
                                                       "workers": 2, "runs_per_s": 0.5}))
    assert cli.main(["campaign", str(path), "--out", str(out), "--resume"]) in (0, 1)
    assert "1 runs in 2.0 s on 2 workers = 0.500 runs/s" in (out / "report.md").read_text()
