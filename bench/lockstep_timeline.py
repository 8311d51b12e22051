"""Where a two-process lockstep tick goes: a critical-path timeline of both sides, from a real run.

``python bench/lockstep_timeline.py [--before REV] [--seconds S] [--rounds N] [--pin]``

Runs ``hil run rv_roll_const_q`` over localbus (two processes, as ``bench/bench_bench.py``) with
the tracer of ``bench/lockstep_trace/`` loaded into both sides (it wraps the bus and node methods
from outside; the tree under test is not changed), for this tree and (``--before REV``) the tree
of REV exported with ``git archive``, alternating, and prints per run and tree:

* the tick's critical path, median and mean (us): the plant from the start of tick k to its
  TICK(k) sent; TICK sent to the fsw's receipt of it (transport and wake-up); the fsw from the
  TICK to its FSW_ACK sent (decode, law, encode, sends); ACK sent to the plant's receipt; the
  plant from the ACK to the start of tick k+1 (integration, truth row, logs);
* per side the work per tick (loop time outside the lockstep wait, us) and the process's CPU time
  over the run (s: user + system, start-up included; a polling wait is CPU too);
* (``--pin``: the fsw pinned to one CPU and the plant to another for the run, so that the figures
  are those of the two-CPU placement; without it the kernel places them, and on a busy machine it
  mostly puts both on one CPU: then the tick is both sides' work in series plus two switches);
* the share of ticks both sides ran on one CPU (``sched_getcpu`` at the plant's tick start and
  the fsw's run) with the median tick of each kind, the kernel waits (``select`` after the poll
  window ran out) and the garbage collections inside the loop.

Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import bisect
import json
import os
import pickle
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TRACER = Path(__file__).resolve().parent / "lockstep_trace"
sys.path.insert(0, str(TRACER))
sys.path.insert(0, str(ROOT))

from bench_bench import trees_to_measure  # noqa: E402
from sitecustomize import (BEGIN, FINISH, GC, LS_GOT, LS_WAIT, RECV, RUN, SENT, WAIT)  # noqa: E402

SEGMENTS = ("plant: tick start -> TICK sent", "TICK sent -> fsw has it", "fsw: TICK -> ACK sent",
            "ACK sent -> plant has it", "plant: ACK -> next tick start", "tick")


def _ids() -> tuple[int, int]:
    import cantools

    from interfaces.can.codec import dbc_path
    db = cantools.database.load_file(str(dbc_path("rv_roll")))
    return db.get_message_by_name("TICK").frame_id, db.get_message_by_name("FSW_ACK").frame_id


def _starts(events, code):
    return [(t, cpu) for t, c, cpu in events if c == code]


def _next(events, times, t, code, frame_id):
    i = bisect.bisect_left(times, t)
    while events[i][1] != code or events[i][2] != frame_id:
        i += 1
    return events[i][0]


def _last_before(events, times, t, code, frame_id):
    i = bisect.bisect_right(times, t) - 1
    while events[i][1] != code or events[i][2] != frame_id:
        i -= 1
    return events[i][0]


def analyse(directory: Path, skip: int = 50) -> dict:
    """Figures of one traced run (see the module docstring)."""
    tick_id, ack_id = _ids()
    side = {}
    for name in ("plant", "fsw"):
        with open(directory / f"{name}.pkl", "rb") as f:
            side[name] = pickle.load(f)
    P, F = side["plant"]["events"], side["fsw"]["events"]
    pt, ft = [e[0] for e in P], [e[0] for e in F]
    begins, runs = _starts(P, BEGIN), _starts(F, RUN)
    n = min(len(begins), len(runs)) - 1
    rows, same = [], []
    for k in range(skip, n):
        b0, b_cpu = begins[k]
        r0, r_cpu = runs[k]
        tick_sent = _next(P, pt, b0, SENT, tick_id)
        fsw_has = _last_before(F, ft, r0, RECV, tick_id)
        ack_sent = _next(F, ft, r0, SENT, ack_id)
        nxt = begins[k + 1][0]
        plant_has = _last_before(P, pt, nxt, RECV, ack_id)
        rows.append((tick_sent - b0, fsw_has - tick_sent, ack_sent - fsw_has, plant_has - ack_sent,
                     nxt - plant_has, nxt - b0))
        same.append(b_cpu == r_cpu)
    out = {"ticks": len(rows)}
    for i, label in enumerate(SEGMENTS):
        v = [r[i] / 1000 for r in rows]
        out[label] = (statistics.median(v), statistics.fmean(v))
    for flag, label in ((True, "one CPU"), (False, "two CPUs")):
        v = [r[5] / 1000 for r, s in zip(rows, same) if s == flag]
        out[label] = (len(v) / len(rows), statistics.median(v) if v else float("nan"))
    t0, t1 = begins[skip][0], begins[n][0]
    for name, ev in (("plant", P), ("fsw", F)):
        waited, start = 0, None
        for t, c, _ in ev:
            if c == LS_WAIT:
                start = t
            elif c == LS_GOT and start is not None:
                if t0 <= start < t1:
                    waited += t - start
                start = None
        out[f"{name} work"] = ((t1 - t0) - waited) / len(rows) / 1000
        out[f"{name} kernel waits"] = sum(1 for t, c, _ in ev if c == WAIT and t0 <= t < t1)
        gcs = [v for t, c, v in ev if GC <= c <= GC + 2 and t0 <= t < t1]
        out[f"{name} gc"] = (len(gcs), sum(gcs) / 1e6)
        out[f"{name} cpu_s"] = side[name]["cpu_s"]
    return out


def traced_run(tree: Path, seconds: float, directory: Path, pin: bool = False) -> float:
    """One traced ``hil run`` in ``tree`` (``pin``: the two sides on two CPUs); returns its
    ticks/s (figures left in ``directory``)."""
    env = dict(os.environ, PYTHONPATH=f"{tree}{os.pathsep}{TRACER}", HIL_LOCKSTEP_TIMELINE=str(directory),
               HIL_LOCKSTEP_PIN="1" if pin else "0")
    cmd = [sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--out", str(directory / "run"),
           "--mavlink", "none", "--no-plots", "--can", "localbus:bench-timeline", "--duration", str(seconds)]
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"run failed in {tree}: {proc.stdout}{proc.stderr}")
    return json.loads((directory / "run" / "summary.json").read_text())["ticks_per_s"]


def _print(label: str, tps: float, f: dict) -> None:
    print(f"  {label}: {tps:,.0f} ticks/s, {f['ticks']} ticks traced")
    for seg in SEGMENTS:
        print(f"    {seg:34s} median {f[seg][0]:7.1f}  mean {f[seg][1]:7.1f} us")
    print(f"    ticks with both sides on one CPU {f['one CPU'][0]:5.1%} (median tick {f['one CPU'][1]:.1f} us), "
          f"on two {f['two CPUs'][0]:5.1%} (median {f['two CPUs'][1]:.1f} us)")
    for name in ("plant", "fsw"):
        print(f"    {name:5s} work {f[name + ' work']:5.1f} us a tick, CPU {f[name + ' cpu_s']:.2f} s, "
              f"kernel waits {f[name + ' kernel waits']}, collections {f[name + ' gc'][0]} "
              f"({f[name + ' gc'][1]:.1f} ms)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", metavar="REV", help="also trace the tree of this git revision (e.g. main)")
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run (default 5)")
    ap.add_argument("--rounds", type=int, default=2, help="runs per tree, alternating (default 2)")
    ap.add_argument("--pin", action="store_true", help="pin the fsw and the plant to two different CPUs")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = trees_to_measure(args.before, Path(tmp))
        results: dict[str, list[tuple[float, dict]]] = {label: [] for label, _ in trees}
        for r in range(args.rounds):
            for label, tree in trees:
                with tempfile.TemporaryDirectory() as d:
                    tps = traced_run(tree, args.seconds, Path(d), args.pin)
                    f = analyse(Path(d))
                results[label].append((tps, f))
                _print(f"round {r + 1}, {label}", tps, f)
        print("medians over the rounds:")
        for label, runs in results.items():
            med = {k: (tuple(statistics.median(x[1][k][i] for x in runs) for i in range(2))
                       if isinstance(runs[0][1][k], tuple) else statistics.median(x[1][k] for x in runs))
                   for k in runs[0][1]}
            _print(label, statistics.median(x[0] for x in runs), med)


if __name__ == "__main__":
    main()
