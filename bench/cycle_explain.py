"""What made realtime cycles late: tables from the two sides' cycle traces (bench only).

``python bench/cycle_explain.py RUN_TRACE_DIR`` prints them for one run made with
``HIL_CYCLE_TRACE=RUN_TRACE_DIR`` (:mod:`interfaces.can.cycle_trace`); ``bench/bench_bench.py
--explain`` prints them after each realtime case. The tables compare causes, not absolute
times, so they stay meaningful on a loaded machine:

1. Late cycles (work began more than ``--late-us`` after the deadline), in episodes of
   consecutive late cycles, by what the first one's lateness was made of: inherited from the previous cycle's work (and which part of it: a rate group,
   frames out, the log flush, the model step), the kernel waking the process late from its
   timed wait, frame handling during the wait, or the rest (the poll between wait and work);
   "preempted" when another process ran on the CPU in between (involuntary context switches).
2. Periodic work against lateness: for each kind of work that does not run every cycle, the
   share of all cycles that had it (in the cycle or the one before) and the share of late ones.
3. Plant ACK misses by cause, the two traces lined up on the shared monotonic clock: the
   plant's TICK left after the fsw's cycle had begun (the plant late), the fsw's ACK left after
   the plant's deadline (the fsw late), or neither (transport, or the plant's check itself).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from interfaces.can.cycle_trace import load  # noqa: E402

LATE_US = 200  #: the issue's p99 aim: a cycle whose work began later than this is "late"
PLANT_PARTS = ("begin", "advance", "flush", "progress")


def _parts(trace: dict) -> list[str]:
    if trace["side"] == "plant":
        return list(PLANT_PARTS)
    cols = trace["columns"]
    return [n for n in cols if n.startswith("g_")] + [n for n in ("tx", "flush", "service") if n in cols]


def late_causes(trace: dict, late_us: int = LATE_US) -> tuple[Counter, Counter]:
    """Late episodes of one side (runs of consecutive late cycles) by the cause of their first
    cycle, which the others inherit: (episodes, late cycles) per cause (table 1)."""
    cols = trace["columns"]
    parts = _parts(trace)
    episodes: Counter = Counter()
    cycles: Counter = Counter()
    cause = None
    for k, late in enumerate(cols["late"]):
        if late <= late_us:
            cause = None
            continue
        if cause is None:  # the first late cycle of an episode: what was its lateness made of?
            shares = {"previous cycle's work": cols["prev_over"][k], "woke late from the wait": cols["sleep_over"][k],
                      "frames handled in the wait": cols["rx"][k]}
            shares["the rest (poll to work)"] = late - sum(shares.values())
            cause = max(shares, key=shares.get)
            if cause == "previous cycle's work" and k:
                biggest = max(parts, key=lambda n: cols[n][k - 1])
                cause += f": {biggest}" + (" (preempted)" if cols["ctx"][k - 1] else "")
            elif cols["ctx"][k]:
                cause += " (preempted)"
            episodes[cause] += 1
        cycles[cause] += 1
    return episodes, cycles


def periodic_work(trace: dict, late_us: int = LATE_US) -> list[tuple[str, float, float, int]]:
    """(work, share of all cycles with it in the cycle or the one before, share of late cycles,
    late cycles with it) for each part that does not run every cycle (table 2)."""
    cols = trace["columns"]
    n = len(cols["late"])
    late = [k for k in range(n) if cols["late"][k] > late_us]
    rows = []
    names = _parts(trace) + ["rx_n"]
    for name in names:
        col = cols[name]
        if name == "rx_n":
            typical = sorted(col)[n // 2] if n else 0
            has = [c > typical for c in col]
            label = f"more frames than usual (> {typical}) in the wait"
        else:
            has = [c > 0 for c in col]
            label = name
        every = sum(has)
        if not n or every > 0.9 * n:
            continue  # runs (nearly) every cycle: not periodic work
        near = [has[k] or (k > 0 and has[k - 1]) for k in range(n)]
        hit = sum(near[k] for k in late)
        rows.append((label, sum(near) / n, hit / len(late) if late else 0.0, hit))
    return rows


def ack_miss_causes(fsw: dict, plant: dict) -> Counter:
    """The plant's ACK misses by cause, the traces lined up by their t0 (table 3)."""
    period = plant["period_s"]
    f, p = fsw["columns"], plant["columns"]
    out: Counter = Counter()
    for k, miss in enumerate(p["ack_miss"]):
        if not miss:
            continue
        deadline = plant["t0"] + k * period  # ACK(k-1) was due by the start of tick k
        tick_out = plant["t0"] + (k - 1) * period + (p["late"][k - 1] + p["begin"][k - 1]) * 1e-6
        j = round((plant["t0"] + (k - 0.5) * period - fsw["t0"]) / period)  # the fsw cycle meant to answer
        if not 0 <= j < len(f["late"]):
            out["outside the fsw's trace"] += 1
            continue
        cycle_start = fsw["t0"] + j * period + f["late"][j] * 1e-6
        ack_out = cycle_start + f["work"][j] * 1e-6
        if tick_out > cycle_start:
            out["plant late: TICK sent after the fsw's cycle began"] += 1
        elif ack_out > deadline:
            out["fsw late: its ACK sent after the plant's deadline"] += 1
        else:
            out["neither late (transport, or the plant's check)"] += 1
    return out


