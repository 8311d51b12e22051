"""Benchmark of the bench: prints figures, asserts nothing.

``python bench/bench_bench.py [--before REV] [--no-realtime | --realtime-only] [--rt-seconds S] [--explain]``

1. Per-stage cost of one tick of rv_roll and of the roll-out, measured in this process on a
   whole ``rv_roll_const_q`` and ``rollout_normal`` run (tools.inprocess, each stage's callable wrapped by a perf_counter timer; the timer's own
   cost, measured on an empty call, is subtracted): codec (every frame's encode and decode on
   both sides, E2E included), law (the fsw's rate groups), plant (the model's step with no
   truth log), logging (the truth-log row: the same step with the CSV file, less the step
   without, and with the campaign's numeric log, ``plant_sim.truth_log``; the CAN log: python-can's writer per frame, times the frames of a tick), the rest
   (the loop and the run digests); and the transport: one bare echo round trip (two processes) per tick.
2. The issue's ratios, for this tree and (``--before REV``, e.g. ``main``) for the tree of REV
   exported with ``git archive`` into a temporary directory, one after the other in this run:
   two-process lockstep ticks/s over localbus against the bare echo rate measured just before
   it, x real time at 1 kHz, and in process (tools.inprocess, the campaign path) x real time for
   rv_roll (``rv_roll_const_q``) and the roll-out (``rollout_normal``), and of a whole campaign
   row of the roll-out (``tools.campaign.execute.fly``: the run, then its metrics, fault keys and
   the SHA-256 of its timeseries.csv text).
3. Realtime mode (each tree, case by case): fsw cycle lateness p50/p99/p99.9/max (us), deadline
   misses and plant ACK misses (late / never acknowledged) and the frames the lossy realtime bus
   dropped, without and with ``--rt-priority 50``, idle and beside one busy process, and at
   SCHED_FIFO with the MAVLink telemetry on (``--rt-seconds``, 5 s each by default);
   ``--explain``: after each run, what made its late cycles late and its ACK misses
   (both sides' cycle traces, ``bench/cycle_explain.py``).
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

ROOT = Path(__file__).resolve().parent.parent
#: ``--tree DIR`` (internal: the stage costs of another tree) puts that tree first on the path
TREE = Path(sys.argv[sys.argv.index("--tree") + 1]) if "--tree" in sys.argv else ROOT
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(TREE))

from echo import echo_rate  # noqa: E402
from timers import timed  # noqa: E402

#: run in a tree's directory (this one or the exported REV): in-process x real time of a scenario
#: on the campaign's path (tools/campaign/execute.py): the truth log to the campaign's in-memory
#: log (plant_sim.truth_log.TruthLog, in a tree before it an in-memory CSV, as every campaign
#: point wrote it); the second figure is a whole campaign row (``execute.fly``: the run, its
#: metrics, fault keys and timeseries.csv SHA-256), x real time
_INPROCESS = """
import io, sys, time
from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.campaign.execute import fly
try:
    from plant_sim.truth_log import TruthLog
    log = TruthLog()
except ImportError:
    log = io.StringIO()
