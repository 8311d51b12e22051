"""Flight image before and after it carried tables: fsw start-up time and peak RSS, one run.

``python bench/bench_flight_image.py [--before REV]`` (default REV: 52152e9, the last commit
whose fsw designed its controllers at start-up with numpy/scipy). For each app and each tree
(REV checked out into a temporary git worktree, and this one) it prints:

* fsw start-up: from ``Popen`` of ``python -m fsw.main`` to the first frame it sends (its
  FSW_ACK announce), received here on a localbus; median of ``--repeat`` starts;
* peak RSS of the fsw and of the plant process over a short lockstep run
  (``hil run SCENARIO --duration 0.5``, their ``*_stats.json``). The before tree's stats used
  ``ru_maxrss``, which on Linux keeps the maximum across ``execve`` and so reports the parent
  ``hil`` process's size at the fork (~90 MiB) for both processes; compare the VmHWM at the
  first ACK, measured here the same way for both trees;
* whether numpy/scipy/matplotlib/control are loaded in the running fsw (``/proc/PID/maps``).

Prints figures, asserts nothing. Both trees run on the same machine in the same minute.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import can

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = {"rv_roll": "rv_roll_const_q", "rollout": "rollout_normal"}
HEAVY = ("numpy", "scipy", "matplotlib", "control")


def _heavy_loaded(pid: int) -> list[str]:
    try:
        maps = Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return []
    return [h for h in HEAVY if f"/site-packages/{h}/" in maps]


def startup(tree: Path, app: str, repeat: int) -> tuple[float, list[str], int]:
    """Median seconds from Popen to the first frame; heavy modules mapped; VmHWM (KiB) at that time."""
    times, heavy, hwm = [], [], 0
    env = dict(os.environ, PYTHONPATH=str(tree))
    for i in range(repeat):
        channel = f"bench-img-{os.getpid()}-{i}"
        bus = can.Bus(interface="localbus", channel=channel)
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "fsw.main", "--app", app, "--can", f"localbus:{channel}",
                                 "--mavlink", "none", "--tick-timeout", "5"], cwd=tree, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            msg = bus.recv(timeout=30)
            dt = time.perf_counter() - t0
            if msg is not None:
                times.append(dt)
                heavy = _heavy_loaded(proc.pid)
                status = Path(f"/proc/{proc.pid}/status").read_text()
                hwm = max(hwm, int(next(line.split()[1] for line in status.splitlines()
                                        if line.startswith("VmHWM"))))
        finally:
            proc.kill()
            proc.wait()
            bus.shutdown()
    return (statistics.median(times) if times else float("nan")), heavy, hwm


def run_rss(tree: Path, app: str) -> tuple[int | None, int | None]:
    """Peak RSS (KiB) of fsw and plant over a 0.5 s lockstep run of the app's scenario."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        env = dict(os.environ, PYTHONPATH=str(tree))
        subprocess.run([sys.executable, "-m", "tools.cli", "run", SCENARIO[app], "--duration", "0.5",
                        "--no-plots", "--mavlink", "none", "--out", str(out)],
                       cwd=tree, env=env, capture_output=True, timeout=300)
        try:
            fsw = json.loads((out / "fsw_stats.json").read_text()).get("peak_rss_kib")
            plant = json.loads((out / "plant_stats.json").read_text()).get("peak_rss_kib")
        except OSError:
            return None, None
        return fsw, plant


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default="52152e9", help="git revision of the 'before' tree")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        before = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(before), args.before],
                       check=True)
        try:
            print(f"{'app':8} {'tree':22} {'fsw start-up s':>15} {'fsw RSS at ACK MiB':>19} "
                  f"{'fsw peak MiB':>13} {'plant peak MiB':>15}  heavy modules in the fsw")
            for app in SCENARIO:
                for label, tree in ((f"before ({args.before})", before), ("after (this tree)", ROOT)):
                    t, heavy, hwm = startup(tree, app, args.repeat)
                    fsw, plant = run_rss(tree, app)
                    mib = lambda k: f"{k / 1024:.1f}" if k else "-"  # noqa: E731
                    print(f"{app:8} {label:22} {t:15.3f} {mib(hwm):>19} {mib(fsw):>13} {mib(plant):>15}  "
                          f"{' '.join(heavy) or 'none'}")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)], check=False)


if __name__ == "__main__":
    main()
