"""Slow loop of the seed 003 dynamic inversion: roll phi, alpha, beta, 100 Hz (document
(4-13..4-40), (7-1)).

Kinematics, exact (4-33..4-37), ``[phi', alpha', beta'] = a(x) + B(x) w`` with

    B = [[1, -c31 c32/Dphi, -c31 c33/Dphi],
         [-u v/Da, 1, -v w/Da],
         [u w/Db, v w/Db, -1]]
    a = [0, (u(fz + c33 g) - w(fx + c31 g))/Da, (u(fy + c32 g) - v(fx + c31 g))/Db]
    Dphi = c32^2 + c33^2, Da = u^2 + w^2, Db = u^2 + v^2

with the aero specific force from the tables ``f = qbar S/m [cfb_ref + sum_j cfb_j (x_j -
x_j_ref)]`` over x = (alpha, beta, dy, dz, dx, dx) (the fast loop's last commanded modes),
inverted (4-38): ``w_c = B^-1 ([x']_des - a)`` by :class:`fsw.mat3.Inverse3` (|B_ij| <= 2,
guard |det B| >= 0.5; det B = -1 at zero angles; a refused inverse keeps the last one, counted).

Desired dynamics, the same wn and zeta on the three axes (4-39/4-40):

* second order (3-18): ``[x']_des = k``, ``k' = -2 zeta wn k + wn^2 (x_c - x)``, advanced as
  the float reference does, ``k+ = ((1 - zeta wn dt) k + wn^2 dt e) / (1 + zeta wn dt)``
  (error held over the 10 ms step; the division by a Newton reciprocal);
* first order (Figure 7-15 option): ``[x']_des = wn / (2 zeta) e`` (the second order's
  low-frequency lag).

``e = x_c - x``, the roll error wrapped into [-pi, pi). wn (RATE_Q, 1/s) by (7-1) reading A,
``W sqrt(qbar / Q_hi)`` clipped to [W sqrt(Q_lo / Q_hi), W] with the break points Q_lo = 1000
and Q_hi = 10,000 psf and W = 3 sqrt(10) (3 below 1000 psf, 9.487 above 10,000 psf; W, Q_lo
and Q_hi are parameters), or held constant (Figure 7-16); the square root by ``math.isqrt``
(integer).

Error bound against ``tools.mrv.reference.DIReference.slow`` (same tables, same commands and
modes): B within 1 LSB of BMAT_Q, a within 1 LSB of RATE_Q plus the table roundings (0.5 LSB
of each field times |x_j - x_j_ref| <= 0.8 rad); the desired-dynamics state within 2 LSB per
step of RATE_Q: **|w_c - w_c_float| <= 2e-6 rad/s** (6e-7 measured) over the envelope (hypothesis,
``tests/fsw/apps/mrv/test_laws.py``).

Scaling and overflow: velocities are 2^-6 ft/s sensor words (|V| < 2^25 counts), their
squares < 2^51 and the numerators < 2^75 (exact ints; a C port uses 128-bit intermediates
or rescales V to 2^-2 ft/s). Every stored signal saturates in its 32-bit format; the
desired-dynamics state k in RATE_Q (+-128 rad/s).
"""

from __future__ import annotations

import math

from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.aero_tables import AeroTables
from fsw.apps.mrv.fast_loop import FastLoop
from fsw.apps.mrv.flow import FlowAngles
from fsw.apps.mrv.quotient import ratio
from fsw.apps.mrv.scales import (ACC_Q, ANGLE_Q, BINV_Q, BMAT_Q, COEF_Q, DCM_IN_FRAC, G_Q16,
                                 GAIN_FRAC, MASS_SLUG, QBAR_IN_FRAC, RATE_Q, S_OVER_M_FRAC,
                                 S_REF_FT2, TWO_PI_Q28, VEL_IN_FRAC, rescale, sat)
from fsw.mat3 import Inverse3
from fsw.recip import recip