run = InProcessRun(scenarios.load(sys.argv[1]), log)
t0 = time.perf_counter()
ticks = run.run()
print(ticks * run.app.period_s / (time.perf_counter() - t0))
t0 = time.perf_counter()
fly({"run_id": "bench", "scenario": sys.argv[1], "settings": {}}, "inprocess", {}, None)
print(ticks * run.app.period_s / (time.perf_counter() - t0))
"""


#: the scenarios whose in-process stage costs are printed: rv_roll (its tick also stands for the
#: two-process run's per-side work) and the roll-out (the in-process aim of 20x)
STAGE_SCENARIOS = ("rv_roll_const_q", "rollout_normal")


def _counted(fn, key: str, spent: dict, calls: dict):
    """``fn`` timed under ``key`` (bench/timers.py) and its calls counted in ``calls[key]``."""
    inner = timed(fn, key, spent)

    def call(*args):
        calls[key] += 1
        return inner(*args)
    return call


def _wrap_codec(codec, spent: dict, calls: dict) -> None:
    """Every frame function the in-process loop binds from ``codec`` timed under "codec" (a tree
    whose loop calls ``encode`` / ``decode`` instead has those timed)."""
    if hasattr(codec, "frame_encoder"):
        enc, dec = codec.frame_encoder, codec.frame_decoder
        codec.frame_encoder = lambda name: _counted(enc(name), "codec", spent, calls)
        codec.frame_decoder = lambda fid: _counted(dec(fid), "codec", spent, calls)
    codec.encode = _counted(codec.encode, "codec", spent, calls)
    codec.decode = _counted(codec.decode, "codec", spent, calls)


def stage_costs(scenario: str) -> None:
    """The per-stage cost of one tick of ``scenario`` in process (the module docstring, 1.)."""
    import can

    from tools import scenario as scenarios
    from tools.inprocess import InProcessRun

    try:
        from plant_sim.truth_log import TruthLog
    except ImportError:  # a tree before the campaign's numeric truth log
        TruthLog = None

    def one_run(csv: str | None) -> tuple[dict, dict, int, int, float]:
        """One whole run, stages timed; ``csv``: the truth log to a text file ("text"), to the
        campaign's in-memory numbers ("numbers"), or none (None)."""
        spent = dict.fromkeys(("codec", "law", "plant", "empty"), 0)
        calls = {"codec": 0, "empty": 0}
        with tempfile.TemporaryDirectory() as tmp:
            csv_file = (open(Path(tmp) / "t.csv", "w", newline="") if csv == "text"
                        else TruthLog() if csv == "numbers" else None)
            run = InProcessRun(scenarios.load(scenario), csv_file)
            for c in (run.plant_codec, run.fsw_codec):
                _wrap_codec(c, spent, calls)
            run.app.executive.run_tick = timed(run.app.executive.run_tick, "law", spent)
            run.model.advance = timed(run.model.advance, "plant", spent)
            empty = timed(lambda *a: None, "empty", spent)
            empty_counted = _counted(lambda *a: None, "empty", {"empty": 0}, calls)
            t0 = time.perf_counter()
            ticks = run.run()
            wall = time.perf_counter() - t0
            for _ in range(20_000):
                empty(1)
            t1 = time.perf_counter_ns()
            for _ in range(20_000):
                empty_counted(1)
            spent["counted"] = time.perf_counter_ns() - t1
            frames = run.digest_plant.frames + 2 * ticks  # data frames + TICK and FSW_ACK per tick
            if csv == "text":
                csv_file.close()
            spent["as numbers"] = bool(getattr(csv_file, "columns", False))  # else the model wrote text
        calls.update(law=ticks, plant=ticks)
        return spent, calls, ticks, frames, wall

    bare, calls, ticks, frames, bare_wall = one_run(None)
    logged, _, _, _, wall = one_run("text")
    numbers = one_run("numbers")[0] if TruthLog is not None else None
    timer_ns = bare["empty"] / 20_000
    #: what a counted, timed call costs beyond the call itself (the codec's wrapper)
    cost_ns = {"codec": bare["counted"] / 20_000, "law": timer_ns, "plant": timer_ns}
    del calls["empty"]

    def per_tick(spent, key):
        return max(0.0, spent[key] / ticks - cost_ns[key] * calls[key] / ticks) / 1000

    with tempfile.TemporaryDirectory() as tmp:
        log = can.Logger(str(Path(tmp) / "can.log"))
        msg = can.Message(arbitration_id=0x110, data=bytes(8), is_extended_id=False, timestamp=1.0)
        n = 20_000
        t0 = time.perf_counter()
        for _ in range(n):
            log.on_message_received(msg)
        can_log_us = (time.perf_counter() - t0) / n * 1e6 * frames / ticks
        log.stop()
    echo = echo_rate("localbus:bench-stage-echo", 3000)
    print(f"per-stage cost of one tick of {scenario} in process ({ticks} ticks, {frames / ticks:.1f} frames per "
          f"tick, TICK and FSW_ACK counted; timer cost {timer_ns:.0f} ns per call subtracted, {calls['codec'] / ticks:.1f} "
          f"codec calls per tick):")
    rows = [("codec (encode + decode, E2E, both sides)", per_tick(bare, "codec")),
            ("law (fsw rate groups)", per_tick(bare, "law")),
            ("plant (model step, no truth log)", per_tick(bare, "plant")),
            ("logging: truth-log CSV row (hil run's file)", per_tick(logged, "plant") - per_tick(bare, "plant")),
            *([("logging: truth-log row, campaign's log " + ("(numbers)" if numbers["as numbers"] else "(text)"),
                per_tick(numbers, "plant") - per_tick(bare, "plant"))] if numbers is not None else []),
            ("logging: CAN log (.log writer, per tick's frames)", can_log_us),
            ("the rest: loop, run digests, timers", bare_wall / ticks * 1e6
             - sum(per_tick(bare, k) + cost_ns[k] * calls[k] / ticks / 1000 for k in calls)),
            ("transport: one bare localbus echo round trip", 1e6 / echo)]
    for label, us in rows:
        print(f"  {label:52s} {us:7.1f} us")
    print(f"  (in process with the truth log: {wall / ticks * 1e6:.1f} us per tick in all)")


