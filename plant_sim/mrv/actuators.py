"""The four elevon servos of the seed 003 plant (Table 7-1: second order, deflection and
slew-rate limits).

Each servo is ``d'' = wn^2 (sat(c) - d) - 2 zeta wn d'`` with the command clipped to the
deflection limit, the rate ``d'`` clipped to the slew limit and the angle ``d`` to the
deflection limit (a surface at its stop has no outward rate). Angles in rad, rates in rad/s.

Integration: per step ``dt_s`` the linear part is advanced by its exact zero-order-hold
transition (matrix exponential computed once), then the rate (and the step's travel,
rate x dt) and position clips are applied;
so the unlimited response is exact for a command held over the step, and the limits act with
a resolution of one step (1 ms: 0.2 deg of travel at 200 deg/s).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg


class ElevonServos:
    """Four identical servos (right, left, top, bottom), stepped together.

    ``saturated[i]`` is True after a step in which servo i's command exceeded the deflection
    limit or the surface was held at its stop.
    """

    __slots__ = ("_phi", "_gam", "_step_rad", "limit_rad", "rate_rad_s", "angle", "rate",
                 "saturated")

    def __init__(self, wn_hz: float, zeta: float, limit_deg: float, rate_deg_s: float,
                 dt_s: float) -> None:
        wn = 2.0 * math.pi * wn_hz
        a = np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])
        m = np.zeros((3, 3))
        m[:2, :2] = a * dt_s
        m[1, 2] = wn * wn * dt_s
        e = scipy.linalg.expm(m)
        self._phi = tuple(tuple(float(x) for x in row) for row in e[:2, :2])
        self._gam = (float(e[0, 2]), float(e[1, 2]))
        self.limit_rad = math.radians(limit_deg)
        self.rate_rad_s = math.radians(rate_deg_s)
        self._step_rad = self.rate_rad_s * dt_s
        self.angle = [0.0, 0.0, 0.0, 0.0]
        self.rate = [0.0, 0.0, 0.0, 0.0]
        self.saturated = [False, False, False, False]

    def step(self, cmd_rad) -> list[float]:
        """Advance one step with the four commands (rad) held; returns the angles (rad)."""
        (p00, p01), (p10, p11) = self._phi
        g0, g1 = self._gam
        lim, rlim = self.limit_rad, self.rate_rad_s
        for i in range(4):
            raw = cmd_rad[i]
            c = min(max(raw, -lim), lim)
            sat = c != raw
            d, dd = self.angle[i], self.rate[i]
            d_new = p00 * d + p01 * dd + g0 * c
            dd_new = p10 * d + p11 * dd + g1 * c
            dd_new = min(max(dd_new, -rlim), rlim)
            d_new = d + min(max(d_new - d, -self._step_rad), self._step_rad)
            if d_new > lim:
                d_new, sat = lim, True
                dd_new = min(dd_new, 0.0)
            elif d_new < -lim:
                d_new, sat = -lim, True
                dd_new = max(dd_new, 0.0)
            self.angle[i] = d_new
            self.rate[i] = dd_new
            self.saturated[i] = sat
        return self.angle
