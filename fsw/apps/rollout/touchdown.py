"""Touchdown detection (weight on wheels) of the roll-out app, from the main-wheel speeds.

The brakes must not be armed before the main wheels are on the runway (a braked wheel that
touches down locked skids), and the brake-on time of chapter 5 counts from touchdown. The bench's
plant starts at touchdown, but the flight software cannot know that: it detects touchdown as the
first tick of a run of ``confirm`` consecutive ticks in which either main wheel turns faster
than ``spin`` (counts of WHEEL_SPEED.W_LEFT/W_RIGHT, 0.005 rad/s). A wheel in the air does not
turn (no brake, no engine on it), and at contact the tyre friction spins it up at ~100 rad/s^2,
so with 2 rad/s and 5 ticks the detection lags the contact by ~25 ms; a wheel that touches down
already rolling (section 4.2) is detected at once. Integer only; the latch never clears.
"""

from __future__ import annotations

from fsw.apps.rollout.antiskid import WHEEL_LSB

WOW_SPIN_RAD_S = 2.0     #: main-wheel speed taken as "on the runway", rad/s
WOW_CONFIRM_TICKS = 5    #: consecutive ticks above it


class TouchdownDetector:
    """``step(tick, w_left, w_right, wheels_ok) -> touched``; ``tick_td`` is the touchdown tick (-1 before)."""

    __slots__ = ("spin", "confirm", "run", "first", "tick_td")

    def __init__(self, spin_rad_s: float = WOW_SPIN_RAD_S, confirm_ticks: int = WOW_CONFIRM_TICKS) -> None:
        if spin_rad_s <= 0 or confirm_ticks < 1:
            raise ValueError("touchdown detection needs a positive wheel speed and at least one tick")
        self.spin = round(spin_rad_s / WHEEL_LSB)
        self.confirm = confirm_ticks
        self.run = 0
        self.first = -1
        self.tick_td = -1

    def step(self, tick: int, w_left: int, w_right: int, wheels_ok: int) -> int:
        if self.tick_td >= 0:
            return 1
        if wheels_ok and (w_left >= self.spin or w_right >= self.spin):
            if self.run == 0:
                self.first = tick
            self.run += 1
            if self.run >= self.confirm:
                self.tick_td = self.first
                return 1
        else:
            self.run = 0
        return 0
