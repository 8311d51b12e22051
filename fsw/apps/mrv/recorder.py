"""Command recorder of the mrv app: the outer loop's commands as the flight code flew them,
kept in buffers made at init, for the run's summary (``fsw_stats.json``).

The guidance and the manoeuvre sequence write ``x_cmd = (phi_c, alpha_c, beta_c)`` only at
the guidance rate (20 Hz), so one sample per guidance tick holds every value they commanded;
the desired-dynamics ``wn`` the slow loop used is kept beside it. Sample ``i`` is of base tick
``i * period_ticks`` (the guidance group runs from tick 0 on every ``period_ticks``-th tick).
The plant's truth log carries only plant state, and the commands reach the plant on no wire:
this record is the fsw's own account of them. Capacity :data:`CAPACITY` samples (2000 s at
20 Hz, the longest ``run.duration_s``); past it the recorder stops and counts what it dropped.

Scaling: the raw ints of the laws (``ANGLE_Q`` rad, ``RATE_Q`` rad/s), converted to degrees
and rad/s only in :meth:`CommandRecorder.export`, at the end of a run, off the rate groups.
"""

from __future__ import annotations

import math
from array import array

from fsw.apps.mrv.scales import ANGLE_Q, RATE_Q

CAPACITY = 40_000   #: samples: 2000 s at 20 Hz


class CommandRecorder:
    """Fixed-size log of (phi_c, alpha_c, beta_c, wn); :meth:`record` is integer-only and
    allocation-free (stores into 64-bit arrays made at init: 4 x 320 kB)."""

    __slots__ = ("phi_c", "alpha_c", "beta_c", "wn", "n", "dropped", "period_ticks")

    def __init__(self, period_ticks: int, capacity: int = CAPACITY) -> None:
        self.period_ticks = period_ticks
        zeros = bytes(8 * capacity)
        self.phi_c = array("q", zeros)      # machine words: a store keeps no int object alive
        self.alpha_c = array("q", zeros)
        self.beta_c = array("q", zeros)
        self.wn = array("q", zeros)
        self.n = 0
        self.dropped = 0

    def record(self, x_cmd, wn: int) -> None:
        """One guidance tick: the commands ``x_cmd`` (ANGLE_Q) and ``wn`` (RATE_Q)."""
        i = self.n
        if i >= len(self.alpha_c):
            self.dropped += 1
            return
        self.phi_c[i] = x_cmd[0]
        self.alpha_c[i] = x_cmd[1]
        self.beta_c[i] = x_cmd[2]
        self.wn[i] = wn
        self.n = i + 1

    def export(self, base_hz: int) -> dict:
        """The record in deg and rad/s, for ``fsw_stats.json`` (end of run only)."""
        n = self.n
        deg = math.degrees(ANGLE_Q.lsb)
        return {"period_s": self.period_ticks / base_hz, "dropped": self.dropped,
                "phi_c_deg": [round(x * deg, 5) for x in self.phi_c[:n]],
                "alpha_c_deg": [round(x * deg, 5) for x in self.alpha_c[:n]],
                "beta_c_deg": [round(x * deg, 5) for x in self.beta_c[:n]],
                "wn_rad_s": [round(x * RATE_Q.lsb, 5) for x in self.wn[:n]]}
