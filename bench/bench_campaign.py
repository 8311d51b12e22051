"""Campaign throughput on this machine: runs/s for 1 and 2 Dask workers, and the engine's cost.

    python bench/bench_campaign.py [--runs N] [--bus] [--bare]
    python bench/bench_campaign.py --append [ROWS ...]

Each run is a 10 s seed 000 run (rv_roll_const_q, q' = 60e3 lb/ft^2), flown in process (with
``--bus``: ``hil run`` over localbus, two processes per run). For each worker count a
LocalCluster is started and warmed up (one run per worker, imports and first-run costs), then
N runs per worker are timed through :func:`tools.campaign.engine.run`, results.parquet writes
included. Scaling ratio = rate(2 workers) / (2 rate(1 worker)). The engine's overhead per run
is the wall time per row of a null task (nothing flown, the same submit / as_completed / table
append path) on 1 worker, against the mean wall time of a 10 s run.

``--bare``: the machine's own ceiling first, in the same minute: the same rows through the same
task (:func:`tools.campaign.execute.fly`) in 1 and then 2 plain processes (no Dask, no
scheduler, no table), started together after a warm-up row each; its ratio is what any engine could reach here, so the engine's own share of a
shortfall is (engine ratio) / (bare ratio).

``--append``: the cost of recording one finished run in a table of 1e3, 5e3 and 2e4 rows (rows
of the roll-out dispersion's shape, ``tests/tools/campaign/test_review11d_table_append_cost.py``):
the journal append of :class:`tools.campaign.results.ResultTable` (mean of 200), and a rewrite of
``results.parquet`` with every row (what each append cost before the journal; now the cost of
one compaction, at most every 60 s and at most 5 % of the time).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tools.campaign import engine, execute, runlist, spec  # noqa: E402

CAMPAIGN = """
[campaign]
scenario = "rv_roll_const_q"
runs = {runs}
seed = {seed}
set = {{ "run.duration_s" = 10.0 }}
collect = ["roll_rate_max_rad_s"]
[dispersions]
"vehicle.y0_ft" = {{ dist = "uniform", lo = 0.002, hi = 0.006 }}
"""


def _campaign(tmp: Path, runs: int, seed: int):
    path = tmp / f"bench_{seed}.toml"
    path.write_text(CAMPAIGN.format(runs=runs, seed=seed))
    c = spec.load(path)
    return c, runlist.build(c)


def _timed(client, c, rows, out: Path, mode: str, task=execute.fly) -> tuple[float, list[float]]:
    outcome = engine.run(c, rows, out, mode=mode, task=task, progress=None, client=client)
    from tools.campaign.results import read
    return outcome.wall_s, [r["wall_s"] for r in read(out)]


def _bare_worker(tasks: list, runs_dir: str, barrier, results) -> None:
    from tools.campaign import execute

    execute.fly(tasks[0], "inprocess", {}, runs_dir, False, True)  # warm-up: imports, first-run costs
    barrier.wait()
    for task in tasks[1:]:
        execute.fly(task, "inprocess", {}, runs_dir, False, True)
    results.put(time.perf_counter())


def _bare_rate(tmp: Path, processes: int, runs: int) -> float:
    """Runs per second of ``processes`` plain processes flying ``runs`` rows each at once, each
    row through the campaign's own task (:func:`tools.campaign.execute.fly`: truth log, summary,
    criteria), without Dask or the results table."""
    import multiprocessing

    c, rows = _campaign(tmp, processes * (runs + 1), seed=400 + processes)
    ctx = multiprocessing.get_context("spawn")
    barrier, results = ctx.Barrier(processes + 1), ctx.Queue()
    tasks = [r.as_task() for r in rows]
    procs = [ctx.Process(target=_bare_worker, args=(tasks[i::processes], str(tmp / f"bare{processes}"), barrier,
                                                    results)) for i in range(processes)]
    for p in procs:
        p.start()
    barrier.wait()
    t0 = time.perf_counter()
    ends = [results.get() for _ in procs]
    for p in procs:
        p.join()
    return processes * runs / (max(ends) - t0)


def _append_costs(sizes: list[int]) -> None:
    from tests.tools.campaign.test_review11d_table_append_cost import _record
    from tools.campaign.results import ResultTable

    with tempfile.TemporaryDirectory() as tmp_text:
        warm = ResultTable(Path(tmp_text) / "warm.parquet")  # pyarrow's first write costs ~1 s more
        warm.rows.append(_record(0))
        warm.write()
        for n in sizes:
            table = ResultTable(Path(tmp_text) / f"t{n}" / "results.parquet")
            table.path.parent.mkdir()
            table.rows += [_record(i) for i in range(n)]
            table.done.update(r["run_id"] for r in table.rows)
            t0 = time.perf_counter()
            table.write()
            rewrite = time.perf_counter() - t0
            t0 = time.perf_counter()
            for i in range(n, n + 200):
                table.append(_record(i))
            append = (time.perf_counter() - t0) / 200
            table.close()
            print(f"{n:>6} rows: journal append {append * 1e6:.0f} us a row; rewrite of results.parquet "
                  f"{rewrite * 1e3:.1f} ms (each append before the journal)", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=20,
                    help="timed runs per worker (default 20: with 4 the 2-worker window is ~2 s and the\n                    start-up of the as_completed loop alone moved the ratio 0.66-0.93 on the quiet machine)")
    ap.add_argument("--nulls", type=int, default=200, help="null tasks for the engine overhead (default 200)")
    ap.add_argument("--bus", action="store_true", help="runs as hil run over localbus instead of in process")
    ap.add_argument("--bare", action="store_true",
                    help="first measure 1 and 2 plain processes (no Dask) flying the same runs: the machine's ceiling")
    ap.add_argument("--append", type=int, nargs="*", default=None, metavar="ROWS",
                    help="only measure the cost of recording a run at these table sizes (default 1000 5000 20000)")
    args = ap.parse_args()
    if args.append is not None:
        _append_costs(args.append or [1000, 5000, 20000])
        return 0
    mode = "bus" if args.bus else "inprocess"
    if args.bare:
        with tempfile.TemporaryDirectory() as tmp_text:
            bare = {n: _bare_rate(Path(tmp_text), n, args.runs) for n in (1, 2)}
        print(f"bare processes, in process: 1: {bare[1]:.3f} runs/s, 2: {bare[2]:.3f} runs/s; "
              f"scaling {bare[2] / (2 * bare[1]):.3f} of linear (the machine's ceiling)", flush=True)
    rates = {}
    run_walls = []
    with tempfile.TemporaryDirectory() as tmp_text:
        tmp = Path(tmp_text)
        for workers in (1, 2):
            client, cluster = engine.open_client(workers, None)
            try:
                c, rows = _campaign(tmp, workers, seed=100 + workers)
                _timed(client, c, rows, tmp / f"warm{workers}", mode)
                c, rows = _campaign(tmp, args.runs * workers, seed=200 + workers)
                wall, walls = _timed(client, c, rows, tmp / f"timed{workers}", mode)
                rates[workers] = len(rows) / wall
                run_walls += walls
                print(f"{workers} worker(s), {mode}: {len(rows)} runs of 10 s in {wall:.2f} s = "
                      f"{rates[workers]:.3f} runs/s ({rates[workers] * 10:.1f} s simulated per s)", flush=True)
                if workers == 1:
                    c, rows = _campaign(tmp, args.nulls, seed=300)
                    null_wall, _ = _timed(client, c, rows, tmp / "null", mode, task=execute.null_task)
                    per_null = null_wall / len(rows)
            finally:
                client.close()
                cluster.close()
    mean_run = sum(run_walls) / len(run_walls)
    print(f"scaling 1 -> 2 workers: {rates[2] / (2 * rates[1]):.3f} of linear (aim >= 0.8)")
    print(f"engine overhead: {per_null * 1e3:.1f} ms per row (null task, results.parquet append included) "
          f"= {100 * per_null / mean_run:.2f} % of a 10 s run's {mean_run:.3f} s (aim < 5 %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
