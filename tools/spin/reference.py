"""Float reference autopilots of seed 002: the four laws of :mod:`fsw.apps.spin.laws` in float64.

The same equations, frames and sign set (see the docstring of :mod:`fsw.apps.spin.laws`), the
real gains of a :class:`tools.spin.gains.Gains`, no rounding. Units: accelerations and
commands in G, rates in rad/s, ``sn``/``cs`` the sine and cosine of the roll angle, fins in
rad. ``step`` writes the body fin commands into ``dp``, ``dy``. The back-to-back tests feed
them the real values of the fixed-point laws' integer inputs.
"""

from __future__ import annotations

import math

from tools.spin.gains import Gains


def _sat(x: float, m: float) -> float:
    return m if x > m else (-m if x < -m else x)


class _RefLaw:
    def __init__(self, g: Gains, fin_max_rad: float, dt_s: float = 1e-3) -> None:
        self.g = g
        self.fin_max = fin_max_rad
        self.dt = dt_s
        self.dp = 0.0
        self.dy = 0.0
        self.xp = 0.0
        self.xy = 0.0


class TwoLoopBodyRef(_RefLaw):
    """2B: command resolved into body axes, two-loop on body measurements."""

    def step(self, ay, az, q, r, ayc, azc, sn, cs) -> None:
        g = self.g
        ycb, zcb = cs * ayc + sn * azc, cs * azc - sn * ayc
        ez, ey = g.K_SS2 * zcb - az, ay - g.K_SS2 * ycb
        self.dp = _sat(g.K_A * ez + g.K_q2 * q, self.fin_max)
        self.dy = _sat(g.K_A * ey + g.K_q2 * r, self.fin_max)


class TwoLoopStabilizedRef(_RefLaw):
    """2R: measurements rotated into the stabilized frame, fins rotated back."""

    def step(self, ay, az, q, r, ayc, azc, sn, cs) -> None:
        g = self.g
        ayh, azh = cs * ay - sn * az, sn * ay + cs * az
        qh, rh = cs * q - sn * r, sn * q + cs * r
        ph = g.K_A * (g.K_SS2 * azc - azh) + g.K_q2 * qh
        yh = g.K_A * (ayh - g.K_SS2 * ayc) + g.K_q2 * rh
        self.dp = _sat(cs * ph + sn * yh, self.fin_max)
        self.dy = _sat(cs * yh - sn * ph, self.fin_max)


class ThreeLoopBodyRef(_RefLaw):
    """3B: body-axis integrators of the body-axis errors."""

    def step(self, ay, az, q, r, ayc, azc, sn, cs) -> None:
        g, T = self.g, self.dt
        ycb, zcb = cs * ayc + sn * azc, cs * azc - sn * ayc
        ez, ey = g.K_SS3 * zcb - az, ay - g.K_SS3 * ycb
        self.xp = _sat(self.xp + g.K_IA * T * ez + g.K_theta * T * q, self.fin_max)
        self.xy = _sat(self.xy + g.K_IA * T * ey + g.K_theta * T * r, self.fin_max)
        self.dp = _sat(self.xp + g.K_q3 * q, self.fin_max)
        self.dy = _sat(self.xy + g.K_q3 * r, self.fin_max)


class ThreeLoopStabilizedRef(_RefLaw):
    """3R: stabilized-frame integrators; fins rotated back to body axes."""

    def step(self, ay, az, q, r, ayc, azc, sn, cs) -> None:
        g, T = self.g, self.dt
        ayh, azh = cs * ay - sn * az, sn * ay + cs * az
        qh, rh = cs * q - sn * r, sn * q + cs * r
        ez, ey = g.K_SS3 * azc - azh, ayh - g.K_SS3 * ayc
        self.xp = _sat(self.xp + g.K_IA * T * ez + g.K_theta * T * qh, self.fin_max)
        self.xy = _sat(self.xy + g.K_IA * T * ey + g.K_theta * T * rh, self.fin_max)
        size = math.hypot(self.xp, self.xy)
        if size > self.fin_max:  # anti-windup by magnitude (fsw.apps.spin.laws.ThreeLoopStabilized)
            self.xp, self.xy = self.xp * self.fin_max / size, self.xy * self.fin_max / size
        ph, yh = self.xp + g.K_q3 * qh, self.xy + g.K_q3 * rh
        self.dp = _sat(cs * ph + sn * yh, self.fin_max)
        self.dy = _sat(cs * yh - sn * ph, self.fin_max)


REFERENCES = {"2B": TwoLoopBodyRef, "2R": TwoLoopStabilizedRef, "3B": ThreeLoopBodyRef, "3R": ThreeLoopStabilizedRef}
