"""The machine's own real-time floor: how late a process that does nothing but wait wakes up.

    python bench/wakeup_latency.py [--seconds 30] [--rt-priority 50] [--cpu 1]

Two loops, each pinned to ``--cpu`` with the garbage collector frozen and off, first at normal
priority and then at SCHED_FIFO ``--rt-priority`` (where permitted):

* **cycle**: the bench's own pacing with no work in it: 1 kHz absolute deadlines, sleep until
  :data:`interfaces.can.pacing.SPIN_S` before each, then spin to it; the lateness of each cycle is
  the time the loop first sees the clock at or past the deadline, minus the deadline. This is the
  floor under ``fsw cycle lateness`` of ``bench/bench_bench.py``: a bench that does work in the
  cycle can only be later.
* **spin**: a busy loop that reads the clock and nothing else (hwlatdetect-style); a gap between
  two reads is time the CPU ran something else, or the virtual CPU did not run at all. At
  SCHED_FIFO on a CPU of its own, gaps of milliseconds are the hypervisor's.

Also printed: the steal time the kernel counted on each CPU over the runs (``/proc/stat``; 0 on a
host that does not report it). Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import gc
import os
import time

from interfaces.can.pacing import SPIN_S

PERIOD_S = 1e-3


def steal_ticks() -> dict[str, int]:
    """Steal time per CPU in USER_HZ ticks (``/proc/stat``, the eighth counter); {} when unreadable."""
    out = {}
    try:
        with open("/proc/stat") as f:
            for line in f:
                if line.startswith("cpu"):
                    parts = line.split()
                    if len(parts) > 8:
                        out[parts[0]] = int(parts[8])
    except OSError:
        pass
    return out


def cycle_lateness_us(seconds: float) -> list[float]:
    """Lateness (us) of each 1 kHz cycle of an empty paced loop (sleep, then spin the last SPIN_S)."""
    clock = time.perf_counter
    n = int(seconds / PERIOD_S)
    late = [0.0] * n
    t0 = clock() + PERIOD_S
    for k in range(n):
        target = t0 + k * PERIOD_S
        left = target - clock()
        if left > SPIN_S:
            time.sleep(left - SPIN_S)
        now = clock()
        while now < target:
            now = clock()
        late[k] = (now - target) * 1e6
    return late


def spin_gaps_us(seconds: float, threshold_us: float = 50.0) -> tuple[int, list[float]]:
    """Clock reads of a busy loop for ``seconds``: (number of reads, gaps above ``threshold_us``)."""
    clock = time.perf_counter
    thr = threshold_us * 1e-6
    gaps = []
    reads = 0
    prev = clock()
    end = prev + seconds
    while prev < end:
        now = clock()
        reads += 1
        if now - prev > thr:
            gaps.append((now - prev) * 1e6)
        prev = now
    return reads, gaps


def quantiles(xs: list[float]) -> str:
    s = sorted(xs)
    n = len(s)

    def q(p):
        return s[min(n - 1, int(p * n))]

    over = sum(1 for x in s if x > 200.0)
    misses = sum(1 for x in s if x > PERIOD_S * 1e6)
    return (f"p50 {q(0.50):7.1f}  p99 {q(0.99):7.1f}  p99.9 {q(0.999):8.1f}  max {s[-1]:8.1f} us; "
            f"{over} of {n} ({100.0 * over / n:.2f} %) over 200 us, {misses} ({100.0 * misses / n:.2f} %) "
            f"over a period")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="length of each loop (default 30)")
    ap.add_argument("--rt-priority", type=int, default=50, help="SCHED_FIFO priority of the second pass")
    ap.add_argument("--cpu", type=int, default=os.cpu_count() - 1, help="CPU to pin to (default the last)")
    args = ap.parse_args(argv)
    os.sched_setaffinity(0, {args.cpu})
    gc.collect()
    gc.freeze()
    gc.disable()
    print(f"load average {os.getloadavg()[0]:.2f}; pinned to CPU {args.cpu}; {args.seconds:.0f} s per loop")
    for label in ("normal priority", f"SCHED_FIFO {args.rt_priority}"):
        if label.startswith("SCHED"):
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.rt_priority))
            except OSError as exc:
                print(f"{label}: refused ({exc.strerror}); skipped")
                continue
        before = steal_ticks()
        late = cycle_lateness_us(args.seconds)
        reads, gaps = spin_gaps_us(args.seconds)
        after = steal_ticks()
        print(f"{label}:")
        print(f"  cycle (empty paced 1 kHz loop): {quantiles(late)}")
        big = sorted(gaps)
        print(f"  spin ({reads} clock reads): {len(gaps)} gaps over 50 us, "
              f"{sum(1 for g in gaps if g > 200.0)} over 200 us, "
              f"{sum(1 for g in gaps if g > 1000.0)} over 1 ms, longest {big[-1] if big else 0.0:.0f} us, "
              f"{sum(gaps) / 1e3:.1f} ms lost in all")
        hz = os.sysconf("SC_CLK_TCK")
        steal = {c: (after.get(c, 0) - before.get(c, 0)) * 1e3 / hz for c in after}
        print("  steal time counted by the kernel: " + ", ".join(f"{c} {v:.0f} ms" for c, v in steal.items()))


if __name__ == "__main__":
    main()
