"""Brake pressure loops of seed 001 (section 2.3.3) and the brake's static torque map.

Signals and scales (declared once, here):

* measured chamber pressure: :data:`PRESS_LSB_BAR` per count (the 12-bit transducer of
  Table 2.2 / ``BRAKE_PRESS.P_LEFT``), unsigned 0..4095;
* pressure demand and error: the same counts with :data:`PRESS_FRAC` fractional bits;
* spool command: :data:`SPOOL_LSB_M` per count (``VALVE_CMD.XV_LEFT``) with
  :data:`SPOOL_FRAC` fractional bits out of the law; the app rounds it to the wire;
* torque demand: :data:`fsw.apps.rollout.antiskid.TORQUE_Q` (N m, 4 fractional bits).

The controller is ``C = 3e-15 (s+250)(s+100)/s`` m/Pa with its 200 Hz roll-off, Tustin at
1 kHz, as :class:`fsw.integral_cascade.IntegralCascade` (integrator clamped where it
alone holds the spool at its +-0.5 mm travel, Table 4.3: anti-windup). Safe state: spool at the full return travel, which
vents the chamber to the return pressure (5 bar, below the 15 bar zero-torque pressure), so a
released brake cannot lock a wheel.

The static map ``P = P_ztp + T / k`` (section 2.3.1; ``k`` from
:func:`torque_per_pa`) is a multiply by a precomputed
reciprocal and a rounding shift; the demand is clamped to the transducer range.
"""

from __future__ import annotations

import math

from fsw.coefficients import Series
from fsw.apps.rollout.antiskid import TORQUE_Q
from fsw.integral_cascade import IntegralCascade

PRESS_LSB_BAR = 0.05          #: bar per transducer count (12 bit, (210 - 5) bar / 4096)
PRESS_COUNTS = 4096           #: 12-bit transducer
PRESS_FRAC = 8                #: fractional bits of pressure demands and errors (of a count)
SPOOL_LSB_M = 2e-8            #: m per VALVE_CMD.XV_* count (0.02 um)
SPOOL_FRAC = 8                #: fractional bits of the spool command out of the law
VALVE_TRAVEL_M = 0.5e-3       #: Table 4.3 x_v max
PZTP_BAR = 15.0               #: Table 4.3 zero-torque pressure
_MAP_SHIFT = 30


def friction_radius_m(r_ext: float = 0.15, r_int: float = 0.08, n_faces: int = 2) -> float:
    """L_dT = 4/3 (Rext^3 - Rint^3)/(Rext^2 - Rint^2) * Nd of section 2.3.1, m."""
    return 4.0 / 3.0 * (r_ext ** 3 - r_int ** 3) / (r_ext ** 2 - r_int ** 2) * n_faces


def torque_per_pa(friction: float = 0.35, n_pistons: int = 4, r_piston: float = 0.01,
                  r_ext: float = 0.15, r_int: float = 0.08, n_faces: int = 2) -> float:
    """k in N m per Pa above the zero-torque pressure: T = f (P - P_ztp) Np Ap L_dT.

    ``n_faces`` (Nd) is not in Table 4.3. Nd = 2 is the default: it makes k = 2.086e-4 N m/Pa,
    so the 21 bar step of Figure 2.13 is a 438 N m torque step, the 2200 -> 2640 N m of that
    figure; and 4000 N m (Table 4.3's maximum torque) needs 207 bar, just within the 210 bar
    service pressure (Nd = 1 would need 399 bar, which the valve cannot give).
    """
    return friction * n_pistons * math.pi * r_piston ** 2 * friction_radius_m(r_ext, r_int, n_faces)


#: headroom below the transducer's top count (4095 = 204.75 bar): a demand the transducer cannot
#: confirm leaves the loop blind (the reading saturates, the spool opens to the 210 bar supply);
#: 100 counts = 5 bar keeps the demand measurable, at 200 bar = 3860 N m of the 4000 N m
DEMAND_HEADROOM_COUNTS = 100


