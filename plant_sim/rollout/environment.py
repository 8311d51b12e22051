"""Runway friction map, CS-23 discrete gusts and the thrust schedule of the roll-out (chapter 5).

* Runway: friction coefficient ``mu`` under a wheel at inertial ``(x, y)`` (m): ``"dry"``
  everywhere ``mu_dry`` (0.8, chapter 5), ``"wet"`` everywhere ``mu_wet``, ``"puddle"`` dry
  except a rectangle ``[x0, x1] x [y0, y1]`` of ``mu_puddle``.
* Gust (CS-23.341, chapter 5): ``U = (U_de / 2)(1 - cos(2 pi s / (25 c)))`` with ``s`` the
  distance the aircraft has penetrated into the gust (m), lateral, along inertial +y (m/s).
  The gust field is fixed to the ground: it starts where the aircraft is at ``t0``; ``count``
  gusts follow each other every ``spacing`` metres of penetration (start to start).
* Thrust (Figure 5.1): constant ``T0`` (N, both engines) up to ``t_cut``, then each engine
  decays at ``-T_max/2`` N/s, i.e. the total goes linearly to zero in ``ramp`` = 1 s.
"""

from __future__ import annotations

import math


class Runway:
    """Friction coefficient map of the runway (dimensionless), see the module docstring."""

    __slots__ = ("kind", "mu_base", "mu_puddle", "x0", "x1", "y0", "y1")

    def __init__(self, kind: str, mu_dry: float, mu_wet: float, mu_puddle: float,
                 x0_m: float, x1_m: float, y0_m: float, y1_m: float) -> None:
        if kind not in ("dry", "wet", "puddle"):
            raise ValueError(f"runway must be dry, wet or puddle, not {kind!r}")
        self.kind = kind
        self.mu_base = mu_wet if kind == "wet" else mu_dry
        self.mu_puddle = mu_puddle
        self.x0, self.x1, self.y0, self.y1 = x0_m, x1_m, y0_m, y1_m

    def mu_at(self, x_m: float, y_m: float) -> float:
        """Friction coefficient at inertial position (x, y), m."""
        if (self.kind == "puddle" and self.x0 <= x_m <= self.x1
                and self.y0 <= y_m <= self.y1):
            return self.mu_puddle
        return self.mu_base


class LateralGust:
    """Sequence of CS-23 (1 - cos) lateral gusts along +y, m/s, keyed by penetration distance."""

    __slots__ = ("t0", "ude", "length", "count", "spacing", "x_start")

    def __init__(self, t0_s: float, ude_mps: float, length_m: float, count: int,
                 spacing_m: float) -> None:
        self.t0 = t0_s
        self.ude = ude_mps
        self.length = length_m
        self.count = count
        self.spacing = spacing_m if spacing_m >= length_m else length_m
        self.x_start = None

    def velocity(self, t_s: float, x_m: float) -> float:
        """Gust speed along inertial +y (m/s) at time t for an aircraft at runway distance x."""
        if self.count <= 0 or self.t0 < 0.0 or t_s < self.t0:
            return 0.0
        if self.x_start is None:
            self.x_start = x_m
        s = x_m - self.x_start
        k = int(s // self.spacing)
        if k >= self.count:
            return 0.0
        s -= k * self.spacing
        if s > self.length:
            return 0.0
        return 0.5 * self.ude * (1.0 - math.cos(2.0 * math.pi * s / self.length))


class ThrustSchedule:
    """Total thrust of both engines, N (Figure 5.1)."""

    __slots__ = ("t0", "t_cut", "ramp")

    def __init__(self, thrust0_n: float, t_cut_s: float, ramp_s: float = 1.0) -> None:
        self.t0 = thrust0_n
        self.t_cut = t_cut_s
        self.ramp = ramp_s

    def thrust(self, t_s: float) -> float:
        """Thrust at time t, N; a negative ``t_cut`` keeps it constant."""
        if self.t_cut < 0.0 or t_s <= self.t_cut:
            return self.t0
        f = 1.0 - (t_s - self.t_cut) / self.ramp
        return self.t0 * f if f > 0.0 else 0.0
