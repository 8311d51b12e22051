"""Track demand during the main wheels' spin-up: the heading aimed past the centre line against
the lateral velocity, at 100 Hz (seed 001's dispersion campaign, touchdown headings to 3 deg).

With chapter 5's touchdown (main wheels not turning) the main tyres slide for about 1.4 s; a
sliding tyre pushes along its wheel plane (Dugoff), not across its track, so until the wheels
spin up the track is bent by the nose tyre, the rudder and the sliding drag tilted by the
heading, and a touchdown with the velocity ``psi0`` off the runway (``V sin psi0``, 2.6 m/s at 3
deg) drifts whatever heading the loops hold. The ground path's command (limited to 1 deg,
moving at most 1 deg/s) answers the offset, not the drift rate, and only once it has built up.
This demand answers the drift rate itself:

    psi_track = -sat(K_v dy/dt, psi_track_max)        (rad; dy/dt in m/s)

on the INS offset's increments (``INS_NAV.Y``, 1 mm per count, every 10 ms), smoothed by a
first-order lag ``tau`` (one count per sample is 0.1 m/s: the lag spreads it). The chain feeds it
to the heading reference's transition model (:mod:`fsw.apps.rollout.heading_reference`) as that
model's target until brake-on and 0 after, so the heading reference reaches it and leaves it
through the same critically damped 2 rad/s model (no reference step; the heading loops are the
document's, untouched). ``K_v = 0`` is the law without it, bit for bit.

Scales: input ``INS_NAV.Y`` counts (:data:`fsw.apps.rollout.ground_path.OFFSET_LSB_M`); the
smoothed increment in counts per guidance tick with :data:`RATE_BITS` fraction bits; output in
PSI_FINE counts (:data:`fsw.apps.rollout.heading.PSI_FINE_LSB_RAD`). Gain ``g`` = PSI_FINE
counts per (offset count per guidance tick), ``K_v * OFFSET_LSB_M / (dt PSI_FINE_LSB_RAD)``,
precomputed; products rounded to nearest, the output clamped to ``+-lim``.
"""

from __future__ import annotations

import math

from fsw.apps.rollout.ground_path import OFFSET_LSB_M
from fsw.apps.rollout.heading import PSI_FINE_LSB_RAD

RATE_BITS = 16    #: fraction bits of the smoothed offset increment
LAG_BITS = 16     #: fraction bits of the lag's coefficient


class TrackDemand:
    """``step(y) -> psi_track`` (PSI_FINE counts), once per guidance tick; ``reset()`` forgets
    the last offset (the next step only takes it as its start)."""

    __slots__ = ("g", "k", "lim", "y_prev", "started", "rate", "value", "limit_count")

    def __init__(self, gain_rad_per_mps: float, limit_rad: float, tau_s: float, dt_s: float) -> None:
        """``gain_rad_per_mps``: K_v (0: no demand); ``limit_rad``: its clamp; ``tau_s``: the
        smoothing lag of the lateral velocity; ``dt_s``: the guidance period (s)."""
        self.y_prev = self.started = self.rate = self.value = 0
        self.limit_count = 0
        self.configure(gain_rad_per_mps, limit_rad, tau_s, dt_s)

    def configure(self, gain_rad_per_mps: float, limit_rad: float, tau_s: float, dt_s: float) -> None:
        """New coefficients between steps; the state is kept."""
        if gain_rad_per_mps < 0 or not 0 < limit_rad < 1.0 or tau_s <= 0 or dt_s <= 0:
            raise ValueError("track demand: gain >= 0, limit in (0, 1) rad, lag and period > 0")
        self.g = round(gain_rad_per_mps * OFFSET_LSB_M / (dt_s * PSI_FINE_LSB_RAD))
        self.k = max(1, round((1 << LAG_BITS) * (1.0 - math.exp(-dt_s / tau_s))))
        self.lim = round(limit_rad / PSI_FINE_LSB_RAD)

    def reset(self) -> None:
        self.started = self.rate = self.value = 0

    def step(self, y: int) -> int:
        if not self.started:
            self.started = 1
            self.y_prev = y
        dy = y - self.y_prev
        self.y_prev = y
        self.rate += (((dy << RATE_BITS) - self.rate) * self.k + (1 << (LAG_BITS - 1))) >> LAG_BITS
        u = -((self.g * self.rate + (1 << (RATE_BITS - 1))) >> RATE_BITS)
        if u > self.lim:
            u = self.lim
            self.limit_count += 1
        elif u < -self.lim:
            u = -self.lim
            self.limit_count += 1
        self.value = u
        return u
