"""Running a campaign's rows on Dask distributed, one future per row.

Without a scheduler address a :class:`distributed.LocalCluster` is started on 127.0.0.1
(worker processes, one thread each, one worker per core unless told; no dashboard); with one,
the rows go to that cluster (its workers need this project installed, and a shared filesystem
for the failed runs' artifacts, handed to the workers as an absolute path). Results come back
with ``as_completed`` and each is recorded at once (the journal of
:class:`tools.campaign.results.ResultTable`; ``results.parquet`` at the end and at bounded
intervals). A worker process
that dies takes its task with it; the scheduler gives the task to another worker (Dask's
``allowed-failures``, 3 by default), and a row that still has no result is not written, so
``--resume`` flies it again. Rows already in the table are not submitted.

Each row's task key is ``run-<run_id>-<token>``, the token new for every invocation
(:func:`task_key`): Dask's scheduler takes a task by its key, so two campaigns on one cluster
flying the same row (a shared ``--scheduler``) must not share a key, or the second is handed
the first's task (its mode, run criteria and artifact directory).
"""

from __future__ import annotations

import logging
import os
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from tools.campaign import execute, expr, provenance
from tools.campaign.results import ResultTable
from tools.campaign.runlist import Row
from tools.campaign.spec import Campaign
from tools.errors import UsageError

#: s to reach a --scheduler before giving up ([C] chosen: a scheduler on a LAN answers in
#: milliseconds; Dask's own default is 30 s)
CONNECT_TIMEOUT_S = 10.0


@dataclass
class Outcome:
    """What one campaign invocation did."""

    submitted: int = 0
    finished: int = 0
    skipped: int = 0
    lost: list[str] = field(default_factory=list)   # run ids with no result (engine errors)
    wall_s: float = 0.0
    workers: int = 0

    @property
    def runs_per_s(self) -> float:
        return self.finished / self.wall_s if self.wall_s > 0 else 0.0


def task_key(run_id: str, token: str) -> str:
    """The Dask key of row ``run_id`` in the invocation of ``token`` (module docstring)."""
    return f"run-{run_id}-{token}"


def key_run_id(key: str) -> str:
    """The run id in a key of :func:`task_key`."""
    return str(key).split("-")[1]


def classify(c: Campaign, summary: dict, errors: list[str] | None = None) -> str:
    """The name of the first ``[classify]`` rule that holds for ``summary`` ('' when none); a
    rule that cannot be evaluated for this run (a key it lacks or has no value for, a division by
    zero, an overflow) does not hold for it, and a rule whose arithmetic failed is named in
    ``errors`` (when given: the row's ``class_errors``)."""
    for name, _, tree in c.classify:
        try:
            if expr.evaluate(tree, summary):
                return name
        except (KeyError, TypeError):
            continue  # a key the run lacks, values of other types: not this class
        except (ArithmeticError, ValueError) as exc:
            if errors is not None:
                errors.append(f"{name}: {type(exc).__name__}")
    return ""


def record(c: Campaign, row: Row, result: dict, varied: list[str]) -> dict:
    """The table row of a finished run."""
    summary = result["summary"]
    errors: list[str] = []
    rec = {"run_id": row.run_id, "index": row.index, "scenario": row.scenario, "sweep": row.sweep,
           "settings_json": row.settings_json, "seed": row.seed, "passed": result["passed"],
           "class": classify(c, summary, errors), "wall_s": result["wall_s"], "worker": result["worker"],
           "how": result["how"], "timeseries_sha256": result["timeseries_sha256"],
           "digest_fsw": summary.get("digest_fsw"), "digest_plant": summary.get("digest_plant"),
           "failure": summary.get("failure"),
           "failed_criteria": ",".join(k for k, ok in result["criteria"].items() if not ok),
           "not_judged_criteria": ",".join(result.get("not_judged") or []),
           "build": result.get("build"), "scenario_sha256": result.get("scenario_sha256"),
           "judged_by": provenance.text(provenance.basis(c, row.sweep))}
    if errors:  # rules that could not be evaluated for this run (1/0, overflow), said in the row
        rec["class_errors"] = "; ".join(errors)
    for key in varied:
        rec[f"set.{key}"] = row.point.get(key, row.settings.get(key))
    for key in c.collect:
        rec[key] = summary.get(key)
    if "fault_detected_by" in summary:  # for the report's fault table, collected or not
        rec["fault_detected_by"] = summary["fault_detected_by"]
    return rec


