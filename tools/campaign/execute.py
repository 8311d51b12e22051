"""Fly one campaign row and return its summary: the function the Dask workers run.

Three ways, one answer (the lockstep run is bit-exact, so each gives the ``hil run`` truth log):

* ``inprocess`` (default): :class:`tools.inprocess.InProcessRun` (every frame through both
  codecs, no bus, the plant node's faults applied by the same :mod:`plant_sim.faults`), then
  the app's figures of merit and the criteria exactly as ``hil run`` computes them (on the
  columns of the truth log, kept as numbers by :class:`plant_sim.truth_log.TruthLog` where the
  app's model IO stores them, each as :func:`tools.summary.load_timeseries` reads it from the
  text, else the text parsed; ``timeseries.csv``'s text rendered once for its SHA-256),
  ``apps.get(app).metrics``,
  :func:`tools.summary.scenario_criteria`, and the automatic ``wire_clean`` of every lockstep run,
  :func:`tools.summary.wire_criterion`), with the run's ``digest_fsw`` and ``digest_plant``
  (:mod:`interfaces.can.digest`: the same as ``hil run``'s for the same run, bit for bit).
* ``bus`` (``hil campaign --bus``): ``hil run`` with its two processes over localbus.

Either way the summary gets the fault reaction keys of :mod:`tools.campaign.faults` (from the
mode changes the fsw reports: its events, ``fsw_stats.json`` over two processes) and the
plant's injected-fault counts as ``injected_<what>`` scalars.

A ``--bus`` row flies in a temporary directory ``hilcampaign-RUN_ID-*``, removed when the run
returns; its ``hil run`` dies with the worker (SIGTERM: it stops its fsw and plant), and a
directory a killed worker left is removed by the next flight of that row (Dask's retry, or
``--resume``): :func:`_work_dir`.

A run's artifacts (``timeseries.csv``, ``summary.json``) are kept, under
``ARTIFACTS/<run_id>/``, only when the run did not pass (or when asked), so disk stays bounded.
"""

from __future__ import annotations

import fcntl
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCALARS = (bool, int, float, str, type(None))
#: s a --bus row waits for the ``hil run`` of an earlier flight of it to end ([C] chosen: hil run
#: stops its fsw and plant in well under a second on SIGTERM; 30 s bounds a stuck one)
STALE_WAIT_S = 30.0


def setting_text(value) -> str:
    """A --set value as text that parses back to the same number (repr of a float is exact)."""
    return repr(value) if isinstance(value, float) else str(value)


def set_args(settings: dict) -> list[str]:
    """``["--set", "k=v", ...]`` for ``hil run``."""
    out = []
    for key, value in settings.items():
        out += ["--set", f"{key}={setting_text(value)}"]
    return out


def _worker_name() -> str:
    try:
        from distributed import get_worker
        w = get_worker()
        return f"{w.name}@{w.address}"
    except (ImportError, ValueError):
        return f"local-{os.getpid()}"


def in_process_summary(sc, csv_file) -> dict:
    """Fly scenario ``sc`` in this process, writing its truth log to ``csv_file`` (a text file
    with ``getvalue``, or a :class:`plant_sim.truth_log.TruthLog`); returns the summary's figures
    of merit and counters, and ``fsw_events``: the (tick, text) events of the fsw that ran last
    (as ``fsw_stats.json`` has them)."""
    return _in_process(sc, csv_file)[0]


def _timeseries(log) -> dict | None:
    """The columns of an in-process truth log as :func:`tools.summary.load_timeseries` reads
    its ``timeseries.csv`` (None with fewer than two rows): a numeric
    :class:`~plant_sim.truth_log.TruthLog`'s own (no text made), else the text parsed."""
    from plant_sim.truth_log import TruthLog
    from tools.summary import load_timeseries

    if isinstance(log, TruthLog) and log.columns:
        return log.timeseries()
    text = log.csv_text() if isinstance(log, TruthLog) else log.getvalue()
    return load_timeseries(io.StringIO(text)) if text.count("\n") > 2 else None


