"""Review 11d: the cost of recording a finished run grows with the table (the whole parquet is
rewritten after every run), so the engine's overhead per row is not bounded.

The issue asks for campaigns of thousands of runs that scale "from this laptop to a cluster", and
for the engine's overhead under 5 % of a 10 s seed 000 run (0.8-2.3 s of wall here: README,
Benchmarks). ``ResultTable.append`` rewrites every row to a new parquet file each time
(tools/campaign/results.py), so N runs cost O(N^2): measured on 440f690 under a load of ~8,
607 ms per append at 5,000 rows and 3.6 s at 20,000 rows (against the README's 24-56 ms,
measured over the first 200 rows). At 5,000 rows the client alone then takes longer per row
than two workers take to fly one, and a cluster's results queue behind it.

Asserted as a ratio measured side by side (the machine's load cancels): an append to a 4,000-row
table may cost at most 4x one to a 200-row table (an append-only record is O(1); [C] chosen: 4x
leaves room for the file's metadata and the OS cache; any append of 10 ms or less passes). Fails on 440f690 (ratio ~20-40).
"""

from __future__ import annotations

import time

from tools.campaign.results import ResultTable

FLOOR_S = 0.01
"""[C] chosen: an append of 10 ms or less passes whatever the ratio (an O(1) append costs
microseconds, where the ratio is noise; 10 ms is under 1 % of a 10 s seed 000 run here)."""


def _record(i: int) -> dict:
    """A realistic row: the fixed columns, 6 dispersed settings and 9 collected keys (the roll-out
    dispersion campaign's shape)."""
    rec = {"run_id": f"{i:016x}", "index": i, "scenario": "rollout_normal", "sweep": "",
           "settings_json": '{"a": %d.125, "b": 0.5}' % i, "seed": i, "passed": i % 7 != 0, "class": "",
           "wall_s": 1.0 + i * 1e-4, "worker": "worker@tcp://127.0.0.1:40000", "how": "inprocess",
           "timeseries_sha256": "a" * 64, "digest_fsw": "b" * 64, "digest_plant": "c" * 64, "failure": None,
           "failed_criteria": "" if i % 7 else "within_desired"}
    rec.update({f"set.k{k}": i * 0.001 + k for k in range(6)})
    rec.update({f"key{k}": i * 0.01 - k for k in range(9)})
    return rec


def _append_cost(path, rows: int, appends: int = 3) -> float:
    table = ResultTable(path)
    for i in range(rows):   # the table as a campaign leaves it (without writing it each time)
        table.rows.append(_record(i))
        table.done.add(f"{i:016x}")
    table.write()
    t0 = time.perf_counter()
    for i in range(rows, rows + appends):
        table.append(_record(i))
    return (time.perf_counter() - t0) / appends


def test_recording_a_run_costs_about_the_same_at_4000_rows_as_at_200(tmp_path):
    small = min(_append_cost(tmp_path / f"small{k}.parquet", 200) for k in range(2))
    large = _append_cost(tmp_path / "large.parquet", 4000)
    assert large <= max(4.0 * small, FLOOR_S), f"append at 4000 rows {large * 1e3:.1f} ms, at 200 rows {small * 1e3:.1f} ms"
