"""Review 11d: two ``[[sweep]]`` tables of one name share (silently) the last one's run criteria.

A fault campaign is many sweeps, each with its own required reaction in ``run_criteria``
(campaigns/*_faults.toml); copying a sweep block and forgetting to rename it is the obvious
slip. Nothing checks that sweep names are unique (tools/campaign/spec.py), and the engine
hands each row the criteria of ``{s.name: s.run_criteria for s in c.sweeps}[row.sweep]``
(tools/campaign/engine.py; refly and the report's fault table do the same): the first sweep's
rows are judged by the last same-named sweep's criteria. Reproduced on 440f690: sweep "a"
requires ``roll_rate_max_rad_s = [0, 0.001]`` at y0 = 0.002 ft, a second sweep "a" requires
``[0, 1000]`` at y0 = 0.004 ft: both rows pass; renamed "b", the first row fails
``roll_rate_max_rad_s`` as it must.

Either the file is refused (one line) or every row is judged by its own sweep's criteria. The
rows are flown by a spy task on an in-process Dask client (no flight: the test checks what the
engine hands each row). Fails on 440f690: the y0 = 0.002 row is handed [0, 1000].
"""

from __future__ import annotations

import json

import pytest

from tools.campaign import engine, results, runlist, spec
from tools.errors import UsageError

FILE = """
[campaign]
scenario = "rv_roll_const_q"
set = { "run.duration_s" = 0.3 }
[[sweep]]
name = "a"
grid = { "vehicle.y0_ft" = [0.002] }
run_criteria = { roll_rate_max_rad_s = [0.0, 0.001] }
[[sweep]]
name = "a"
grid = { "vehicle.y0_ft" = [0.004] }
run_criteria = { roll_rate_max_rad_s = [0.0, 1000.0] }
"""


def spy(row: dict, mode: str, run_criteria: dict, *_args, **_kwargs) -> dict:
    """Flies nothing: returns, as a collected key, the run criteria the engine handed the row."""
    return {"run_id": row["run_id"], "summary": {"handed": json.dumps(run_criteria, sort_keys=True)},
            "criteria": {}, "passed": True, "how": "spy", "worker": "spy", "timeseries_sha256": None,
            "wall_s": 0.0}


def test_rows_of_two_sweeps_of_one_name_are_judged_by_their_own_criteria_or_refused(tmp_path):
    from distributed import Client

    path = tmp_path / "dup.toml"
    path.write_text(FILE)
    try:
        c = spec.load(path)
    except UsageError as exc:  # refused: fine, if in one line
        assert "\n" not in str(exc)
        return
    rows = runlist.build(c)
    c.collect = ["handed"]
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        engine.run(c, rows, tmp_path / "out", task=spy, progress=None, client=client)
    handed = {json.loads(r["settings_json"])["vehicle.y0_ft"]: json.loads(r["handed"])
              for r in results.read(tmp_path / "out")}
    assert handed == {0.002: {"roll_rate_max_rad_s": [0.0, 0.001]},
                      0.004: {"roll_rate_max_rad_s": [0.0, 1000.0]}}, handed


if __name__ == "__main__":
    pytest.main([__file__])
