"""The machine's own real-time floor: how late a process that does nothing but wait wakes up.

    python bench/wakeup_latency.py [--seconds 30] [--rt-priority 50] [--cpu 1]
                                   [--spin-us 100] [--select] [--dma-latency] [--timer-slack-ns 1]

Two loops, each pinned to ``--cpu`` with the garbage collector frozen and off, first at normal
priority and then at SCHED_FIFO ``--rt-priority`` (where permitted):

* **cycle**: the bench's own pacing with no work in it: 1 kHz absolute deadlines, sleep until
  ``--spin-us`` (default :data:`interfaces.can.pacing.SPIN_S`) before each, then spin to it; the
  lateness of each cycle is the time the loop first sees the clock at or past the deadline, minus
  the deadline. This is the floor under ``fsw cycle lateness`` of ``bench/bench_bench.py``: a
  bench that does work in the cycle can only be later. The variants the bench's pacing could
  use are options, so a claim about them can be re-run: ``--select`` sleeps in ``select()``
  instead of ``time.sleep``, ``--dma-latency`` holds ``/dev/cpu_dma_latency`` at 0 (no deep
  C-states), ``--timer-slack-ns N`` sets the process's timer slack (``prctl``; Linux default
  50000 ns).
* **spin**: a busy loop that reads the clock and nothing else (hwlatdetect-style); a gap between
  two reads is time the loop did not run. It spins in blocks of 0.4 of the kernel's real-time
  budget (``/proc/sys/kernel/sched_rt_runtime_us``, 950 ms of each ``sched_rt_period_us`` 1 s by
  default) with a sleep between two (a block and its sleep: half a period), so at SCHED_FIFO the
  kernel's RT throttle never stops it: a gap is not the throttle.

Attribution, for each loop (``/proc/self/schedstat``: time on the CPU, time runnable but waiting
for it): **run-delay** is time this task was ready and the guest's scheduler ran something else
(another task, or at SCHED_FIFO the RT throttle); the rest of the spin's gaps (lost time less
run-delay) is time the guest's scheduler thought the task was running but it was not: interrupts,
or the virtual CPU not running at all (the hypervisor). Also printed: the steal time the kernel
counted on each CPU (``/proc/stat``; 0 on a host that does not report it) and the load average
(the machine is shared: its load is part of every figure). Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import os
import select
import time

from interfaces.can.pacing import SPIN_S

PERIOD_S = 1e-3
PR_SET_TIMERSLACK = 29   #: prctl option (linux/prctl.h)
#: share of the kernel's RT runtime budget one spin block may take ([C] chosen: a block and its
#: sleep fill half a period, so any period holds at most 0.8 of the budget)
BLOCK_SHARE = 0.4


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


def schedstat_ns() -> tuple[int, int] | None:
    """(ns on the CPU, ns runnable but waiting: run-delay) of this process so far; None when the
    kernel does not keep them (``/proc/self/schedstat``)."""
    try:
        with open("/proc/self/schedstat") as f:
            on_cpu, run_delay = f.read().split()[:2]
        return int(on_cpu), int(run_delay)
    except (OSError, ValueError):
        return None


def rt_budget_s() -> tuple[float, float] | None:
    """(RT runtime, RT period) in s of the kernel's real-time throttling; None without throttling."""
    try:
        with open("/proc/sys/kernel/sched_rt_runtime_us") as f:
            runtime = int(f.read())
        with open("/proc/sys/kernel/sched_rt_period_us") as f:
            period = int(f.read())
    except (OSError, ValueError):
        return None
    return (runtime * 1e-6, period * 1e-6) if 0 <= runtime < period else None


def cycle_lateness_us(seconds: float, spin_s: float = SPIN_S, use_select: bool = False) -> list[float]:
    """Lateness (us) of each 1 kHz cycle of an empty paced loop (sleep, then spin the last ``spin_s``;
    the sleep in ``select()`` when ``use_select``)."""
    clock = time.perf_counter
    n = int(seconds / PERIOD_S)
    late = [0.0] * n
    t0 = clock() + PERIOD_S
    for k in range(n):
        target = t0 + k * PERIOD_S
        left = target - clock()
        if left > spin_s:
            if use_select:
                select.select([], [], [], left - spin_s)
            else:
                time.sleep(left - spin_s)
        now = clock()
        while now < target:
            now = clock()
        late[k] = (now - target) * 1e6
    return late


def spin_gaps_us(seconds: float, threshold_us: float = 50.0) -> tuple[int, list[float]]:
    """Clock reads of a busy loop over ``seconds`` of spinning: (number of reads, gaps above
    ``threshold_us``). Spins in blocks under the kernel's RT budget (module docstring), sleeping
    between two; the sleeps are not gaps."""
    clock = time.perf_counter
    thr = threshold_us * 1e-6
    budget = rt_budget_s()
    block, pause = (BLOCK_SHARE * budget[0], 0.5 * budget[1] - BLOCK_SHARE * budget[0]) if budget else (seconds, 0.0)
    gaps = []
    reads = 0
    left = seconds
    while left > 0:
        prev = clock()
        end = prev + min(block, left)
        while prev < end:
            now = clock()
            reads += 1
            if now - prev > thr:
                gaps.append((now - prev) * 1e6)
            prev = now
        left -= block
        if left > 0:
            time.sleep(pause)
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


