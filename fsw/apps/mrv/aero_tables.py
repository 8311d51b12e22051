"""The generated trim tables (Tables 5-1, 5-2 and derived fields, ``coefficients.py``) as 50
bilinear lookups on one shared (total alpha, aero roll) grid: 2-D linear interpolation
(document section 5) by :class:`fsw.lookup.Bilinear`.

:meth:`AeroTables.locate` places the flow condition once per tick (total angle of attack aT
and aerodynamic roll phia, both BAM32); :meth:`AeroTables.read` then interpolates field ``k``
(``coefficients.I_<FIELD>``) at that point, in its own format ``2**-EXPONENTS[k]``
(:attr:`AeroTables.frac`). Grid: aT rows every 2**24 BAM32 (1.40625 deg), 17 rows, clamped
beyond 22.5 deg (counted in :attr:`clamp_count`); phia 64 columns every 2**26 BAM32, periodic.

Error bound: each read is within 0.5 LSB of the field (``fsw.lookup``) of the exact bilinear
interpolation of the stored integers; the float reference (``tools.mrv.reference.TableLookup``)
interpolates the same integers in float, so the two agree within 0.5 LSB plus float rounding
(proved in ``tests/fsw/apps/mrv/test_laws.py``).

Scaling and overflow: the stored values are 24-bit (2^22 <= max |q| < 2^23, tools/mrv/tables.py);
an interpolated value is a convex combination of them, so it fits its field's 32-bit word.
"""

from __future__ import annotations

from fsw.apps.mrv import coefficients as C
from fsw.fixedpoint import QFormat
from fsw.lookup import Axis, Bilinear, PeriodicAxis

ALPHA_T_SHIFT = 24     #: BAM32 counts per aT row = 2**24 (256 BAM16 = 1.40625 deg)
PHI_A_SHIFT = 26       #: BAM32 counts per phia column = 2**26 (1024 BAM16 = 5.625 deg)


class AeroTables:
    """All fields of ``coefficients`` on shared axes; ``locate`` then ``read(k)``."""

    __slots__ = ("ax", "ay", "fields", "frac")

    def __init__(self, module=C) -> None:
        if module.ALPHA_T_STEP_BAM16 << 16 != 1 << ALPHA_T_SHIFT or \
                module.PHI_A_STEP_BAM16 << 16 != 1 << PHI_A_SHIFT or \
                (1 << (32 - PHI_A_SHIFT)) != module.N_PHI_A:
            raise ValueError("coefficient grid does not match the lookup axes")
        self.ax = Axis(0, ALPHA_T_SHIFT, module.N_ALPHA_T)
        self.ay = PeriodicAxis(0, PHI_A_SHIFT)
        self.frac = tuple(module.EXPONENTS)
        self.fields = tuple(Bilinear(module.DATA[k], self.ax, self.ay, QFormat(32, e))
                            for k, e in enumerate(module.EXPONENTS))

    def locate(self, alpha_t_bam: int, phi_a_bam: int) -> None:
        """Place the flow condition (BAM32 angles) for the following reads."""
        self.ax.locate(alpha_t_bam)
        self.ay.locate(phi_a_bam)

    def read(self, k: int) -> int:
        """Field ``k`` at the located point, ``2**-frac[k]`` per count."""
        return self.fields[k].read()

    @property
    def clamp_count(self) -> int:
        """Total-alpha inputs beyond the grid (22.5 deg), since init."""
        return self.ax.clamps
