"""Steering-failure detection of the roll-out app (seed 001): the actuator model against
STEER_POS.

A fixed-point model of the steering actuator ``H_steer = 2700/((s+20)(s+135))`` of section 3.1
(Tustin at 1 kHz, designed at design time: ``coefficients.STEER_MODEL``) runs on the command;
the measured angle is compared with it (angles in STEER_CMD / STEER_POS counts, 1e-4 rad).
"""

from __future__ import annotations

from fsw.coefficients import Cascade
from fsw.filters import RateLimiter, SosCascade
from fsw.apps.rollout.heading import ANGLE_LSB_RAD

BASE_HZ = 1000


class SteeringMonitor:
    """Detects a steering actuator that does not follow its command (integer step).

    ``step(cmd, meas, valid) -> failed``: the actuator model runs on ``cmd`` (angle counts):
    ``H_steer`` followed by the actuator's slew limit and travel (``STR_RATE``, ``STR_SAT``: the
    actuator's specification, Figure 4.18), as the real one lags a large or fast command;
    an up/down counter (up one per tick with ``|model - meas| > tol``, down one otherwise, never
    below zero) latches ``failed`` at ``n``. Up/down rather than consecutive ticks: the heading
    command moves in 100 Hz steps, and a castoring wheel's residual crosses the tolerance
    now and then while it is clearly not following (a consecutive count restarts each time).
    """

    __slots__ = ("model", "slew", "tol", "n", "count", "failed", "resid", "_shift")

    def __init__(self, model: Cascade, tol_rad: float, time_s: float, rate_rad_s: float,
                 max_rad: float) -> None:
        """``model``: H_steer from command counts to angle counts (generated,
        ``coefficients.STEER_MODEL``)."""
        self.model = SosCascade(model)
        self.slew = RateLimiter(1.0, 1.0 / BASE_HZ, -1, 1)
        self.count = 0
        self.failed = 0
        self.resid = 0
        self._shift = self.model.table.out_frac
        self.configure(tol_rad, time_s, rate_rad_s, max_rad)

    def configure(self, tol_rad: float, time_s: float, rate_rad_s: float, max_rad: float) -> None:
        """New tolerance, time and actuator limits between steps; the model's state, the
        up/down counter and the latched failure are kept."""
        top = round(max_rad / ANGLE_LSB_RAD)
        self.slew.configure(rate_rad_s / ANGLE_LSB_RAD, 1.0 / BASE_HZ, -top, top)
        self.tol = max(1, round(tol_rad / ANGLE_LSB_RAD))
        self.n = max(1, round(time_s * BASE_HZ))

    def step(self, cmd: int, meas: int, valid: int) -> int:
        sh = self._shift
        pred = self.slew.step((self.model.step(cmd) + (1 << (sh - 1))) >> sh)
        r = pred - meas
        self.resid = r
        if valid and (r > self.tol or r < -self.tol):
            self.count += 1
            if self.count >= self.n:
                self.failed = 1
        elif self.count:
            self.count -= 1
        return self.failed
