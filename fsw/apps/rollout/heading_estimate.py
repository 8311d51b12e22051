"""1 kHz heading signals from 100 Hz sources: the heading estimate (:class:`HeadingEstimator`)
and the heading command (:class:`CommandRamp`).

The estimate propagates the INS heading with the INS yaw rate and corrects it towards each new
INS heading (a complementary filter, integer only).

The heading controllers run at 1 kHz (Table 4.1) on an INS that reports every 10 ms; holding
the last INS heading makes a staircase, and the controllers' high-frequency gain turns every
step into a command kick (see :mod:`fsw.apps.rollout.heading`). Between samples the estimate moves
with the measured yaw rate; at each sample it moves ``2**-GAIN_SHIFT`` of the way to the new
INS heading. From true heading to estimate the transfer is 1 while the rate is right (the rate
path carries the dynamics, the correction only removes drift), so the loop gains no lag; an
INS heading's rounding (half a count) now reaches the controllers spread over
``2**GAIN_SHIFT`` samples instead of at once, and a yaw-rate bias b leaves a steady error of
``2**GAIN_SHIFT * b * 10 ms`` (under 1e-5 rad for the INS's 1e-4 rad/s count).

Scaling and overflow behaviour: input heading :data:`fsw.apps.rollout.heading.HEADING_LSB_RAD` per
count and yaw rate ``RATE_LSB_RAD_S`` per count (``INS_NAV.PSI``, ``INS_NAV.R``); state in
PSI_FINE counts with ``ACC_BITS`` more fraction bits; output PSI_FINE counts, rounded to
nearest. The per-tick rate increment ``r * dt`` is the precomputed integer ``rate_k`` (the
exact 0.256 PSI_FINE counts per rate count per ms, times 2**ACC_BITS, rounded: relative error
1.3e-5). No wrap at +-pi: a runway heading stays far from it; the state saturates at +-pi.
"""

from __future__ import annotations

import math

from fsw.apps.rollout.heading import HEADING_LSB_RAD, PSI_FINE_BITS

RATE_LSB_RAD_S = 1e-4   #: INS_NAV.R count
ACC_BITS = 16           #: state fraction bits below a PSI_FINE count
GAIN_SHIFT = 3          #: correction gain 1/8 per INS sample (time constant 80 ms)


class HeadingEstimator:
    """``step(psi, r, fresh) -> psi_fine``; ``reset()`` forgets the heading (INS lost)."""

    __slots__ = ("rate_k", "acc", "valid", "psi_fine", "_in_shift", "_half", "_lim")

    def __init__(self, dt_s: float) -> None:
        fine_per_rate = RATE_LSB_RAD_S * dt_s / (HEADING_LSB_RAD / (1 << PSI_FINE_BITS))
        self.rate_k = round(fine_per_rate * (1 << ACC_BITS))
        self._in_shift = PSI_FINE_BITS + ACC_BITS
        self._half = 1 << (ACC_BITS - 1)
        self._lim = round(3.14159265 / (HEADING_LSB_RAD / (1 << PSI_FINE_BITS))) << ACC_BITS
        self.acc = 0
        self.valid = 0
        self.psi_fine = 0

    def reset(self) -> None:
        self.acc = 0
        self.valid = 0
        self.psi_fine = 0

    def step(self, psi: int, r: int, fresh: int) -> int:
        """One 1 kHz tick: ``psi``, ``r`` the newest INS counts, ``fresh`` 1 when they arrived
        since the last tick. Returns the heading estimate in PSI_FINE counts."""
        if self.valid:
            self.acc += r * self.rate_k   # predict to this tick with the newest rate
        if fresh:
            target = psi << self._in_shift
            if self.valid:
                innov = target - self.acc
                self.acc += (innov + (1 << (GAIN_SHIFT - 1))) >> GAIN_SHIFT
            else:
                self.acc = target
                self.valid = 1
        if self.acc > self._lim:
            self.acc = self._lim
        elif self.acc < -self._lim:
            self.acc = -self._lim
        self.psi_fine = (self.acc + self._half) >> ACC_BITS
        return self.psi_fine


class CommandRamp:
    """The 100 Hz heading command onto the 1 kHz heading loop as ramps, not steps.

    ``command(psi_cmd)`` at each guidance update and ``step() -> psi_ref`` each 1 kHz tick,
    both in PSI_FINE counts: the reference moves to the new command in ``n`` equal steps (a
    first-order hold one guidance period late, the same 5 ms mean delay as the staircase it
    replaces), so the controllers' high-frequency gain sees no step. The slope is the
    difference times the precomputed ``2**16 / n``, rounded; the last step lands exactly.
    """

    __slots__ = ("n", "k", "value", "target", "slope", "left")

    def __init__(self, n: int) -> None:
        if n < 1:
            raise ValueError("ramp length must be at least one tick")
        self.n = n
        self.k = round((1 << 16) / n)
        self.value = self.target = self.slope = self.left = 0

    def reset(self) -> None:
        self.value = self.target = self.slope = self.left = 0

    def command(self, psi_cmd: int) -> None:
        self.target = psi_cmd
        self.slope = ((self.target - self.value) * self.k + (1 << 15)) >> 16
        self.left = self.n

    def step(self) -> int:
        if self.left:
            self.left -= 1
            self.value = self.target if self.left == 0 else self.value + self.slope
        return self.value


class CommandLag:
    """First-order lag of the 1 kHz heading reference, ``tau`` (0: pass-through).

    The ground-path command moves in steps of its input's resolution (the INS offset count,
    1 mm, times C_y's high-frequency gain 0.118 rad/m: 1.2e-4 rad); ramped over 10 ms, each
    still reached the rudder command as a 5-9 deg spike through the heading controllers'
    derivative action. A lag of ``tau`` spreads it over ~``tau``; inside the ground-path loop it
    costs ``atan(w_c tau)`` of phase at its 1.23 rad/s crossover (3.5 deg at 50 ms; reported
    by ``hil analyze rollout``). Integer step: ``y += (x - y) * k >> 16`` with
    ``k = 2**16 (1 - exp(-dt / tau))`` fixed at init, rounded to nearest; state in the input's
    counts with 16 more fraction bits.
    """

    __slots__ = ("k", "acc", "value")

    def __init__(self, tau_s: float, dt_s: float) -> None:
        self.acc = 0
        self.value = 0
        self.configure(tau_s, dt_s)

    def configure(self, tau_s: float, dt_s: float) -> None:
        """New time constant between steps; the lag's state is kept."""
        if tau_s < 0 or dt_s <= 0:
            raise ValueError("lag time constant must be >= 0 and the tick positive")
        self.k = (1 << 16) if tau_s == 0 else max(1, round((1 << 16) * (1.0 - math.exp(-dt_s / tau_s))))

    def reset(self) -> None:
        self.acc = 0
        self.value = 0

    def step(self, x: int) -> int:
        self.acc += ((x << 16) - self.acc) * self.k >> 16
        self.value = (self.acc + (1 << 15)) >> 16
        return self.value
