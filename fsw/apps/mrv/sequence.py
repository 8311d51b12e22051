"""The manoeuvre sequence of section 7 as a flight program of the app: after level flight,
"a 90 deg roll command is executed followed by a -45 deg roll command. The vehicle is then
commanded to execute a +10 deg sideslip command followed by a -15 deg command", and the
slow 360 deg roll during the pull-up (Figure 7-17).

Kinds: 0 none (phi_c = beta_c = 0 throughout), 1 rolls (phi_c 90, -45, 0 deg at t0, t0 + dt,
t0 + 2 dt), 2 sideslips (beta_c +10, -15 deg at t0, t0 + dt, released to the guidance at
t0 + 2 dt), 3 both (rolls from t0, sideslips from t0 + 3 dt: the full entry's programme),
4 slow roll (phi_c ramps at ``roll_rate`` from the start of GUIDE through one turn). As the
float reference's entry (``tools.mrv.sim.run_entry``): beta_c is commanded to 0 in the
pull-out (before t0), then comes from the guidance (the lift keeps pointing up through a
roll) except while a sideslip is commanded; in the slow roll it comes from the guidance
throughout. Times in base ticks from boot. Commands in ANGLE_Q (2^-28 rad), written into the
controller.
"""

from __future__ import annotations

import math

from fsw.apps.mrv.scales import ANGLE_Q, TWO_PI_Q28

NONE, ROLLS, SIDESLIPS, BOTH, SLOW_ROLL = 0, 1, 2, 3, 4
ROLL_STEPS_DEG = (90.0, -45.0, 0.0)       #: section 7
SIDESLIP_STEPS_DEG = (10.0, -15.0)        #: section 7 (then released to the guidance)
_PI = TWO_PI_Q28 >> 1


class ManoeuvreSequence:
    """``step(tick, guide_tick, ctrl)`` sets ctrl.phi_cmd, beta_cmd, beta_from_cmd."""

    __slots__ = ("kind", "t0", "dt", "rate", "_roll", "_slip")

    def __init__(self, kind: int = NONE, t0_ticks: int = 0, dt_ticks: int = 1,
                 roll_rate_deg_s: float = 0.0, base_hz: int = 1000) -> None:
        self._roll = tuple(ANGLE_Q.from_float(math.radians(d)) for d in ROLL_STEPS_DEG)
        self._slip = tuple(ANGLE_Q.from_float(math.radians(d)) for d in SIDESLIP_STEPS_DEG)
        self.kind = kind
        self.t0 = self.dt = self.rate = 0
        self.configure(kind, t0_ticks, dt_ticks, roll_rate_deg_s, base_hz)

    def configure(self, kind: int, t0_ticks: int, dt_ticks: int, roll_rate_deg_s: float,
                  base_hz: int = 1000) -> None:
        """Kind, start and spacing (ticks), slow-roll rate (deg/s)."""
        self.kind, self.t0, self.dt = kind, t0_ticks, max(1, dt_ticks)
        self.rate = ANGLE_Q.from_float(math.radians(roll_rate_deg_s) / base_hz)  # per tick

    def _stepped(self, tick: int, t0: int, values) -> int:
        if tick < t0:
            return 0
        if tick < t0 + self.dt:
            return values[0]
        if tick < t0 + 2 * self.dt:
            return values[1]
        return values[2]

    def step(self, tick: int, guide_tick: int, ctrl) -> None:
        """Commands at ``tick``; ``guide_tick`` is the tick GUIDE started (-1: not yet)."""
        kind = self.kind
        ctrl.beta_from_cmd = True
        if kind == SLOW_ROLL:
            ctrl.beta_cmd = 0
            if guide_tick < 0:
                ctrl.phi_cmd = 0
                return
            turned = self.rate * (tick - guide_tick)
            if turned > TWO_PI_Q28:
                turned = TWO_PI_Q28
            ctrl.phi_cmd = turned - TWO_PI_Q28 if turned >= _PI else turned
            ctrl.beta_from_cmd = False
            return
        ctrl.phi_cmd = self._stepped(tick, self.t0, self._roll) if kind == ROLLS or kind == BOTH else 0
        ctrl.beta_cmd = 0
        if kind == NONE or tick < self.t0:
            return
        ctrl.beta_from_cmd = False
        if kind == SIDESLIPS or kind == BOTH:
            ts = self.t0 + 3 * self.dt if kind == BOTH else self.t0
            if ts <= tick < ts + 2 * self.dt:
                ctrl.beta_from_cmd = True
                ctrl.beta_cmd = self._slip[0] if tick < ts + self.dt else self._slip[1]