WN_MAX_RAD_S = 3.0 * math.sqrt(10.0)    #: (7-1) reading A: 3 sqrt(10) above 10,000 psf
WN_QBAR_LO_PSF = 1000.0                  #: (7-1) reading A: wn constant (W / sqrt(10)) below
WN_QBAR_HI_PSF = 10_000.0                #: and constant (W) above
B_ENTRY_MAX = 2.0
B_COND_MAX = 288.0                       #: guard: |det B| >= 18 * 8 / 288 = 0.5
SCHEDULED, CONSTANT = 0, 1               #: wn modes
_THREE = (0, 1, 2)
_SIX = (0, 1, 2, 3, 4, 5)
_ONE_G = 1 << GAIN_FRAC
_A = ANGLE_Q.frac_bits
_R = RATE_Q.frac_bits
_PI = TWO_PI_Q28 >> 1
_SM_Q = round(S_REF_FT2 / MASS_SLUG * 2**S_OVER_M_FRAC)
_F_SHIFT = QBAR_IN_FRAC + S_OVER_M_FRAC + COEF_Q.frac_bits - ACC_Q.frac_bits
_G_SHIFT = DCM_IN_FRAC                   # c3j (Q14) * g (Q16) -> Q16
_NUM_FRAC = VEL_IN_FRAC + ACC_Q.frac_bits        # u (f + c g): Q22
_DEN_UP = _NUM_FRAC - 2 * VEL_IN_FRAC            # Da (Q12) to the numerator's scale
#: sqrt(qbar_raw) * 2**20 * _wn_k >> 55 = W sqrt(qbar / Q_hi) in RATE_Q (qbar_raw at 2^-3 psf),
#: _wn_k = W sqrt(2^-3 / Q_hi) 2^35 < 2^36 (W <= 30 rad/s, Q_hi >= 100 psf): a product < 2^72
_WN_ROOT_UP = 40
_WN_SHIFT = 20 + 35 - _R