def _in_process(sc, csv_file) -> tuple[dict, dict | None]:
    """:func:`in_process_summary`, and the truth log's columns it computed the metrics from."""
    from tools import apps
    from tools.inprocess import InProcessRun

    run = InProcessRun(sc, csv_file)
    failure = None
    try:
        run.run()
    except Exception as exc:  # a run that raises is a failed row, not a failed campaign
        failure = f"{type(exc).__name__}: {exc}"
    summary = {"scenario": sc.name, "completed": failure is None, "failure": failure}
    ts = _timeseries(csv_file)
    if ts is not None and len(ts["t_s"]) > 1:
        # the app's record as fsw_stats.json carries it over two processes (through JSON, so the
        # metrics read the same types): events, gains, command log of the fsw that ran last
        fsw_stats = {"app": json.loads(json.dumps(run.app.stats()))}
        summary.update(apps.get(sc.app).metrics(ts, sc.all_settings(), fsw_stats))
    rx_p, rx_f = run.plant_codec.counters(), run.fsw_codec.counters()
    summary.update({"ticks": run.ticks, "frames_lost": rx_p.lost + rx_f.lost,
                    "integrity_errors": rx_p.integrity_errors + rx_f.integrity_errors,
                    "duplicates": rx_p.duplicates + rx_f.duplicates,
                    "out_of_order": rx_p.out_of_order + rx_f.out_of_order,
                    "tick_gaps": 0,  # the fsw is handed every tick in order: none can be missed
                    "deadline_misses": run.app.executive.deadline_misses,
                    "digest_fsw": run.digest_fsw.hexdigest, "digest_plant": run.digest_plant.hexdigest,
                    "faults_injected": dict(run.faults.injected),
                    "fsw_events": [(int(k), str(text)) for k, text in run.app.events]})
    return summary, ts


def _hil_run(scenario: str, settings: dict, out: Path, can: str | None, lock_fd: int) -> dict:
    """``hil run`` into ``out``: it dies with this process (``HIL_PARENT_PID``,
    :func:`interfaces.lifecycle.sigterm_when_parent_dies`) and holds ``lock_fd`` (the lock of
    ``out``, :func:`_work_dir`) while it runs."""
    from interfaces.lifecycle import parent_env

    cmd = [sys.executable, "-m", "tools.cli", "run", scenario, *set_args(settings), "--out", str(out),
           "--mavlink", "none", "--no-plots", *(["--can", can] if can else [])]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + (os.pathsep + os.environ["PYTHONPATH"]
                                                 if os.environ.get("PYTHONPATH") else ""), **parent_env())
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                          pass_fds=(lock_fd,))
    try:
        return json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        tail = (proc.stderr or "").strip().splitlines()[-1:] or [f"exit status {proc.returncode}"]
        return {"scenario": scenario, "completed": False, "failure": f"hil run: {tail[0]}"}


def fly(row: dict, mode: str, run_criteria: dict, artifacts: str | None, keep_all: bool = False,
        scenario_criteria: bool = True) -> dict:
    """Fly one row (``run_id``, ``scenario``, ``settings``) and return its result: ``summary``
    (the scalar summary keys), ``criteria`` (key -> ok; a criterion not judged on this kind of
    run, e.g. ``max_deadline_miss_fraction`` in process, holds and is named in ``not_judged``),
    ``not_judged`` (those keys), ``passed``, ``wall_s``, ``worker``,
    ``how`` (inprocess | bus), ``timeseries_sha256`` (of ``timeseries.csv``), ``build`` and
    ``scenario_sha256`` (what flew it: :mod:`tools.campaign.provenance`)."""
    from plant_sim.truth_log import TruthLog
    from tools import scenario as scenarios
    from tools.campaign import provenance
    from tools.campaign.faults import fsw_events

    t0 = time.perf_counter()
    settings = row["settings"]
    sc = scenarios.load(row["scenario"], {k: setting_text(v) for k, v in settings.items()})
    how = "bus" if mode == "bus" else "inprocess"
    ts = None
    if how == "inprocess":
        truth = TruthLog()
        summary, ts = _in_process(sc, truth)
        csv_bytes = truth.csv_text().encode()  # the same bytes as hil run's timeseries.csv
        events = summary.pop("fsw_events")
    else:
        workdir, lock_fd = _work_dir(row["run_id"])
        try:
            summary = _hil_run(row["scenario"], settings, workdir, None, lock_fd)
            csv_path = workdir / "timeseries.csv"
            csv_bytes = csv_path.read_bytes() if csv_path.exists() else b""
            events = fsw_events(workdir)
        finally:
            shutil.rmtree(workdir, ignore_errors=True)
            os.close(lock_fd)
    summary.update(fault_keys(sc, summary, csv_bytes, events, ts))
    criteria, passed = judge(sc, summary, run_criteria, scenario_criteria)
    scalars = {k: v for k, v in summary.items() if isinstance(v, SCALARS)}
    result = {"run_id": row["run_id"], "summary": scalars, "criteria": {k: c["ok"] for k, c in criteria.items()},
              "not_judged": [k for k, c in criteria.items() if c.get("judged") is False], "passed": passed, "how": how, "worker": _worker_name(),
              "timeseries_sha256": hashlib.sha256(csv_bytes).hexdigest() if csv_bytes else None}
    result.update(build=provenance.build(), scenario_sha256=provenance.scenario_sha256(row["scenario"]))
    result["wall_s"] = round(time.perf_counter() - t0, 4)
    if artifacts is not None and (keep_all or not passed):
        dest = Path(artifacts) / row["run_id"]
        dest.mkdir(parents=True, exist_ok=True)
        (dest / "timeseries.csv").write_bytes(csv_bytes)
        (dest / "summary.json").write_text(json.dumps({**summary, "criteria": criteria, "row": row}, indent=1,
                                                      default=str))
    return result