class TorqueToPressure:
    """``step(t_q4) -> p_q8``: torque demand (TORQUE_Q) to pressure demand (counts, PRESS_FRAC),
    clamped to ``[0, transducer top - DEMAND_HEADROOM_COUNTS]``."""

    __slots__ = ("m", "ztp", "pmax", "k_nm_per_pa")

    def __init__(self, n_faces: int = 2, pztp_bar: float = PZTP_BAR) -> None:
        self.pmax = (PRESS_COUNTS - 1 - DEMAND_HEADROOM_COUNTS) << PRESS_FRAC
        self.configure(n_faces, pztp_bar)

    def configure(self, n_faces: int, pztp_bar: float) -> None:
        """New friction faces and zero-torque pressure between steps (a map, no state)."""
        self.k_nm_per_pa = torque_per_pa(n_faces=n_faces)
        counts_per_nm = 1.0 / (self.k_nm_per_pa * PRESS_LSB_BAR * 1e5)
        self.m = round(counts_per_nm * 2.0 ** (PRESS_FRAC - TORQUE_Q.frac_bits + _MAP_SHIFT))
        self.ztp = round(pztp_bar / PRESS_LSB_BAR * (1 << PRESS_FRAC))

    def step(self, t_q4: int) -> int:
        p = self.ztp + ((t_q4 * self.m + (1 << (_MAP_SHIFT - 1))) >> _MAP_SHIFT)
        if p > self.pmax:
            return self.pmax
        if p < 0:
            return 0
        return p


#: brake fill (pistons travelling to the disks, chamber below P_ztp + FILL_BELOW_BAR): the demand
#: is held at P_ztp + FILL_TARGET_BAR, so the pistons meet the disk stack with the spool nearly
#: closed. Without it the loop opened the spool wide against the full demand while the chamber
#: had no pressure gain, and the contact, which stiffens the chamber within a millisecond,
#: overshot to the 209 bar supply for ~10 ms.
FILL_BELOW_BAR = 2.0
FILL_TARGET_BAR = 5.0


class PressureLoop:
    """One brake's pressure controller: ``step(p_dem_q8, p_meas) -> spool`` (SPOOL_FRAC bits)."""

    __slots__ = ("ctl", "release_cmd", "xv", "fill_below", "fill_dem")

    def __init__(self, table: Series, pztp_bar: float = PZTP_BAR) -> None:
        """``table``: the pressure controller from pressure-error counts (PRESS_FRAC bits) to
        spool counts (SPOOL_FRAC bits), saturating at the valve travel (generated,
        ``coefficients.PRESSURE``)."""
        self.ctl = IntegralCascade(table)
        self.release_cmd = -table.out_max
        self.xv = 0
        self.configure(pztp_bar)

    def configure(self, pztp_bar: float) -> None:
        """New zero-torque pressure (the fill levels) between steps; the controller state is kept."""
        self.fill_below = round((pztp_bar + FILL_BELOW_BAR) / PRESS_LSB_BAR)
        self.fill_dem = round((pztp_bar + FILL_TARGET_BAR) / PRESS_LSB_BAR) << PRESS_FRAC

    def step(self, p_dem_q8: int, p_meas: int) -> int:
        if p_meas < self.fill_below and p_dem_q8 > self.fill_dem:
            p_dem_q8 = self.fill_dem
        self.xv = self.ctl.step(p_dem_q8 - (p_meas << PRESS_FRAC))
        return self.xv

    def release(self) -> int:
        """Safe state: controller reset, spool at the full return travel."""
        self.ctl.reset()
        self.xv = self.release_cmd
        return self.xv


def spool_to_wire(xv: int) -> int:
    """Law spool command (SPOOL_FRAC bits) to VALVE_CMD counts, rounded to nearest."""
    return (xv + (1 << (SPOOL_FRAC - 1))) >> SPOOL_FRAC