def varied_keys(c: Campaign) -> list[str]:
    """Settings and plain axes that change between rows (for ``set.<key>`` columns)."""
    out = [k for s in c.sweeps for k in (*s.axes, *s.derive)] + [d.key for d in c.dispersions]
    return list(dict.fromkeys(out))


def cores() -> int:
    """The cores this process may run on (a LocalCluster's default worker count)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def open_client(workers: int | None, scheduler: str | None):
    """(client, cluster or None): a LocalCluster of ``workers`` processes, or the cluster at
    ``scheduler`` (a UsageError, one line, when it cannot be reached in :data:`CONNECT_TIMEOUT_S`)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S:g}s"), None
        except (OSError, ValueError, TimeoutError) as exc:
            why = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            raise UsageError(f"--scheduler {scheduler}: no Dask scheduler reached ({why})") from None
    cluster = LocalCluster(n_workers=workers or cores(), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address="127.0.0.1:0",  # its HTTP server on loopback only
                           scheduler_kwargs={"dashboard": False}, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run(c: Campaign, rows: list[Row], out: Path, workers: int | None = None, scheduler: str | None = None,
        mode: str = "inprocess", task=execute.fly, progress=sys.stderr, client=None,
        keep: frozenset | set = frozenset(), keep_all: bool = False) -> Outcome:
    """Fly every row of ``rows`` that ``out``'s table does not have yet; the artifacts of the
    runs that fail, of those whose run id is in ``keep``, or of all (``keep_all``) go to
    ``out/runs/RUN_ID/``."""
    from distributed import as_completed

    out.mkdir(parents=True, exist_ok=True)
    table = ResultTable(out / "results.parquet")
    todo = [r for r in rows if r.run_id not in table.done]
    outcome = Outcome(skipped=len(rows) - len(todo))
    if not todo:
        table.close()  # a journal a killed campaign left goes into results.parquet
        return outcome
    varied = varied_keys(c)
    own = client is None
    cluster = None
    if own:
        client, cluster = open_client(workers, scheduler)
    t0 = time.perf_counter()
    artifacts = str((out / "runs").resolve())  # a worker's cwd is its own
    try:
        outcome.workers = len(client.scheduler_info()["workers"])
        by_key = {}
        futures = []
        sweeps = {s.name: s.run_criteria for s in c.sweeps}
        token = uuid.uuid4().hex[:12]
        for r in todo:
            fut = client.submit(task, r.as_task(), mode, {**c.run_criteria, **sweeps.get(r.sweep, {})},
                                artifacts, keep_all or r.run_id in keep,
                                c.scenario_criteria,
                                key=task_key(r.run_id, token), pure=False)
            by_key[fut.key] = r
            futures.append(fut)
        outcome.submitted = len(futures)
        _say(progress, f"hil campaign {c.name}: {len(todo)} runs on {outcome.workers} workers"
                       + (f" ({outcome.skipped} already in the table)" if outcome.skipped else ""))
        for fut in as_completed(futures):
            row = by_key[fut.key]
            try:
                result = fut.result()
            except Exception as exc:  # the engine gave up on this row: not written, --resume retries it
                outcome.lost.append(row.run_id)
                _say(progress, f"  run {row.run_id} lost: {type(exc).__name__}: {exc}")
                continue
            rec = record(c, row, result, varied)
            table.append(rec)
            outcome.finished += 1
            wall = time.perf_counter() - t0
            rate = outcome.finished / wall
            left = len(todo) - outcome.finished - len(outcome.lost)
            _say(progress, f"  [{outcome.finished + len(outcome.lost)}/{len(todo)}] {row.run_id} "
                           f"{'pass' if rec['passed'] else 'FAIL'} {rec['class']} {rec['wall_s']:.2f} s; "
                           f"{rate:.2f} runs/s, {left / rate if rate else 0:.0f} s left")
            fut.release()
    finally:
        outcome.wall_s = time.perf_counter() - t0
        table.close()
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return outcome


def _say(stream, text: str) -> None:
    if stream is not None:
        print(text, file=stream, flush=True)
