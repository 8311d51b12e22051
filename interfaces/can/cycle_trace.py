"""Opt-in record of what each realtime cycle did, to explain the late ones (both sides' loops).

Off unless the environment names a directory in :data:`TRACE_ENV` (``bench/bench_bench.py
--explain`` sets it; ``hil run`` passes its environment to both processes). Then each realtime
loop keeps, per cycle, integer microseconds of its phases in preallocated-growth
``array('i')`` columns (no per-cycle object is kept; GC is off in the loop) and writes
``DIR/fsw_cycles.json`` / ``DIR/plant_cycles.json`` after the loop. Off, the loops pay one
``is None`` test per phase.

Columns (us unless said), per cycle ``k`` due at ``t0 + k * period`` (``time.perf_counter``,
the system-wide monotonic clock, so both sides' records line up):

* ``late``: the cycle's work began this long after its deadline (the node's jitter);
* ``prev_over``: the previous cycle ended this long after this cycle's deadline (> 0: the
  lateness was inherited from the previous cycle's work, not from the wait);
* ``sleep_over``: the largest overshoot of a timed wait in this cycle's wait (the process ran
  again this much after the timeout it asked for: the kernel's wake-up, or a busy CPU);
* ``rx``, ``rx_n``: time in frame handling during the wait, frames handled;
* ``work``: the cycle's own work (rate groups, frames out, flush: the side's parts below);
* ``flush``: the log flush inside the cycle (0 in most cycles);
* ``ctx``: involuntary context switches of the process from the previous cycle's end to this
  one's (> 0: another process ran on its CPU meanwhile, i.e. it was preempted);
* fsw: ``g_<group>`` each rate group's time (0 when it did not run), ``tx`` frames out and ACK,
  ``service`` the per-cycle service after them (the paced telemetry sends);
* plant: ``begin`` sensor frames and TICK out (CAN log included), ``advance`` the model step and
  truth-log row, ``progress`` the progress line, ``ack_miss`` 1 when this tick counted one.
"""

from __future__ import annotations

import array
import json
import os
import resource
from pathlib import Path

TRACE_ENV = "HIL_CYCLE_TRACE"
_US = 1e6


def trace_dir() -> Path | None:
    """The directory the traces go to, or None (tracing off)."""
    value = os.environ.get(TRACE_ENV)
    return Path(value) if value else None


class CycleTrace:
    """Per-cycle columns of one realtime loop (see the module docstring)."""

    def __init__(self, side: str, extra: tuple[str, ...], period_s: float) -> None:
        self.side = side
        self.period_s = period_s
        self.t0 = 0.0
        self.names = ("late", "prev_over", "sleep_over", "rx", "rx_n", "work", "flush", "ctx") + extra
        self.columns = {name: array.array("i") for name in self.names}
        self._late, self._prev, self._sleep, self._rx, self._rxn, self._work, self._flush_c, self._ctx = \
            (self.columns[n] for n in self.names[:8])
        self._extra = tuple(self.columns[n] for n in extra)
        self._sleep_over = 0.0
        self._rx_s = 0.0
        self._rx_n = 0
        self.flush_s = 0.0
        self._prev_end = 0.0
        self._csw = self._involuntary()

    @staticmethod
    def _involuntary() -> int:
        return resource.getrusage(resource.RUSAGE_SELF).ru_nivcsw

    def timed_flush(self, flush):
        """``flush`` wrapped so that its time is added to this cycle's ``flush``."""
        from time import perf_counter

        def timed() -> None:
            t = perf_counter()
            flush()
            self.flush_s += perf_counter() - t
        return timed

    def waited(self, asked_s: float, t_call: float, t_back: float) -> None:
        """A bus wait of at most ``asked_s``: how much later than that it returned (a frame that
        woke it earlier, or an ``asked_s`` of 0, adds nothing)."""
        over = (t_back - t_call) - asked_s
        if asked_s > 0.0 and over > self._sleep_over:
            self._sleep_over = over

    def handled(self, t_from: float, t_to: float) -> None:
        """One frame handled during the wait, from ``t_from`` to ``t_to``."""
        self._rx_s += t_to - t_from
        self._rx_n += 1

    def cycle(self, target: float, start: float, end: float, extra: tuple[float, ...]) -> None:
        """Close the cycle due at ``target`` that began its work at ``start`` and ended at ``end``;
        ``extra``: the side's own columns (seconds, or counts for integer columns)."""
        self._late.append(int((start - target) * _US))
        self._prev.append(int((self._prev_end - target) * _US) if self._prev_end > target else 0)
        self._sleep.append(int(self._sleep_over * _US))
        self._rx.append(int(self._rx_s * _US))
        self._rxn.append(self._rx_n)
        self._work.append(int((end - start) * _US))
        self._flush_c.append(int(self.flush_s * _US))
        csw = self._involuntary()
        self._ctx.append(csw - self._csw)
        self._csw = csw
        for col, value in zip(self._extra, extra):
            col.append(value if isinstance(value, int) else int(value * _US))
        self._sleep_over = self._rx_s = self.flush_s = 0.0
        self._rx_n = 0
        self._prev_end = end

    def write(self, directory: Path) -> Path:
        """``DIR/<side>_cycles.json``: t0, period and every column."""
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{self.side}_cycles.json"
        path.write_text(json.dumps({"side": self.side, "t0": self.t0, "period_s": self.period_s,
                                    "columns": {n: c.tolist() for n, c in self.columns.items()}}))
        return path


def load(path: Path) -> dict:
    """A trace written by :meth:`CycleTrace.write`."""
    return json.loads(Path(path).read_text())
