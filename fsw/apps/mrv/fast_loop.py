"""Fast loop of the seed 003 dynamic inversion: body rates, 200 Hz (document (4-1..4-12), (5-2..5-6)).

With first-order desired rate dynamics ``[w']_des = K (w_c - w)``, ``K = diag(kp, kq, kr)``,
the inverted moment equation (4-9..4-12) in the trim form (4-5) is

    tau = I K (w_c - w) + w x I w                       (ft lbf)
    c   = tau / (qbar_eff S L)                           (moment coefficient demand)
    u   = u0 + D^-1 N^-1 c,   g_a = N D  (5-6)           (rad: dx roll, dy pitch, dz yaw)

``u0 = (ddatk_ref, daatk_ref, dasds_ref)`` and ``N``, ``D^-1 = diag(rg)`` from the tables at
the current (aT, phia); ``qbar_eff = max(qbar, 200 psf)`` (notes section 3: no quantisation
chatter near 250 kft, where qbar ~ 5 psf). Allocation (5-4/5-5) with roll on all four
elevons and ``d_r - d_l = d_t - d_b`` (5-2):

    d_r = dy + dx/2,  d_l = dy - dx/2,  d_t = dz + dx/2,  d_b = dz - dx/2

computed exactly as ``2 dy +- dx`` in DEFL_Q (one more fractional bit than u), so the modes
(5-3) come back exactly from the deflections. Saturation (Table 7-1: 20 deg, ``CTRL_LIM``)
keeps (5-2) by a priority in mode space, not by clipping each elevon on its own (which
makes d_r - d_l differ from d_t - d_b, two different rolls): the pitch mode dy and the yaw
mode dz (each alone in its pair, carrying the trim u0 of a statically neutral to unstable
airframe and the guidance's lift) are clipped at the limit first, then the roll mode dx,
common to both pairs, at what the fuller pair leaves, ``|dx/2| <= lim - max(|dy|, |dz|)``.
Roll yields first because an axisymmetric vehicle has no static roll moment to fight: a
roll-rate shortfall only slows the bank, while a pitch or yaw shortfall lets alpha or beta
diverge (70 % CG: trim alone takes up to 12-20 deg). Uniform scaling of (dx, dy, dz)
(direction-preserving) would also keep (5-2) but scale the trim part with it, and needs a
reciprocal per tick. Unsaturated, the deflections are the same integers as plain (5-5);
a clipped step is counted in :attr:`FastLoop.sat_count`. ``u`` keeps the unclipped modes. The 3x3 inverse of
N is :class:`fsw.mat3.Inverse3` (entries |n_ij| <= 1, condition guard kappa <= 36, i.e.
|det N| >= 0.5; the design tool already refuses |1 - det N| > 0.25); a refused inverse keeps
the last good one, counted in :attr:`inv_refusals`.

Formats (:mod:`fsw.apps.mrv.scales`): rates in 2^-12 rad/s (sensor), rate commands RATE_Q,
tau TORQUE_Q, c COEF_Q, N NMAT_Q, N^-1 NINV_Q, u ANGLE_Q, deflections DEFL_Q. Gains I K in
ft lbf s, Q8, from :meth:`configure`.

Error bound against the float reference (``tools.mrv.reference.DIReference.fast``, same
tables): tau within 1 LSB; the quotient 0.5 LSB + 1e-9 relative; N^-1 within 1.3 LSB of
NINV_Q (2.4e-9 times |c| <= 8, times rg <= 48: 1e-6 rad); per-stage roundings of 0.5 LSB
ANGLE_Q: **|d - d_float| <= 5e-6 rad** over the envelope (hypothesis, 2.7e-6 measured,
``tests/fsw/apps/mrv/test_laws.py``).

Scaling and overflow: sensor rates +-2^31 counts at most; the products I K e are exact ints;
every stored signal is saturated to its 32-bit format; c saturates at +-8 (far beyond the
elevon authority: |c| of 0.03 already saturates a deflection at 200 psf).
"""

from __future__ import annotations

import math

from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.aero_tables import AeroTables
from fsw.apps.mrv.quotient import ratio
from fsw.apps.mrv.scales import (ANGLE_Q, COEF_Q, DEFL_Q, INERTIA_FRAC, INERTIA_SLUG_FT2,
                                 L_REF_FT, NINV_Q, NMAT_Q, QBAR_IN_FRAC, RATE_IN_FRAC, RATE_Q,
                                 S_REF_FT2, SL_FRAC, TORQUE_Q, rescale, sat)
