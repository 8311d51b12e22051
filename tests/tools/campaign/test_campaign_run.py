"""A small campaign over a LocalCluster: every row once after a killed worker or a killed
campaign (--resume), rows re-flown by `hil run` to the same bytes, --bus on an existing
scheduler equal to in process, the report written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from tools.campaign import engine, results

ROOT = Path(__file__).resolve().parents[3]
RUNS = 8
CAMPAIGN = f"""
[campaign]
scenario = "rv_roll_const_q"
description = "test campaign"
runs = {RUNS}
seed = 11
set = {{ "run.duration_s" = 2.0 }}
collect = ["roll_rate_max_rad_s", "total_impulse_lbf_s", "wrong_way_firings"]
criteria = ["fraction(pass) >= 0.5", "p99(roll_rate_max_rad_s) <= 40.0"]
[run_criteria]
roll_rate_max_rad_s = [0.0, 26.0]
[dispersions]
"vehicle.y0_ft" = {{ dist = "uniform", lo = 0.002, hi = 0.008 }}
"fault.drop_every" = {{ dist = "list", values = [0, 0, 0, 0, 0, 0, 0, 50] }}
[classify]
undesirable_cycle = "wrong_way"
limit_cycle = "true"
"""


def _hil(*args, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _rows(out: Path) -> list[dict]:
    try:
        return results.read(out)
    except (OSError, ValueError):
        return []


def _wait_rows(out: Path, n: int, proc: subprocess.Popen, limit_s: float = 60.0) -> None:
    t0 = time.monotonic()
    while len(_rows(out)) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < limit_s
        time.sleep(0.05)


def _workers(pid: int) -> list[psutil.Process]:
    return [p for p in psutil.Process(pid).children(recursive=True) if "spawn_main" in " ".join(p.cmdline())]


@pytest.fixture(scope="module")
def campaign_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("campaign") / "small.toml"
    path.write_text(CAMPAIGN)
    return path


@pytest.fixture(scope="module")
def expected_ids(campaign_file) -> list[str]:
    proc = _hil("campaign", str(campaign_file), "--dry-run")
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    return [line.split()[0] for line in out.splitlines()[2:]]


def _executing(dask_worker) -> list[str]:
    """The keys a Dask worker is running now (run on the worker by ``Client.run``)."""
    return [str(ts.key) for ts in dask_worker.state.executing]


@pytest.fixture(scope="module")
def killed_worker_run(campaign_file, tmp_path_factory):
    """The campaign, on a 2-worker cluster the test holds (``--scheduler``), with one worker
    process SIGKILLed just after it started a row (asked of the workers themselves every few ms,
    ``Client.run``: a 2 s run takes 0.1-0.5 s of wall, the look ~10 ms); with the victim's
    address and the key of the run it was flying."""
    import logging

    from distributed import Client, LocalCluster

    out = tmp_path_factory.mktemp("killed_worker")
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                      scheduler_kwargs={"dashboard": False}, silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client:
        proc = _hil("campaign", str(campaign_file), "--scheduler", cluster.scheduler_address, "--out", str(out))
        _wait_rows(out, 1, proc)
        pids = {n.worker_address: n.process.pid for n in cluster.workers.values()}
        t0 = time.monotonic()
        seen = client.run(_executing)
        while True:   # a row that has just started on a worker (not there at the last look, ~10 ms ago)
            now = client.run(_executing)
            started = {a: sorted(set(keys) - set(seen.get(a, []))) for a, keys in now.items()}
            started = {a: keys for a, keys in started.items() if keys}
            if started:
                break
            seen = now
            assert proc.poll() is None and time.monotonic() - t0 < 60, proc.communicate()
        address, keys = next(iter(started.items()))
        victim = pids[address]
        os.kill(victim, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=120)
    return out, proc.returncode, stdout, stderr, victim, {"address": address, "running": keys}


def test_killed_worker_loses_no_run_and_repeats_none(killed_worker_run, expected_ids):
    out, rc, stdout, stderr, victim, seen = killed_worker_run
    assert rc == 0, stderr
    rows = _rows(out)
    ids = [r["run_id"] for r in rows]
    assert sorted(ids) == sorted(expected_ids)       # every row, each once
    assert not psutil.pid_exists(victim) or psutil.Process(victim).status() == psutil.STATUS_ZOMBIE
    # the victim was running a row when it was killed; that row came in all the same, flown again
    # by another worker process (the survivor, or the one the nanny started in the victim's place)
    flying = {engine.key_run_id(k) for k in seen["running"]}
    assert flying and flying <= set(ids), seen
    assert not any(r["worker"].endswith("@" + seen["address"]) for r in rows if r["run_id"] in flying), seen


def test_failed_runs_keep_artifacts_and_passed_runs_do_not(killed_worker_run):
    out = killed_worker_run[0]
    rows = _rows(out)
    kept = {p.name for p in (out / "runs").iterdir()} if (out / "runs").exists() else set()
    assert kept == {r["run_id"] for r in rows if not r["passed"]}
    for r in rows:  # roll rate above 26 rad/s fails the run criterion [0, 26]
        assert r["passed"] == (r["roll_rate_max_rad_s"] <= 26.0)
        assert r["how"] == "inprocess"  # fault rows too: plant_sim.faults is applied in process


def test_report_written(killed_worker_run):
    out = killed_worker_run[0]
    text = (out / "report.md").read_text()
    rows = _rows(out)
    k = sum(r["passed"] for r in rows)
    assert f"{k} of {RUNS} runs passed" in text and "Clopper-Pearson" in text
    for section in ("## Population criteria", "## Classes", "## Worst runs", "## Sensitivity"):
        assert section in text
    assert "| roll_rate_max_rad_s | 1 | vehicle.y0_ft |" in text.split("## Sensitivity")[1]
    assert (out / "hist_roll_rate_max_rad_s.png").stat().st_size > 5000
    assert f"hil campaign refly {out}" in text


def test_refly_of_a_fault_row_matches_hil_run(killed_worker_run, tmp_path):
    out = killed_worker_run[0]
    row = next(r for r in _rows(out) if json.loads(r["settings_json"])["fault.drop_every"])  # flown in process
    proc = _hil("campaign", "refly", str(out), row["run_id"], "--out", str(tmp_path / "refly"))
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0, stdout + stderr
    assert f"refly {row['run_id']}: matches the row" in stdout
    assert json.loads((tmp_path / "refly" / "summary.json").read_text())["transport"].endswith("(two processes)")


def test_resume_after_killed_campaign_flies_only_the_missing_rows(tmp_path):
    # a longer campaign than the module's (8 runs of 2 s finish, in process on a quiet machine,
    # before the interrupt lands): 40 runs, killed after 3 rows
    n_runs = 40
    others = {p.pid for p in psutil.Process(os.getpid()).children(recursive=True)}  # e.g. multiprocessing's
    campaign_file = tmp_path / "long.toml"
    campaign_file.write_text(CAMPAIGN.replace(f"runs = {RUNS}", f"runs = {n_runs}"))
    out = tmp_path / "out"
    listed = _hil("campaign", str(campaign_file), "--dry-run")
    text, err = listed.communicate(timeout=60)
    assert listed.returncode == 0, err
    expected_ids = [line.split()[0] for line in text.splitlines()[2:]]
    assert len(expected_ids) == n_runs
    proc = _hil("campaign", str(campaign_file), "--workers", "2", "--out", str(out))
    _wait_rows(out, 3, proc)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    first = {r["run_id"]: r for r in _rows(out)}
    assert 3 <= len(first) < n_runs
    tmp_path = out
    again = _hil("campaign", str(campaign_file), "--workers", "2", "--out", str(tmp_path))
    _, err = again.communicate(timeout=60)
    assert again.returncode == 2 and "--resume" in err   # an existing table is never overwritten
    resumed = _hil("campaign", str(campaign_file), "--workers", "2", "--out", str(tmp_path), "--resume")
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode in (0, 1), stderr   # 1: a population criterion of the 40 failed
    assert f"{n_runs - len(first)} runs flown" in stdout and f"{len(first)} already done" in stdout
    rows = _rows(tmp_path)
    assert sorted(r["run_id"] for r in rows) == sorted(expected_ids)
    for r in rows:  # the rows of the first invocation are untouched
        if r["run_id"] in first:
            assert r == first[r["run_id"]]
    assert not any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE
                   for p in psutil.Process(os.getpid()).children(recursive=True) if p.pid not in others)


def test_bus_rows_on_an_existing_scheduler_equal_in_process_rows(campaign_file, killed_worker_run, tmp_path):
    import logging

    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                      scheduler_kwargs={"dashboard": False}, silence_logs=logging.ERROR) as cluster:
        proc = _hil("campaign", str(campaign_file), "--runs", "1", "--bus", "--scheduler", cluster.scheduler_address,
                    "--out", str(tmp_path))
        _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert "on 1 workers" in stderr
    in_process = {r["run_id"]: r for r in _rows(killed_worker_run[0])}
    bus = _rows(tmp_path)
    assert len(bus) == 1 and bus[0]["how"] == "bus"   # hil run, two processes over localbus
    twin = in_process[bus[0]["run_id"]]                # same run id, same truth log bytes, same figures
    assert bus[0]["timeseries_sha256"] == twin["timeseries_sha256"]
    assert bus[0]["total_impulse_lbf_s"] == twin["total_impulse_lbf_s"]


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["sigkill", "sigterm"])
def test_a_client_killed_loses_no_finished_row_and_leaves_no_worker(tmp_path, sig):
    # SIGKILL of `hil campaign` itself (no handler runs; results.parquet never written) and
    # SIGTERM (what a batch system or `kill` sends): every finished row is kept (SIGKILL: in the
    # journal alone), its workers end with it, the lock on DIR goes with the process, and --resume
    # flies only what is missing (here the first rows, by --runs)
    campaign_file = tmp_path / "long.toml"
    campaign_file.write_text(CAMPAIGN.replace(f"runs = {RUNS}", "runs = 200").replace("= 2.0 }", "= 0.3 }"))
    out = tmp_path / "out"
    proc = _hil("campaign", str(campaign_file), "--workers", "2", "--out", str(out))
    _wait_rows(out, 3, proc)
    workers = _workers(proc.pid)
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    assert proc.returncode != 0                         # stopped, not finished: 200 rows not flown
    first = {r["run_id"]: r for r in _rows(out)}
    assert 3 <= len(first) < 200
    if sig == signal.SIGKILL:
        assert not (out / "results.parquet").exists()   # the journal's rows only
    _, alive = psutil.wait_procs(workers, timeout=30)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE], alive
    n = len(first) + 2
    listed = _hil("campaign", str(campaign_file), "--dry-run", "--runs", str(n))
    text, _ = listed.communicate(timeout=60)
    wanted = {line.split()[0] for line in text.splitlines()[2:]}
    resumed = _hil("campaign", str(campaign_file), "--workers", "1", "--out", str(out), "--resume", "--runs", str(n))
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode in (0, 1), stderr         # the lock died with the killed client
    missing = wanted - set(first)
    assert f"{len(missing)} runs flown" in stdout and f"{n - len(missing)} already done" in stdout, stdout
    rows = {r["run_id"]: r for r in _rows(out)}
    assert set(rows) == set(first) | wanted and (out / "results.parquet").exists()
    assert all(rows[k] == first[k] for k in first)      # the kept rows, untouched