class SlowLoop:
    """Exact-kinematics inversion with the desired dynamics; writes the fast loop's w_cmd."""

    __slots__ = ("tables", "flow", "fast", "inv", "order", "wn_mode", "wn", "_wn_const",
                 "_wn_lo", "_wn_hi", "_wn_k", "_zeta_dt", "_dt", "_inv_2zeta", "x_cmd", "k", "xdot_des",
                 "a", "f", "_xr", "_xs", "_fder", "_fder_shift", "_xref_shift", "_fref_shift")

    def __init__(self, tables: AeroTables, flow: FlowAngles, fast: FastLoop,
                 dt_s: float = 0.01, zeta: float = 1.0, order: int = 2,
                 wn_mode: int = SCHEDULED, wn_const_rad_s: float = 3.0) -> None:
        self.tables, self.flow, self.fast = tables, flow, fast
        self.inv = Inverse3(B_ENTRY_MAX, B_COND_MAX, BMAT_Q, BINV_Q)
        self._wn_hi = self._wn_lo = self._wn_k = 0
        self._dt = round(dt_s * 2**GAIN_FRAC)
        self.order = order
        self.wn_mode = wn_mode
        self._wn_const = 0
        self._zeta_dt = 0
        self._inv_2zeta = 0
        self.configure(zeta, order, wn_mode, wn_const_rad_s)
        f = tables.frac
        names = ("aoatk", "aosds", "daatk", "dasds", "ddatk", "ddsds")
        xref = (C.I_AOATK_REF, C.I_AOSDS_REF, C.I_DAATK_REF, C.I_DASDS_REF, C.I_DDATK_REF,
                C.I_DDSDS_REF)
        self._xr = xref
        self._xref_shift = tuple(f[k] - _A for k in xref)
        self._fder = tuple(tuple(getattr(C, f"I_CFB{ax}_{n.upper()}") for n in names)
                           for ax in "XYZ")
        self._fder_shift = tuple(tuple(f[k] for k in row) for row in self._fder)
        self._fref_shift = tuple(f[k] - COEF_Q.frac_bits for k in (C.I_CFBX_REF, C.I_CFBY_REF,
                                                                     C.I_CFBZ_REF))
        self.x_cmd = [0, 0, 0]      # ANGLE_Q: phi_c, alpha_c, beta_c
        self.k = [0, 0, 0]          # RATE_Q: second-order desired-dynamics state
        self.xdot_des = [0, 0, 0]   # RATE_Q
        self.a = [0, 0, 0]          # RATE_Q: a(x)
        self.f = [0, 0, 0]          # ACC_Q: aero specific force from the tables
        self._xs = [0, 0, 0, 0, 0, 0]
        self.wn = self._wn_lo

    def configure(self, zeta: float, order: int, wn_mode: int, wn_const_rad_s: float,
                  wn_max_rad_s: float = WN_MAX_RAD_S, qbar_lo_psf: float = WN_QBAR_LO_PSF,
                  qbar_hi_psf: float = WN_QBAR_HI_PSF) -> None:
        """Damping, order (1 or 2), wn mode, the constant wn, the schedule's top W (rad/s) and
        break points Q_lo < Q_hi (psf): ``W sqrt(qbar / Q_hi)`` clipped to
        [W sqrt(Q_lo / Q_hi), W], (7-1) reading A; state kept."""
        if order not in (1, 2) or wn_mode not in (SCHEDULED, CONSTANT):
            raise ValueError(f"order must be 1 or 2 and wn_mode 0 or 1, got {order}, {wn_mode}")
        if not 0.0 < qbar_lo_psf < qbar_hi_psf:
            raise ValueError(f"the wn break points must be 0 < Q_lo < Q_hi, got {qbar_lo_psf:g}, {qbar_hi_psf:g} psf")
        self.order, self.wn_mode = order, wn_mode
        self._wn_hi = RATE_Q.from_float(wn_max_rad_s)
        self._wn_lo = RATE_Q.from_float(wn_max_rad_s / math.sqrt(qbar_hi_psf / qbar_lo_psf))
        self._wn_k = round(wn_max_rad_s * (math.sqrt(2.0**-QBAR_IN_FRAC / qbar_hi_psf) * 2**35))
        self._wn_const = RATE_Q.from_float(wn_const_rad_s)
        self._zeta_dt = round(zeta * self._dt)                      # GAIN_FRAC
        self._inv_2zeta = round(2**GAIN_FRAC / (2.0 * zeta))        # GAIN_FRAC

    @property
    def inv_refusals(self) -> int:
        """B inversions refused by the guard (last good inverse kept)."""
        return self.inv.refusals

    def reset(self) -> None:
        """Desired-dynamics state to zero (on entering GUIDE)."""
        k = self.k
        k[0] = 0
        k[1] = 0
        k[2] = 0

    def schedule(self, qbar: int) -> int:
        """wn (RATE_Q) from qbar (2^-3 psf) by (7-1) reading A (:meth:`configure`), or the
        constant."""
        if self.wn_mode == CONSTANT:
            return self._wn_const
        q = qbar if qbar > 0 else 0
        root = (math.isqrt(q << (_WN_ROOT_UP + 2)) + 1) >> 1      # round(sqrt(q) 2^20)
        wn = rescale(root * self._wn_k, _WN_SHIFT)
        if wn < self._wn_lo:
            return self._wn_lo
        if wn > self._wn_hi:
            return self._wn_hi
        return wn

    def step(self, u: int, v: int, w: int, c31: int, c32: int, c33: int, qbar: int) -> None:
        """INS sample (2^-6 ft/s, 2^-14) and qbar (2^-3 psf) -> fast.w_cmd (RATE_Q)."""
        fl = self.flow
        fl.euler(u, v, w, c32, c33)
        xc = self.x_cmd
        e0 = xc[0] - fl.phi
        if e0 >= _PI:
            e0 -= TWO_PI_Q28
        elif e0 < -_PI:
            e0 += TWO_PI_Q28
        e1 = xc[1] - fl.alpha
        e2 = xc[2] - fl.beta
        wn = self.schedule(qbar)
        self.wn = wn
        xd = self.xdot_des
        if self.order == 2:
            ak = rescale(self._zeta_dt * wn, _R)                        # GAIN_FRAC
            g = rescale(wn * wn * self._dt, _R + GAIN_FRAC)            # wn^2 dt, RATE_Q
            rr = recip(_ONE_G + ak, 2 * GAIN_FRAC)                      # GAIN_FRAC
            one_m = _ONE_G - ak
            k = self.k
            up = GAIN_FRAC - _A                                          # wn^2 dt e to Q54
            k[0] = sat(rescale((one_m * k[0] + ((g * e0) << up)) * rr, 2 * GAIN_FRAC), RATE_Q)
            k[1] = sat(rescale((one_m * k[1] + ((g * e1) << up)) * rr, 2 * GAIN_FRAC), RATE_Q)
            k[2] = sat(rescale((one_m * k[2] + ((g * e2) << up)) * rr, 2 * GAIN_FRAC), RATE_Q)
            xd[0] = k[0]
            xd[1] = k[1]
            xd[2] = k[2]
        else:
            w0 = rescale(wn * self._inv_2zeta, GAIN_FRAC)              # RATE_Q
            xd[0] = sat(rescale(w0 * e0, _A), RATE_Q)
            xd[1] = sat(rescale(w0 * e1, _A), RATE_Q)
            xd[2] = sat(rescale(w0 * e2, _A), RATE_Q)
        self._force(qbar)
        f = self.f
        gx = f[0] + rescale(c31 * G_Q16, _G_SHIFT)
        gy = f[1] + rescale(c32 * G_Q16, _G_SHIFT)
        gz = f[2] + rescale(c33 * G_Q16, _G_SHIFT)
        da = u * u + w * w
        db = u * u + v * v
        dphi = c32 * c32 + c33 * c33
        a = self.a
        a[0] = 0
        a[1] = sat(ratio(u * gz - w * gx, da << _DEN_UP, _R), RATE_Q)
        a[2] = sat(ratio(u * gy - v * gx, db << _DEN_UP, _R), RATE_Q)
        bq = BMAT_Q.frac_bits
        b = self.inv.a
        b[0] = 1 << bq
        b[1] = sat(ratio(-c31 * c32, dphi, bq), BMAT_Q)
        b[2] = sat(ratio(-c31 * c33, dphi, bq), BMAT_Q)
        b[3] = sat(ratio(-u * v, da, bq), BMAT_Q)
        b[4] = 1 << bq
        b[5] = sat(ratio(-v * w, da, bq), BMAT_Q)
        b[6] = sat(ratio(u * w, db, bq), BMAT_Q)
        b[7] = sat(ratio(v * w, db, bq), BMAT_Q)
        b[8] = -(1 << bq)
        self.inv.invert()
        bi = self.inv.inv
        r0 = xd[0] - a[0]
        r1 = xd[1] - a[1]
        r2 = xd[2] - a[2]
        wc = self.fast.w_cmd
        sh = BINV_Q.frac_bits
        for i in _THREE:
            wc[i] = sat(rescale(bi[3 * i] * r0 + bi[3 * i + 1] * r1 + bi[3 * i + 2] * r2, sh),
                        RATE_Q)

    def _force(self, qbar: int) -> None:
        """Aero specific force (ACC_Q) from the tables and the last commanded modes."""
        fl = self.flow
        um = self.fast.u
        xs = self._xs
        tb = self.tables
        xs[0] = fl.alpha
        xs[1] = fl.beta
        xs[2] = um[1]
        xs[3] = um[2]
        xs[4] = um[0]
        xs[5] = um[0]
        for j in _SIX:
            xs[j] -= rescale(tb.read(self._xr[j]), self._xref_shift[j])
        for ax in _THREE:
            row = self._fder[ax]
            sh = self._fder_shift[ax]
            cf = rescale(tb.read(C.I_CFBX_REF + ax), self._fref_shift[ax])
            for j in _SIX:
                cf += rescale(tb.read(row[j]) * xs[j], sh[j])
            self.f[ax] = sat(rescale(qbar * _SM_Q * sat(cf, COEF_Q), _F_SHIFT), ACC_Q)