def _delay_ms(before, after) -> float | None:
    return None if before is None or after is None else (after[1] - before[1]) * 1e-6


def _set_timer_slack(ns: int) -> str | None:
    """Set this process's timer slack (ns); None when done, else why not."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_TIMERSLACK, ctypes.c_ulong(ns), 0, 0, 0) != 0:
            return os.strerror(ctypes.get_errno())
    except (OSError, AttributeError) as exc:
        return str(exc)
    return None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="length of each loop (default 30)")
    ap.add_argument("--rt-priority", type=int, default=50, help="SCHED_FIFO priority of the second pass")
    ap.add_argument("--cpu", type=int, default=os.cpu_count() - 1, help="CPU to pin to (default the last)")
    ap.add_argument("--spin-us", type=float, default=SPIN_S * 1e6,
                    help=f"cycle loop: spin this long before each deadline (default {SPIN_S * 1e6:.0f})")
    ap.add_argument("--select", action="store_true", help="cycle loop: sleep in select() instead of time.sleep")
    ap.add_argument("--dma-latency", action="store_true",
                    help="hold /dev/cpu_dma_latency at 0 during the loops (no deep C-states; needs the right)")
    ap.add_argument("--timer-slack-ns", type=int, default=None, help="set the process's timer slack (ns)")
    args = ap.parse_args(argv)
    os.sched_setaffinity(0, {args.cpu})
    dma = None
    if args.dma_latency:
        try:
            dma = os.open("/dev/cpu_dma_latency", os.O_WRONLY)
            os.write(dma, (0).to_bytes(4, "little"))
        except OSError as exc:
            print(f"--dma-latency: refused ({exc.strerror}); not held")
    if args.timer_slack_ns is not None and (why := _set_timer_slack(args.timer_slack_ns)):
        print(f"--timer-slack-ns: refused ({why})")
    gc.collect()
    gc.freeze()
    gc.disable()
    budget = rt_budget_s()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; pinned to CPU {args.cpu}; "
          f"{args.seconds:.0f} s per loop; cycle spin {args.spin_us:.0f} us, sleep in "
          f"{'select()' if args.select else 'time.sleep'}{'; cpu_dma_latency 0' if dma is not None else ''}"
          f"{f'; timer slack {args.timer_slack_ns} ns' if args.timer_slack_ns is not None else ''}; RT throttle "
          + (f"{budget[0] * 1e3:.0f} ms of each {budget[1] * 1e3:.0f} ms (the spin stays under it)" if budget
             else "off"))
    for label in ("normal priority", f"SCHED_FIFO {args.rt_priority}"):
        if label.startswith("SCHED"):
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.rt_priority))
            except OSError as exc:
                print(f"{label}: refused ({exc.strerror}); skipped")
                continue
        before = steal_ticks()
        s0 = schedstat_ns()
        late = cycle_lateness_us(args.seconds, args.spin_us * 1e-6, args.select)
        s1 = schedstat_ns()
        reads, gaps = spin_gaps_us(args.seconds)
        s2 = schedstat_ns()
        after = steal_ticks()
        print(f"{label}:")
        delay = _delay_ms(s0, s1)
        print(f"  cycle (empty paced 1 kHz loop): {quantiles(late)}"
              + (f"; run-delay {delay:.1f} ms" if delay is not None else ""))
        big = sorted(gaps)
        lost = sum(gaps) / 1e3
        delay = _delay_ms(s1, s2)
        print(f"  spin ({reads} clock reads): {len(gaps)} gaps over 50 us, "
              f"{sum(1 for g in gaps if g > 200.0)} over 200 us, "
              f"{sum(1 for g in gaps if g > 1000.0)} over 1 ms, longest {big[-1] if big else 0.0:.0f} us, "
              f"{lost:.1f} ms lost in all"
              + (f": {min(delay, lost):.1f} ms run-delay (runnable, another task ran), {max(0.0, lost - delay):.1f} ms "
                 f"not running though scheduled (interrupts or the virtual CPU not running)"
                 if delay is not None else ""))
        hz = os.sysconf("SC_CLK_TCK")
        steal = {c: (after.get(c, 0) - before.get(c, 0)) * 1e3 / hz for c in after}
        print("  steal time counted by the kernel: " + ", ".join(f"{c} {v:.0f} ms" for c, v in steal.items()))
    if dma is not None:
        os.close(dma)


if __name__ == "__main__":
    main()