from fsw.mat3 import Inverse3

QBAR_FLOOR_PSF = 200.0    #: notes section 3: qbar_eff = max(qbar, 200 psf)
N_ENTRY_MAX = 1.0         #: |n_ij| <= 0.63 in the tables, unit diagonal
N_COND_MAX = 36.0         #: guard: |det N| >= 18 / 36 = 0.5
DET_NONE = 1 << (3 * NMAT_Q.frac_bits + 4)   #: det_min before any inversion (det 16: above any N)
DET_MAX_NONE = -DET_NONE                     #: det_max before any inversion
_ONE_N = 1 << NMAT_Q.frac_bits
_E_SHIFT = RATE_Q.frac_bits - RATE_IN_FRAC                  # sensor rate -> RATE_Q
_TAU_SHIFT = INERTIA_FRAC + RATE_Q.frac_bits - TORQUE_Q.frac_bits   # Q8 * Q24 -> TORQUE_Q
_CROSS_SHIFT = INERTIA_FRAC + 2 * RATE_IN_FRAC - TORQUE_Q.frac_bits  # Q8 * Q12 * Q12 -> TORQUE_Q
_SL_Q = round(S_REF_FT2 * L_REF_FT * 2**SL_FRAC)            # ft^3
_NUM_SHIFT = QBAR_IN_FRAC + SL_FRAC - TORQUE_Q.frac_bits    # tau to the scale of qbar S L
_Y_SHIFT = NINV_Q.frac_bits                                 # Q29 * Q28 -> Q28
_THREE = (0, 1, 2)
_FOUR = (0, 1, 2, 3)
_NINE = tuple(range(9))


