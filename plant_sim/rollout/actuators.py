"""Rudder and nose-wheel steering actuators of the roll-out plant (section 3.1, Figures 4.18/4.19).

Each actuator is a linear transfer function followed by a rate limiter and a saturation, in
that order, as the Simulink blocks of section 4.1.2 ("the transfer functions of the actuator
with non linear blocks: Rate limiter and Saturation"). Angles in rad, rates in rad/s.

* steering: ``H_steer = 2700 / ((s + 20)(s + 135))`` (section 3.1), unit DC gain;
* rudder: first order ``25 / (s + 25)`` (the unchanged first-order actuator of section 3.1).

The linear part is advanced by its exact zero-order-hold discretization at the tick (matrix
exponential computed once at init), so it is exact for a command held over the tick.

Faults (from ``fail_t_s`` on, -1 never): the rudder sticks at the angle it has. The steering
either sticks (``"stuck"``) or castors freely (``"castor"``, the default: a failed hydraulic
steering unit is bypassed and the wheel trails, so the nose tyre gives no side force; the
plant then reports the castor angle, the direction of the nose wheel's ground velocity).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg


def _zoh(a: np.ndarray, b: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a * dt_s
    m[:n, n] = b * dt_s
    e = scipy.linalg.expm(m)
    return e[:n, :n], e[:n, n]


class RateSatActuator:
    """Linear SISO actuator (state space, unit DC gain) with output rate limit and saturation.

    ``a``, ``b``, ``c`` define ``x' = a x + b u``, ``y = c x``; ``rate_rad_s`` and ``max_rad``
    are the rate limit and saturation of the actual angle ``angle`` (rad).
    """

    __slots__ = ("_ad", "_bd", "_c", "_x", "_n", "rate_step", "max_rad", "angle",
                 "fail_t_s", "failed")

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, rate_rad_s: float,
                 max_rad: float, dt_s: float, fail_t_s: float = -1.0) -> None:
        ad, bd = _zoh(np.asarray(a, float), np.asarray(b, float), dt_s)
        self._n = ad.shape[0]
        self._ad = [[float(v) for v in row] for row in ad]
        self._bd = [float(v) for v in bd]
        self._c = [float(v) for v in np.asarray(c, float)]
        self._x = [0.0] * self._n
        self.rate_step = rate_rad_s * dt_s
        self.max_rad = max_rad
        self.angle = 0.0
        self.fail_t_s = fail_t_s
        self.failed = False

    def step(self, t_s: float, cmd_rad: float) -> float:
        """Advance one tick with command ``cmd_rad`` held over it; returns the actual angle."""
        if self.failed or (self.fail_t_s >= 0.0 and t_s >= self.fail_t_s):
            self.failed = True
            return self.angle
        x = self._x
        ad, bd = self._ad, self._bd
        if self._n == 1:
            x[0] = ad[0][0] * x[0] + bd[0] * cmd_rad
            y = self._c[0] * x[0]
        else:
            x0 = ad[0][0] * x[0] + ad[0][1] * x[1] + bd[0] * cmd_rad
            x1 = ad[1][0] * x[0] + ad[1][1] * x[1] + bd[1] * cmd_rad
            x[0] = x0
            x[1] = x1
            y = self._c[0] * x0 + self._c[1] * x1
        d = y - self.angle
        r = self.rate_step
        if d > r:
            d = r
        elif d < -r:
            d = -r
        a = self.angle + d
        m = self.max_rad
        self.angle = m if a > m else (-m if a < -m else a)
        return self.angle


def steering_actuator(rate_rad_s: float, max_rad: float, dt_s: float,
                      fail_t_s: float = -1.0) -> RateSatActuator:
    """Nose-wheel steering, ``H_steer = 2700 / ((s + 20)(s + 135))`` (section 3.1)."""
    # controllable canonical form of 2700 / (s^2 + 155 s + 2700): x = (y, y')
    a = np.array([[0.0, 1.0], [-2700.0, -155.0]])
    b = np.array([0.0, 2700.0])
    return RateSatActuator(a, b, np.array([1.0, 0.0]), rate_rad_s, max_rad, dt_s, fail_t_s)


def rudder_actuator(bandwidth_rad_s: float, rate_rad_s: float, max_rad: float, dt_s: float,
                    fail_t_s: float = -1.0) -> RateSatActuator:
    """Rudder, first order ``w / (s + w)``."""
    w = bandwidth_rad_s
    return RateSatActuator(np.array([[-w]]), np.array([w]), np.array([1.0]), rate_rad_s,
                           max_rad, dt_s, fail_t_s)