def _work_dir(run_id: str, wait_s: float = STALE_WAIT_S) -> tuple[Path, int]:
    """A new temporary directory ``hilcampaign-RUN_ID-*`` for a ``--bus`` row, and the fd of its
    lock (``flock`` on the directory, held by this worker and its ``hil run``). The row's
    directories left by an earlier flight (a killed worker, a killed campaign: nobody removed
    them) are removed first, once their lock is free (their ``hil run`` dies with its worker; at
    most ``wait_s`` s is waited for it, a directory still locked then is left alone)."""
    for old in Path(tempfile.gettempdir()).glob(f"hilcampaign-{run_id}-*"):
        try:
            fd = os.open(old, os.O_RDONLY)
        except OSError:
            continue
        try:
            deadline = time.monotonic() + wait_s
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    if time.monotonic() > deadline:
                        break   # still held: a live flight of this row (another campaign), left alone
                    time.sleep(0.05)
                    continue
                shutil.rmtree(old, ignore_errors=True)
                break
        finally:
            os.close(fd)
    path = Path(tempfile.mkdtemp(prefix=f"hilcampaign-{run_id}-"))
    fd = os.open(path, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return path, fd


def judge(sc, summary: dict, run_criteria: dict, scenario_criteria: bool = True) -> tuple[dict, bool]:
    """(criteria: key -> {required, actual, ok}, passed) of one flown run of scenario ``sc``: the
    scenario's ``[criteria]`` (unless ``scenario_criteria`` is false), then ``run_criteria``,
    then the automatic ``wire_clean`` that ``hil run`` adds to every lockstep run
    (tools/run_cmd.py), and, for a run with a fault whose run criteria require a reaction to it
    (a key of :data:`tools.campaign.faults.KEYS`), ``fault_injected``: the plant injected
    something (a fault that never happened verifies no reaction); passed when the run completed
    and every one holds."""
    from tools.campaign.faults import KEYS as FAULT_KEYS, nothing_injected, window
    from tools.summary import scenario_criteria as judged, wire_criterion

    criteria = judged(summary, {**(sc.criteria if scenario_criteria else {}), **run_criteria})
    criteria["wire_clean"] = wire_criterion({"settings": sc.all_settings(), **summary})
    if window(sc.plant) is not None and any(k in FAULT_KEYS for k in run_criteria):
        injected = not nothing_injected(summary)
        criteria["fault_injected"] = {"required": True, "actual": injected, "ok": injected}
    return criteria, bool(summary.get("completed")) and all(c["ok"] for c in criteria.values())


def fault_keys(sc, summary: dict, csv_bytes: bytes, events, ts: dict | None = None) -> dict:
    """``injected_<what>`` counts and the fault reaction keys of one flown run (``events``: the
    (tick, text) events of the fsw that ran last, None when unknown; ``ts``: the columns of
    ``csv_bytes`` when the caller has them, else ``csv_bytes`` is parsed)."""
    from plant_sim.main import BASE_PERIOD_S
    from tools import apps
    from tools.campaign.faults import detected_by, reaction
    from tools.summary import load_timeseries

    injected = summary.get("faults_injected")
    out = {f"injected_{k}": int(v) for k, v in injected.items()} if isinstance(injected, dict) else {}
    if ts is None and csv_bytes.count(b"\n") > 2:
        ts = load_timeseries(io.BytesIO(csv_bytes))
    if ts is not None:
        keys = reaction(ts, sc.plant, sc.app, apps.get(sc.app).fsw.MODES, events, summary.get("ticks"), BASE_PERIOD_S)
        if keys:
            keys["fault_detected_by"] = detected_by(keys, sc.plant, events, BASE_PERIOD_S)
        out.update(keys)
    return out


def null_task(row: dict, *_args, **_kwargs) -> dict:
    """A run that flies nothing: the engine's own cost per row (bench/bench_campaign.py)."""
    return {"run_id": row["run_id"], "summary": {}, "criteria": {}, "passed": True, "how": "null",
            "worker": _worker_name(), "timeseries_sha256": None, "wall_s": 0.0}