class FastLoop:
    """Rate loop and elevon allocation. ``step`` reads the tables at the located point."""

    __slots__ = ("tables", "ik", "_i_yz", "_i_zx", "_i_xy", "_floor", "_lim", "inv", "w_cmd",
                 "tau", "c", "u", "d", "saturated", "sat_count", "det_min", "det_max", "_nidx", "_n_shift",
                 "_rg_shift", "_u0_shift")

    def __init__(self, tables: AeroTables, k_rad_s=(30.0, 30.0, 30.0),
                 limit_deg: float = 20.0) -> None:
        self.tables = tables
        ix, iy, iz = INERTIA_SLUG_FT2
        q = 1 << INERTIA_FRAC
        self._i_yz = round((iz - iy) * q)      # (Iz - Iy) for the roll cross term, Q8
        self._i_zx = round((ix - iz) * q)
        self._i_xy = round((iy - ix) * q)
        self._floor = round(QBAR_FLOOR_PSF * 2**QBAR_IN_FRAC)
        self.inv = Inverse3(N_ENTRY_MAX, N_COND_MAX, NMAT_Q, NINV_Q)
        self.ik = [0, 0, 0]
        self._lim = 0
        self.configure(k_rad_s, limit_deg)
        f = tables.frac
        #: off-diagonal field per N position (row-major), -1 on the diagonal
        self._nidx = (-1, C.I_N_XY, C.I_N_XZ, C.I_N_YX, -1, C.I_N_YZ, C.I_N_ZX, C.I_N_ZY, -1)
        self._n_shift = tuple(0 if k < 0 else f[k] - NMAT_Q.frac_bits for k in self._nidx)
        self._rg_shift = (f[C.I_RG_X], f[C.I_RG_Y], f[C.I_RG_Z])
        self._u0_shift = (f[C.I_DDATK_REF] - ANGLE_Q.frac_bits, f[C.I_DAATK_REF] - ANGLE_Q.frac_bits,
                          f[C.I_DASDS_REF] - ANGLE_Q.frac_bits)
        self.w_cmd = [0, 0, 0]       # RATE_Q, written by the slow loop (0 in INNER)
        self.tau = [0, 0, 0]         # TORQUE_Q
        self.c = [0, 0, 0]           # COEF_Q
        self.u = [0, 0, 0]           # ANGLE_Q: dx, dy, dz (unclipped modes, read by the slow loop)
        self.d = [0, 0, 0, 0]        # DEFL_Q: right, left, top, bottom (clipped)
        self.saturated = False
        self.sat_count = 0
        self.det_min = DET_NONE      # smallest det N inverted so far (NMAT_Q cubed)
        self.det_max = DET_MAX_NONE  # largest

    def configure(self, k_rad_s, limit_deg: float) -> None:
        """Rate gains kp, kq, kr (rad/s) and the deflection limit (deg); state kept."""
        for i in range(3):
            self.ik[i] = round(INERTIA_SLUG_FT2[i] * k_rad_s[i] * 2**INERTIA_FRAC)
        self._lim = DEFL_Q.from_float(math.radians(limit_deg))

    @property
    def limit(self) -> int:
        """The deflection limit (DEFL_Q counts)."""
        return self._lim

    @property
    def inv_refusals(self) -> int:
        """N inversions refused by the conditioning guard (last good inverse kept)."""
        return self.inv.refusals

    def step(self, p: int, q: int, r: int, qbar: int) -> None:
        """Rates (2^-12 rad/s) and qbar (2^-3 psf) -> :attr:`d` (DEFL_Q)."""
        wc = self.w_cmd
        ik = self.ik
        tau = self.tau
        tau[0] = sat(rescale(ik[0] * (wc[0] - (p << _E_SHIFT)), _TAU_SHIFT)
                     + rescale(self._i_yz * q * r, _CROSS_SHIFT), TORQUE_Q)
        tau[1] = sat(rescale(ik[1] * (wc[1] - (q << _E_SHIFT)), _TAU_SHIFT)
                     + rescale(self._i_zx * r * p, _CROSS_SHIFT), TORQUE_Q)
        tau[2] = sat(rescale(ik[2] * (wc[2] - (r << _E_SHIFT)), _TAU_SHIFT)
                     + rescale(self._i_xy * p * q, _CROSS_SHIFT), TORQUE_Q)
        qe = qbar if qbar > self._floor else self._floor
        den = qe * _SL_Q
        c = self.c
        for i in _THREE:
            c[i] = sat(ratio(tau[i] << _NUM_SHIFT, den, COEF_Q.frac_bits), COEF_Q)
        self._invert_n()
        n = self.inv.inv
        tb = self.tables
        u = self.u
        for i in _THREE:
            y = rescale(n[3 * i] * c[0] + n[3 * i + 1] * c[1] + n[3 * i + 2] * c[2], _Y_SHIFT)
            v = rescale(tb.read(C.I_RG_X + i) * y, self._rg_shift[i])
            u[i] = sat(self._u0(i) + v, ANGLE_Q)
        self._allocate()

    def trim_step(self) -> None:
        """FAILSAFE: the trim deflections u = u0 of the tables at the located point."""
        u = self.u
        for i in _THREE:
            u[i] = self._u0(i)
        self._allocate()

    def zero(self) -> None:
        """COAST: elevons at zero (section 7: before the inner loop is switched on)."""
        u = self.u
        d = self.d
        for i in _THREE:
            u[i] = 0
        for i in _FOUR:
            d[i] = 0
        self.saturated = False

    def _u0(self, i: int) -> int:
        tb = self.tables
        if i == 0:
            return rescale(tb.read(C.I_DDATK_REF), self._u0_shift[0])
        if i == 1:
            return rescale(tb.read(C.I_DAATK_REF), self._u0_shift[1])
        return rescale(tb.read(C.I_DASDS_REF), self._u0_shift[2])

    def _invert_n(self) -> None:
        a = self.inv.a
        tb = self.tables
        for k in _NINE:
            idx = self._nidx[k]
            a[k] = _ONE_N if idx < 0 else sat(rescale(tb.read(idx), self._n_shift[k]), NMAT_Q)
        inv = self.inv
        inv.invert()
        if inv.det < self.det_min:
            self.det_min = inv.det
        if inv.det > self.det_max:
            self.det_max = inv.det

    def _allocate(self) -> None:
        """(5-4/5-5) with (5-2) kept in saturation, by priority (module docstring): pitch
        and yaw modes clipped at the limit, the roll mode at what is left of each pair."""
        dx, dy, dz = self.u
        lim = self._lim
        y2 = dy << 1                 # the pitch mode daatk in DEFL_Q
        z2 = dz << 1                 # the yaw mode dasds
        y = lim if y2 > lim else (-lim if y2 < -lim else y2)
        z = lim if z2 > lim else (-lim if z2 < -lim else z2)
        ay = y if y >= 0 else -y
        az = z if z >= 0 else -z
        room = lim - (ay if ay > az else az)     # roll left to the fuller pair, >= 0
        x = room if dx > room else (-room if dx < -room else dx)
        clipped = y != y2 or z != z2 or x != dx
        d = self.d
        d[0] = y + x
        d[1] = y - x
        d[2] = z + x
        d[3] = z - x
        self.saturated = clipped
        if clipped:
            self.sat_count += 1