def two_process(tree: Path) -> tuple[float, float]:
    """(lockstep ticks/s of a 10 s rv_roll_const_q over localbus, bare echo round trips/s)."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    echo = echo_rate("localbus:bench-echo", 5000, env=env)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--out", tmp, "--mavlink", "none",
               "--no-plots", "--can", "localbus:bench-run", "--duration", "10"]
        proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
        if proc.returncode not in (0, 1):
            raise SystemExit(f"run failed in {tree}: {proc.stdout}{proc.stderr}")
        s = json.loads((Path(tmp) / "summary.json").read_text())
    return s["ticks_per_s"], echo


def in_process(tree: Path, scenario: str) -> tuple[float, float]:
    """(x real time of ``scenario`` in process, of its whole campaign row) in ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run([sys.executable, "-c", _INPROCESS, scenario], cwd=tree, env=env,
                         capture_output=True, text=True, check=True)
    run, row = out.stdout.strip().splitlines()[-2:]
    return float(run), float(row)


def ratios(trees: list[tuple[str, Path]], rounds: int) -> None:
    """Each figure ``rounds`` times, the trees alternating within a round (so that both meet the
    same load); printed per round, then the median of the rounds per tree."""
    print(f"\nlockstep and in-process rates ({rounds} rounds, trees alternating; 2-proc: 10 s of rv_roll_const_q;"
          " row: a whole campaign row of the roll-out, execute.fly):")
    print(f"  {'tree':28s} {'2-proc ticks/s':>15s} {'echo rt/s':>10s} {'ratio':>6s} {'x real time':>12s} "
          f"{'in-proc rv_roll':>16s} {'in-proc rollout':>16s} {'row rollout':>12s}")
    rows: dict[str, list[tuple[float, ...]]] = {label: [] for label, _ in trees}
    for _ in range(rounds):
        for label, tree in trees:
            tps, echo = two_process(tree)
            rv, _ = in_process(tree, "rv_roll_const_q")
            ro, row = in_process(tree, "rollout_normal")
            rows[label].append((tps, echo, tps / echo, rv, ro, row))
            print(f"  {label:28s} {tps:15.0f} {echo:10.0f} {tps / echo:6.2f} {tps / 1000:11.1f}x "
                  f"{rv:15.1f}x {ro:15.1f}x {row:11.1f}x", flush=True)
    for label, values in rows.items():
        tps, echo, ratio, rv, ro, row = (statistics.median(v) for v in zip(*values))
        print(f"  {'median ' + label:28s} {tps:15.0f} {echo:10.0f} {ratio:6.2f} {tps / 1000:11.1f}x "
              f"{rv:15.1f}x {ro:15.1f}x {row:11.1f}x")


def _free_udp_port() -> int:
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


#: the realtime cases: (label, SCHED_FIFO priority or None, one busy process beside, MAVLink on)
RT_CASES = (("normal priority", None, False, False), ("SCHED_FIFO 50", 50, False, False),
            ("normal priority + 1 busy process", None, True, False),
            ("SCHED_FIFO 50 + 1 busy process", 50, True, False),
            ("SCHED_FIFO 50 + MAVLink 50 Hz", 50, False, True))


