"""Flow and attitude angles of the seed 003 laws from the INS outputs, by CORDIC vectoring
(:class:`fsw.cordic.Vectoring`): no sin, cos or division.

* :meth:`FlowAngles.locate_flow` (fast loop): aerodynamic roll ``phia = atan2(v, w)`` and total
  angle of attack ``aT = atan2(sqrt(v^2 + w^2), u)`` (the tables' coordinates, BAM32), from the
  body velocity (2^-6 ft/s).
* :meth:`FlowAngles.euler` (slow loop): ``phi = atan2(c32, c33)`` (4-13), ``alpha = atan2(w, u)``
  (4-14), ``beta = atan2(v, u)`` (4-15, the cruciform "yaw-plane alpha"), in rad
  (:data:`~fsw.apps.mrv.scales.ANGLE_Q`, 2^-28 rad), signed in (-pi, pi].

BAM32 to rad: ``x = signed(b) * pi * 2**-3`` in ANGLE_Q, i.e. ``signed(b) * PI_Q29 >> 32``
rounded.

Error bound against ``math.atan2``: CORDIC <= 0.823 BAM32 count (1.2e-9 rad), the conversion
0.5 LSB of ANGLE_Q plus |x| 2^-30 relative (PI_Q29): **<= 2 LSB of ANGLE_Q (7.5e-9 rad)** on
the Euler angles; aT from the rounded magnitude (0.5 unit of 2^-6 ft/s over V) adds
<= 2**-7 / V rad. Proved in ``tests/fsw/apps/mrv/test_laws.py``.

Scaling and overflow: velocities and direction cosines are 32-bit sensor words; CORDIC handles
any int; outputs are BAM32 (wrap by definition) or within +-pi in ANGLE_Q (range +-8 rad).
"""

from __future__ import annotations

from fsw.apps.mrv.scales import PI_Q29
from fsw.cordic import Vectoring

_HALF = 1 << 31
_TURN = 1 << 32


def bam_to_angle(b: int) -> int:
    """Unsigned BAM32 -> signed rad in ANGLE_Q (2^-28 rad), rounded."""
    if b >= _HALF:
        b -= _TURN
    return (b * PI_Q29 + _HALF) >> 32


class FlowAngles:
    """CORDIC angles of the current INS sample; results in attributes."""

    __slots__ = ("_cordic", "alpha_t_bam", "phi_a_bam", "phi", "alpha", "beta")

    def __init__(self) -> None:
        self._cordic = Vectoring()
        self.alpha_t_bam = 0
        self.phi_a_bam = 0
        self.phi = 0
        self.alpha = 0
        self.beta = 0

    def locate_flow(self, u: int, v: int, w: int) -> None:
        """(aT, phia) BAM32 from the body velocity (any common scale)."""
        c = self._cordic
        self.phi_a_bam = c.step(v, w)
        self.alpha_t_bam = c.step(c.mag, u)

    def euler(self, u: int, v: int, w: int, c32: int, c33: int) -> None:
        """phi, alpha, beta (ANGLE_Q) from (4-13..4-15)."""
        c = self._cordic
        self.phi = bam_to_angle(c.step(c32, c33))
        self.alpha = bam_to_angle(c.step(w, u))
        self.beta = bam_to_angle(c.step(v, u))
