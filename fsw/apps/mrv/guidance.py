"""Altitude-hold guidance of the seed 003 app, 20 Hz: the pull-out to level flight at the
commanded altitude (section 7: 80 kft, |alpha_c| <= 10 deg); the notes' reconstruction of
(4-41..4-43), as the float reference ``tools.mrv.reference.DIReference.guidance``:

    h''_c = wh^2 (h_c - h) - 2 zh wh h'                       (ft/s^2)
    a_d   = -(h''_c + g) + V_h^2 / (R_E + h)                  (vertical aero acceleration)
    a_y = c32 a_d,  a_z = c33 a_d                              (4-42, body axes)
    alpha_c = aoatk_ref + (m a_z / (qbar_eff S) - cfbz_ref) / cfbz_aoatk   (rcfbz_aoatk table)
    beta_c  = aosds_ref + (m a_y / (qbar_eff S) - cfby_ref) / cfby_aosds

then limited: with a sideslip command (``beta_cmd`` given: the document's +10 / -15 deg
manoeuvres, and 0 in the pull-out) alpha_c alone is clipped to the limit and beta_c is the
command; otherwise (slow roll) the total sqrt(alpha_c^2 + beta_c^2) is scaled down to the
limit (CORDIC magnitude, a quotient). Writes ``slow.x_cmd[1:3]``; ``x_cmd[0]`` (phi_c) is
set by the caller. The tables must be located at the current flow condition.

Formats: h 0.5 ft, hdot 2^-4 ft/s, vh 2^-6 ft/s (sensor words), accelerations ACC_Q
(2^-16 ft/s^2), the coefficient demand and the unlimited angles DEMAND_Q (2^-28, 48 bits),
the limited commands ANGLE_Q (2^-28 rad); gains wh^2 (1/s^2) and 2 zh wh (1/s) Q30.

Error bound against the float reference (same tables, same inputs): the accelerations within
2 LSB of ACC_Q, the coefficient demand within 1 LSB + 1e-9 relative, the table roundings
0.5 LSB each. The one larger term is a modelling difference: the flight code multiplies by
the interpolated reciprocal table ``rcfbz_aoatk`` (no run-time division), the float reference
divides by the interpolated ``cfbz_aoatk``; the two differ by the curvature of 1/x across a
cell, up to 2e-4 rad of alpha_c (0.01 deg) at large demands. **|alpha_c, beta_c - float| <=
5e-4 rad** (hypothesis, ``tests/fsw/apps/mrv/test_laws.py``); with the reference's division
replaced by the same reciprocal table the fixed-point error is below 2e-6 rad.

Scaling and overflow: every product of two 32-bit words is exact in a Python int (64 bits
in C); stored signals saturate in their formats.
"""

from __future__ import annotations

import math

from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.aero_tables import AeroTables
from fsw.apps.mrv.quotient import ratio
from fsw.apps.mrv.scales import (ACC_Q, ANGLE_Q, COEF_Q, DCM_IN_FRAC, EARTH_RADIUS_Q1, G_Q16,
                                 H_IN_FRAC, HDOT_IN_FRAC, MASS_FRAC, MASS_SLUG, QBAR_IN_FRAC,
                                 S_FRAC, S_REF_FT2, VEL_IN_FRAC, Word, rescale, sat)
from fsw.apps.mrv.slow_loop import SlowLoop
from fsw.cordic import Vectoring

QBAR_FLOOR_PSF = 200.0          #: as the fast loop (notes section 3)
#: the coefficient demand and the unlimited angles: 48-bit words (int64 in C), COEF_Q / ANGLE_Q
#: fractions, so that a large altitude error at low qbar (125 kft: wh^2 dh ~ 1800 ft/s^2,
#: a demand of ~90) keeps its direction until the total-angle limit
DEMAND_Q = Word(48, 28)
_GF = 30
_A = ANGLE_Q.frac_bits
_M_Q = round(MASS_SLUG * 2**MASS_FRAC)
_S_Q = round(S_REF_FT2 * 2**S_FRAC)
_DEN_UP = MASS_FRAC + ACC_Q.frac_bits - QBAR_IN_FRAC - S_FRAC   # qbar S to the scale of m a
_VH2_UP = 2 * VEL_IN_FRAC - H_IN_FRAC                        # (R + h) to the scale of vh^2