def percentiles(values: list[int]) -> str:
    s = sorted(values)
    if not s:
        return "no cycles"
    pick = lambda q: s[min(len(s) - 1, int(len(s) * q))]  # noqa: E731
    return f"p50 {pick(0.5)} p99 {pick(0.99)} p99.9 {pick(0.999)} max {s[-1]} us"


def report(directory: Path, late_us: int = LATE_US, indent: str = "    ") -> list[str]:
    """The three tables for the traces in ``directory``, as lines."""
    lines = []
    traces = {side: load(directory / f"{side}_cycles.json") for side in ("fsw", "plant")
              if (directory / f"{side}_cycles.json").exists()}
    for side, trace in traces.items():
        cols = trace["columns"]
        n = len(cols["late"])
        episodes, cycles = late_causes(trace, late_us)
        total = sum(cycles.values())
        lines.append(f"{side}: {n} cycles, lateness {percentiles(cols['late'])}; {total} later than {late_us} us "
                     f"in {sum(episodes.values())} episodes, {sum(1 for c in cols['ctx'] if c)} cycles with "
                     "involuntary context switches")
        for cause, count in episodes.most_common():
            lines.append(f"{indent}{count:6d} episodes, {cycles[cause]:6d} late cycles ({cycles[cause] / total:4.0%})  {cause}")
        for label, share_all, share_late, hit in periodic_work(trace, late_us):
            lines.append(f"{indent}periodic: {label:44s} in {share_all:5.1%} of all cycles, "
                         f"{share_late:5.1%} of late ones ({hit})")
    if len(traces) == 2:
        misses = ack_miss_causes(traces["fsw"], traces["plant"])
        lines.append(f"plant ACK misses: {sum(misses.values())}")
        for cause, count in misses.most_common():
            lines.append(f"{indent}{count:6d}  {cause}")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path, help="the HIL_CYCLE_TRACE directory of one realtime run")
    ap.add_argument("--late-us", type=int, default=LATE_US, help=f"a late cycle, us (default {LATE_US})")
    args = ap.parse_args()
    if not (args.directory / "fsw_cycles.json").exists() and not (args.directory / "plant_cycles.json").exists():
        print(f"cycle_explain: no fsw_cycles.json or plant_cycles.json in {args.directory}", file=sys.stderr)
        raise SystemExit(2)
    print("\n".join(report(args.directory, args.late_us, "  ")))


if __name__ == "__main__":
    main()