def realtime(seconds: float, trees: list[tuple[str, Path]], explain: bool = False) -> None:
    """The same realtime run without and with SCHED_FIFO, idle and beside one busy process, and
    with the MAVLink telemetry on (to a loopback port nobody reads), for each tree in turn (case
    by case, so both trees meet about the same load); ``explain``: the cycle traces' tables
    (bench/cycle_explain.py) after each run of a tree that writes them."""
    from cycle_explain import report

    print(f"\nrealtime 1 kHz, {seconds:g} s each (rv_roll_const_q; with SCHED_FIFO the fsw and plant are pinned to CPUs 0 and 1);")
    print("  ack misses: late = the ACK came after the plant's next tick, skipped = never came (a newer tick")
    print("  was acked), start = ticks before the fsw's first ACK (counted as misses where there is no such")
    print("  column: '-'); overruns: frames the plant's lossy realtime bus dropped on a full fsw queue;")
    print("  misses: cycles over their period + rate groups over budget (apart: a cycle can be in both) / cycles")
    print(f"  {'case':34s} {'tree':10s} {'p50':>6s} {'p99':>6s} {'p99.9':>7s} {'max':>7s} {'misses':>17s} "
          f"{'ack misses':>11s} {'late':>6s} {'skipped':>8s} {'start':>6s} {'overruns':>9s}")
    for label, prio, load, mavlink in RT_CASES:
        for tree_label, tree in trees:
            busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if load else None
            try:
                with tempfile.TemporaryDirectory() as tmp:
                    mav = f"udpout:127.0.0.1:{_free_udp_port()}" if mavlink else "none"
                    cmd = [sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--out", f"{tmp}/run",
                           "--mavlink", mav, "--no-plots", "--mode", "realtime", "--duration", str(seconds),
                           "--rt-priority", str(prio or 0)]  # 0: normal priority (FIFO 50 is the default)
                    env = dict(os.environ, PYTHONPATH=str(tree))
                    if explain:
                        env["HIL_CYCLE_TRACE"] = f"{tmp}/trace"
                    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
                    if proc.returncode not in (0, 1):  # one row says so; the other cases still run
                        why = [ln.strip() for ln in (proc.stdout + proc.stderr).splitlines() if "FAILED:" in ln]
                        print(f"  {label:34s} {tree_label.split()[0]:10s} run failed: "
                              f"{why[0] if why else proc.returncode}", flush=True)
                        continue
                    s = json.loads((Path(tmp) / "run" / "summary.json").read_text())
                    f = json.loads((Path(tmp) / "run" / "fsw_stats.json").read_text())
                    p = json.loads((Path(tmp) / "run" / "plant_stats.json").read_text())
                    lines = report(Path(tmp) / "trace") if explain and (Path(tmp) / "trace").is_dir() else []
            finally:
                if busy is not None:
                    busy.kill()
                    busy.wait()
            j = f["jitter_us"]
            note = " (refused: " + "; ".join(f["realtime_notices"]) + ")" if f.get("realtime_notices") else ""
            print(f"  {label:34s} {tree_label.split()[0]:10s} {j['p50']:6d} {j['p99']:6d} {j['p99.9']:7d} {j['max']:7d} "
                  f"{f['realtime_overruns']:5d}+{f['deadline_misses']:<4d}/{j['cycles']:<6d} {s['ack_misses']:11d} {p.get('ack_late', '-')!s:>6s} "
                  f"{p.get('ack_skipped', '-')!s:>8s} {p.get('ticks_before_first_ack', '-')!s:>6s} "
                  f"{p.get('bus_tx_overruns', '-')!s:>9s}{note}", flush=True)
            for line in lines:
                print("      " + line, flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", metavar="REV", help="also measure the tree of this git revision (e.g. main)")
    parser.add_argument("--no-realtime", action="store_true", help="skip the realtime runs")
    parser.add_argument("--rt-seconds", type=float, default=5.0, help="length of each realtime run (default 5)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of the rate figures (default 3)")
    parser.add_argument("--explain", action="store_true",
                        help="realtime: trace every cycle of both sides and print what made the late ones late "
                             "(bench/cycle_explain.py; a tree without the traces prints none)")
    parser.add_argument("--realtime-only", action="store_true", help="skip the stage costs and the rate figures")
    parser.add_argument("--stages-only", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--tree", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.stages_only:
        for scenario in STAGE_SCENARIOS:
            stage_costs(scenario)
        return
    with tempfile.TemporaryDirectory() as tmp:
        trees = []
        if args.before:
            subprocess.run(f"git archive {args.before} | tar -x -C {tmp}", shell=True, cwd=ROOT, check=True)
            trees.append((f"before ({args.before})", Path(tmp)))
        trees.append(("after (this tree)", ROOT))
        if not args.realtime_only:
            for label, tree in trees:
                print(f"== {label}")
                sys.stdout.flush()
                subprocess.run([sys.executable, __file__, "--stages-only", "--tree", str(tree)], cwd=tree,
                               env=dict(os.environ, PYTHONPATH=str(tree)), check=True)
            ratios(trees, args.rounds)
        if not args.no_realtime:
            realtime(args.rt_seconds, trees, args.explain)


if __name__ == "__main__":
    main()
