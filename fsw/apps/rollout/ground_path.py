"""Ground-path controller (section 4.2): centre-line offset to heading command, at 100 Hz.

``C_y = (4/34)(s+0.68)/(s+3)`` rad per m (the printed 172 is corrected in
:mod:`tools.rollout.design`), Tustin at 100 Hz, as a one-section
:class:`fsw.filters.SosCascade` on the offset error ``y_ref - y`` (``y_ref = 0``, the
centre line). The heading command is clamped to ``+-psi_limit`` (1 deg by default): section
4.2 shows that heading demands above about 1 deg at more than 3 rad/s saturate the rate
limits of rudder and steering.

Scales: offset in :data:`OFFSET_LSB_M` per count (``INS_NAV.Y``, |y| <= 32.767 m), heading
command in :data:`fsw.apps.rollout.heading.PSI_FINE_LSB_RAD` counts (the heading controllers' input
format, 1/256 of an INS count), rounded to nearest: in INS counts the slowly moving command
changed one count at a time at irregular intervals, a staircase the heading controllers'
high-frequency gain turned into a 50 Hz rudder dither.
"""

from __future__ import annotations

import math

from fsw.coefficients import Cascade
from fsw.filters import SosCascade
from fsw.apps.rollout.heading import PSI_FINE_LSB_RAD

OFFSET_LSB_M = 1e-3           #: INS_NAV.Y, m per count
OFFSET_RANGE_M = 32.768       #: int16 range of INS_NAV.Y


class GroundPath:
    """``step(y) -> psi_cmd`` (counts); ``psi_cmd`` also kept as an attribute."""

    __slots__ = ("cascade", "rsh", "half", "lim", "psi_cmd", "limit_count")

    def __init__(self, table: Cascade, psi_limit_rad: float = math.radians(1.0)) -> None:
        """``table``: offset-error counts to heading counts (PSI_FINE), for ``|e| <=
        OFFSET_RANGE_M`` (generated, ``coefficients.GROUND_PATH``)."""
        self.cascade = SosCascade(table)
        self.rsh = table.out_frac
        self.half = 1 << (self.rsh - 1)
        self.psi_cmd = 0
        self.limit_count = 0
        self.configure(psi_limit_rad)

    def configure(self, psi_limit_rad: float) -> None:
        """New heading-command limit between steps; the filter state is kept."""
        if not 0 < psi_limit_rad < 1.0:
            raise ValueError(f"heading-command limit {psi_limit_rad} rad is out of (0, 1)")
        self.lim = round(psi_limit_rad / PSI_FINE_LSB_RAD)

    def reset(self) -> None:
        self.cascade.reset()
        self.psi_cmd = 0

    def step(self, y: int) -> int:
        u = (self.cascade.step(-y) + self.half) >> self.rsh
        if u > self.lim:
            u = self.lim
            self.limit_count += 1
        elif u < -self.lim:
            u = -self.lim
            self.limit_count += 1
        self.psi_cmd = u
        return u