class Guidance:
    """Altitude hold -> (alpha_c, beta_c) in the slow loop's command vector."""

    __slots__ = ("tables", "slow", "_cordic", "_wh2", "_twz", "_h_cmd", "_lim", "_floor",
                 "centrifugal", "a_d", "hdd", "limited")

    def __init__(self, tables: AeroTables, slow: SlowLoop, h_cmd_ft: float = 80_000.0,
                 wh_rad_s: float = 0.2, zh: float = 1.0, alpha_limit_deg: float = 10.0,
                 centrifugal: bool = True) -> None:
        self.tables, self.slow = tables, slow
        self._cordic = Vectoring()
        self._floor = round(QBAR_FLOOR_PSF * 2**QBAR_IN_FRAC)
        self._wh2 = self._twz = self._h_cmd = self._lim = 0
        self.centrifugal = centrifugal
        self.configure(h_cmd_ft, wh_rad_s, zh, alpha_limit_deg)
        self.a_d = 0         # ACC_Q
        self.hdd = 0         # ACC_Q
        self.limited = False

    def configure(self, h_cmd_ft: float, wh_rad_s: float, zh: float,
                  alpha_limit_deg: float) -> None:
        """Commanded altitude (ft), loop frequency (rad/s) and damping, angle limit (deg)."""
        self._h_cmd = round(h_cmd_ft * 2**H_IN_FRAC)
        self._wh2 = round(wh_rad_s * wh_rad_s * 2**_GF)
        self._twz = round(2.0 * zh * wh_rad_s * 2**_GF)
        self._lim = ANGLE_Q.from_float(math.radians(alpha_limit_deg))

    def step(self, h: int, hdot: int, vh: int, c32: int, c33: int, qbar: int,
             beta_cmd: int, beta_from_cmd: bool) -> None:
        """INS/air-data sample -> slow.x_cmd[1], [2] (ANGLE_Q). ``beta_cmd`` (ANGLE_Q) is used
        when ``beta_from_cmd``; otherwise beta_c comes from the guidance."""
        hdd = rescale(self._wh2 * (self._h_cmd - h), _GF + H_IN_FRAC - ACC_Q.frac_bits) \
            - rescale(self._twz * hdot, _GF + HDOT_IN_FRAC - ACC_Q.frac_bits)
        self.hdd = sat(hdd, ACC_Q)
        a_d = -(self.hdd + G_Q16)
        if self.centrifugal:
            a_d += ratio(vh * vh, (EARTH_RADIUS_Q1 + h) << _VH2_UP, ACC_Q.frac_bits)
        a_d = sat(a_d, ACC_Q)
        self.a_d = a_d
        a_y = rescale(c32 * a_d, DCM_IN_FRAC)
        a_z = rescale(c33 * a_d, DCM_IN_FRAC)
        qe = qbar if qbar > self._floor else self._floor
        den = (qe * _S_Q) << _DEN_UP
        cz = sat(ratio(_M_Q * a_z, den, COEF_Q.frac_bits), DEMAND_Q)
        cy = sat(ratio(_M_Q * a_y, den, COEF_Q.frac_bits), DEMAND_Q)
        tb = self.tables
        f = tb.frac
        cq = COEF_Q.frac_bits
        alpha = rescale(tb.read(C.I_AOATK_REF), f[C.I_AOATK_REF] - _A) + rescale(
            (cz - rescale(tb.read(C.I_CFBZ_REF), f[C.I_CFBZ_REF] - cq)) * tb.read(C.I_RCFBZ_AOATK),
            f[C.I_RCFBZ_AOATK] + cq - _A)
        beta = rescale(tb.read(C.I_AOSDS_REF), f[C.I_AOSDS_REF] - _A) + rescale(
            (cy - rescale(tb.read(C.I_CFBY_REF), f[C.I_CFBY_REF] - cq)) * tb.read(C.I_RCFBY_AOSDS),
            f[C.I_RCFBY_AOSDS] + cq - _A)
        alpha = sat(alpha, DEMAND_Q)
        beta = sat(beta, DEMAND_Q)
        lim = self._lim
        xc = self.slow.x_cmd
        if beta_from_cmd:
            self.limited = alpha > lim or alpha < -lim
            xc[1] = lim if alpha > lim else (-lim if alpha < -lim else alpha)
            xc[2] = beta_cmd
            return
        self._cordic.step(beta, alpha)
        total = self._cordic.mag
        self.limited = total > lim
        if self.limited:
            xc[1] = ratio(alpha * lim, total, 0)
            xc[2] = ratio(beta * lim, total, 0)
        else:
            xc[1] = alpha
            xc[2] = beta
