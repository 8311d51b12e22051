"""The four acceleration autopilots of seed 002 in fixed point, stepped at 1 kHz.

``2B`` / ``2R``: two-loop (document section VII.C/D) in body axes / in the roll-stabilized
frame; ``3B`` / ``3R``: three-loop (VII.A/B) likewise. Every law has the same
``step(ay, az, q, r, ayc, azc, sin_phi, cos_phi)``: body accelerations and rates measured at
the CG, the inertial (roll-stabilized) command and the roll angle's sine and cosine; it writes
the body fin commands into ``self.dp`` and ``self.dy``. With ``c = cos(phi)``, ``s = sin(phi)``
(notes section 2; this sign set is the one for which 2B = 2R holds):

* body to stabilized: ``y^ = c y - s z``, ``z^ = s y + c z`` (accelerations, and (Q, R));
  stabilized to body (the command of the body laws, and the fins of the stabilized laws):
  ``y = c y^ + s z^``, ``z = -s y^ + c z^`` (fins: ``dP = c dP^ + s dY^``, ``dY = -s dP^ + c dY^``);
* errors in the law's frame: ``e_z = K_SS A_zc - A_z``, ``e_y = A_y - K_SS A_yc``;
* two-loop: ``dP = K_A e_z + K_q q``, ``dY = K_A e_y + K_q r``;
* three-loop: ``xi_P[k] = sat(xi_P[k-1] + (K_IA T) e_z + (K_theta T) q)``, ``dP = xi_P[k] + K_q q``
  (likewise Y); ``xi`` is clamped at the fin limit (anti-windup: the integrator alone can hold
  a fin at its limit, no further): per axis in 3B (body axes, the fins' own square), by
  magnitude in 3R (a stabilized-frame vector the roll turns: :class:`ThreeLoopStabilized`);
  body laws integrate body-axis errors, stabilized laws stabilized-frame errors;
* the body fin commands saturate at the fin limit ``fin_max``.

Scaling and overflow: the signals and their formats are the constants below (one place).
Inputs are int32 words: accelerations and commands ``ACC_Q`` (Q11.20, G, +-2048 G), rates
``RATE_Q`` (Q11.20, rad/s), ``sin``/``cos`` ``TRIG_Q`` (Q2.30, |.| <= 1). Rotated vectors and
errors carry ``ROT_FRAC`` = 28 bits (8 guard bits), fin sums and the integrators
``SUM_FRAC`` = 40 bits (20 guard bits, ``XI_Q`` a 64-bit word); outputs are ``FIN_Q`` (Q11.20,
rad). Gains are int32 at their own exponent (``Gain``, from :mod:`.coefficients`), with
``2**29 <= |k| < 2**30``. Every product is formed exactly (Python ints) and leaves through
one round-to-nearest shift; the integrators and the outputs saturate on store. No division,
no float. Widest intermediates, for |A|, |A_c| < 64 G, rates < 64 rad/s and a fin limit below
4 rad: a gain times a 28-bit error, < 2**66; a Q2.30 sine times a 40-bit fin sum (the fin
rotation of 2R and 3R), < 2**72. A C port keeps those in 128-bit accumulators or drops guard
bits (each bit dropped doubles the sub-LSB error terms below).

Error bound against the float laws of :mod:`tools.spin.reference` fed the same inputs (the
real values of these integers, the design's real gains): the output rounding (1/2 LSB) plus
the rotations at 28 bits, the 40-bit sums, the integrator's rounding (2**-40 rad a tick) and
the gain quantization (2**-30 relative), which together stay below 1/2 LSB for any run
shorter than ~10^5 ticks with |A|, |rates| < 64: within 1 LSB of ``FIN_Q`` (proved with
hypothesis in ``tests/fsw/apps/spin``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fsw.apps.spin import coefficients as C
from fsw.fixedpoint import QFormat

ACC_Q = QFormat(32, 20)  # body accelerations and inertial commands, G
RATE_Q = QFormat(32, 20)  # body pitch and yaw rates Q, R, rad/s
TRIG_Q = QFormat(32, 30)  # sin(phi), cos(phi) (Q2.30)
FIN_Q = QFormat(32, 20)  # body fin commands dP, dY, rad
ROT_FRAC = 28  # rotated accelerations/rates and errors (G, rad/s): 8 guard bits over ACC_Q
SUM_FRAC = 40  # fin sums and integrators (rad): 20 guard bits over FIN_Q
XI_Q = QFormat(64, SUM_FRAC)  # three-loop integrator state, rad

_TRIG = TRIG_Q.frac_bits
_ROT_SH = ACC_Q.frac_bits + _TRIG - ROT_FRAC  # Q20 x Q30 -> Q28
_OUT_SH = SUM_FRAC - FIN_Q.frac_bits  # Q40 -> Q20
_BACK_SH = SUM_FRAC + _TRIG - FIN_Q.frac_bits  # Q40 x Q30 -> Q20 (fins back to body)
_LIFT = ROT_FRAC - ACC_Q.frac_bits  # Q20 -> Q28 (exact)
_ROT_H, _OUT_H, _BACK_H = 1 << (_ROT_SH - 1), 1 << (_OUT_SH - 1), 1 << (_BACK_SH - 1)  # rounding halves
FIN_MAX_DEFAULT = FIN_Q.from_float(math.pi / 2)  # 90 deg: the plant's default fin limit (actuator.limit_deg)


@dataclass(frozen=True)
class Gain:
    """A gain ``value * 2**-frac`` (int32 word)."""

    value: int
    frac: int


@dataclass(frozen=True)
class TwoLoopTable:
    k_ss: Gain  # -
    k_a: Gain  # rad/G
    k_q: Gain  # rad/(rad/s)


@dataclass(frozen=True)
class ThreeLoopTable:
    k_ss: Gain  # -
    k_ia_t: Gain  # K_IA * T, rad/G per tick
    k_theta_t: Gain  # K_theta * T, rad/(rad/s) per tick
    k_q: Gain  # rad/(rad/s)


#: the gain names of a coefficient module (what :func:`two_loop_table`, :func:`three_loop_table` read)
GAIN_NAMES = ("TWO_LOOP_K_SS", "TWO_LOOP_K_A", "TWO_LOOP_K_Q", "THREE_LOOP_K_SS", "THREE_LOOP_K_IA_T",
              "THREE_LOOP_K_THETA_T", "THREE_LOOP_K_Q")


def _gain(tables, name: str) -> Gain:
    value, frac = getattr(tables, name)
    return Gain(value, frac)


def two_loop_table(tables) -> TwoLoopTable:
    """The two-loop gains of a coefficient module (``TWO_LOOP_K_SS``, ``_K_A``, ``_K_Q``)."""
    return TwoLoopTable(_gain(tables, "TWO_LOOP_K_SS"), _gain(tables, "TWO_LOOP_K_A"), _gain(tables, "TWO_LOOP_K_Q"))


def three_loop_table(tables) -> ThreeLoopTable:
    """The three-loop gains of a coefficient module (``THREE_LOOP_K_SS``, ``_K_IA_T``, ...)."""
    return ThreeLoopTable(_gain(tables, "THREE_LOOP_K_SS"), _gain(tables, "THREE_LOOP_K_IA_T"),
                          _gain(tables, "THREE_LOOP_K_THETA_T"), _gain(tables, "THREE_LOOP_K_Q"))


TWO_LOOP = two_loop_table(C)  # the checked-in tables (fsw.apps.spin.coefficients)
THREE_LOOP = three_loop_table(C)


def _shift(g: Gain, in_frac: int, out_frac: int) -> int:
    sh = g.frac + in_frac - out_frac
    if sh < 1:
        raise ValueError(f"gain exponent {g.frac} too small for a rounding shift ({in_frac} -> {out_frac})")
    return sh


class _Law:
    """Common init: fin limit and output state."""

    __slots__ = ("fin_max", "dp", "dy")

    def __init__(self, fin_max: int) -> None:
        if not 0 < fin_max <= FIN_Q.max_int:
            raise ValueError(f"fin_max {fin_max} outside (0, {FIN_Q.max_int}]")
        self.fin_max = fin_max
        self.dp = 0
        self.dy = 0

    def reset(self) -> None:
        self.dp = 0
        self.dy = 0


class TwoLoopBody(_Law):
    """2B: two-loop in body axes; only the command is rotated (into body axes)."""

    __slots__ = ("kss", "fss", "hss", "ka", "sha", "ha", "kq", "shq", "hq")

    def __init__(self, table: TwoLoopTable = TWO_LOOP, fin_max: int = FIN_MAX_DEFAULT) -> None:
        super().__init__(fin_max)
        self.kss, self.fss = table.k_ss.value, _shift(table.k_ss, ROT_FRAC, ROT_FRAC)
        self.ka, self.sha = table.k_a.value, _shift(table.k_a, ROT_FRAC, SUM_FRAC)
        self.kq, self.shq = table.k_q.value, _shift(table.k_q, RATE_Q.frac_bits, SUM_FRAC)
        self.hss, self.ha, self.hq = 1 << (self.fss - 1), 1 << (self.sha - 1), 1 << (self.shq - 1)

    def step(self, ay: int, az: int, q: int, r: int, ayc: int, azc: int, sn: int, cs: int) -> None:
        h = _ROT_H
        ycb = (cs * ayc + sn * azc + h) >> _ROT_SH  # command in body axes, Q28
        zcb = (cs * azc - sn * ayc + h) >> _ROT_SH
        ez = ((self.kss * zcb + self.hss) >> self.fss) - (az << _LIFT)
        ey = (ay << _LIFT) - ((self.kss * ycb + self.hss) >> self.fss)
        p = ((self.ka * ez + self.ha) >> self.sha) + ((self.kq * q + self.hq) >> self.shq)
        y = ((self.ka * ey + self.ha) >> self.sha) + ((self.kq * r + self.hq) >> self.shq)
        ho = _OUT_H
        m = self.fin_max
        p = (p + ho) >> _OUT_SH
        y = (y + ho) >> _OUT_SH
        self.dp = m if p > m else (-m if p < -m else p)
        self.dy = m if y > m else (-m if y < -m else y)


class TwoLoopStabilized(_Law):
    """2R: two-loop in the roll-stabilized frame: measurements rotated in, fins rotated out."""

    __slots__ = ("kss", "fss", "hss", "ka", "sha", "ha", "kq", "shq", "hq")

    def __init__(self, table: TwoLoopTable = TWO_LOOP, fin_max: int = FIN_MAX_DEFAULT) -> None:
        super().__init__(fin_max)
        self.kss, self.fss = table.k_ss.value, _shift(table.k_ss, ACC_Q.frac_bits, ROT_FRAC)
        self.ka, self.sha = table.k_a.value, _shift(table.k_a, ROT_FRAC, SUM_FRAC)
        self.kq, self.shq = table.k_q.value, _shift(table.k_q, ROT_FRAC, SUM_FRAC)
        self.hss, self.ha, self.hq = 1 << (self.fss - 1), 1 << (self.sha - 1), 1 << (self.shq - 1)

    def step(self, ay: int, az: int, q: int, r: int, ayc: int, azc: int, sn: int, cs: int) -> None:
        h = _ROT_H
        ayh = (cs * ay - sn * az + h) >> _ROT_SH  # stabilized frame, Q28
        azh = (sn * ay + cs * az + h) >> _ROT_SH
        qh = (cs * q - sn * r + h) >> _ROT_SH
        rh = (sn * q + cs * r + h) >> _ROT_SH
        ez = ((self.kss * azc + self.hss) >> self.fss) - azh
        ey = ayh - ((self.kss * ayc + self.hss) >> self.fss)
        ph = ((self.ka * ez + self.ha) >> self.sha) + ((self.kq * qh + self.hq) >> self.shq)
        yh = ((self.ka * ey + self.ha) >> self.sha) + ((self.kq * rh + self.hq) >> self.shq)
        hb = _BACK_H
        p = (cs * ph + sn * yh + hb) >> _BACK_SH  # fins back to body axes, Q20
        y = (cs * yh - sn * ph + hb) >> _BACK_SH
        m = self.fin_max
        self.dp = m if p > m else (-m if p < -m else p)
        self.dy = m if y > m else (-m if y < -m else y)


class _ThreeLoop(_Law):
    __slots__ = ("kss", "fss", "hss", "kia", "shia", "hia", "kth", "shth", "hth", "kq", "shq", "hq",
                 "xi_max", "xp", "xy")

    def __init__(self, table: ThreeLoopTable, fin_max: int, cmd_frac: int, rate_frac: int) -> None:
        super().__init__(fin_max)
        self.kss, self.fss = table.k_ss.value, _shift(table.k_ss, cmd_frac, ROT_FRAC)
        self.kia, self.shia = table.k_ia_t.value, _shift(table.k_ia_t, ROT_FRAC, SUM_FRAC)
        self.kth, self.shth = table.k_theta_t.value, _shift(table.k_theta_t, rate_frac, SUM_FRAC)
        self.kq, self.shq = table.k_q.value, _shift(table.k_q, rate_frac, SUM_FRAC)
        self.hss, self.hia = 1 << (self.fss - 1), 1 << (self.shia - 1)
        self.hth, self.hq = 1 << (self.shth - 1), 1 << (self.shq - 1)
        self.xi_max = fin_max << _OUT_SH
        self.xp = 0
        self.xy = 0

    def reset(self) -> None:
        super().reset()
        self.xp = 0
        self.xy = 0


class ThreeLoopBody(_ThreeLoop):
    """3B: three-loop in body axes; the integrators hold body-axis fin deflections."""

    __slots__ = ()

    def __init__(self, table: ThreeLoopTable = THREE_LOOP, fin_max: int = FIN_MAX_DEFAULT) -> None:
        super().__init__(table, fin_max, ROT_FRAC, RATE_Q.frac_bits)

    def step(self, ay: int, az: int, q: int, r: int, ayc: int, azc: int, sn: int, cs: int) -> None:
        h = _ROT_H
        ycb = (cs * ayc + sn * azc + h) >> _ROT_SH  # command in body axes, Q28
        zcb = (cs * azc - sn * ayc + h) >> _ROT_SH
        ez = ((self.kss * zcb + self.hss) >> self.fss) - (az << _LIFT)
        ey = (ay << _LIFT) - ((self.kss * ycb + self.hss) >> self.fss)
        xm = self.xi_max
        xp = self.xp + ((self.kia * ez + self.hia) >> self.shia) + ((self.kth * q + self.hth) >> self.shth)
        xy = self.xy + ((self.kia * ey + self.hia) >> self.shia) + ((self.kth * r + self.hth) >> self.shth)
        xp = xm if xp > xm else (-xm if xp < -xm else xp)
        xy = xm if xy > xm else (-xm if xy < -xm else xy)
        self.xp = xp
        self.xy = xy
        ho = _OUT_H
        p = (xp + ((self.kq * q + self.hq) >> self.shq) + ho) >> _OUT_SH
        y = (xy + ((self.kq * r + self.hq) >> self.shq) + ho) >> _OUT_SH
        m = self.fin_max
        self.dp = m if p > m else (-m if p < -m else p)
        self.dy = m if y > m else (-m if y < -m else y)


_ONE = 1 << _TRIG  # 1.0 in Q30 (the radial clamp's ratio and scale)
_INV_SH = 100  # |xi|^2 (Q80) times the Q(30 + _INV_SH - 80) reciprocal of xi_max^2 -> Q30
_NEWTON = 6  # inverse-sqrt Newton steps from 1 for a ratio <= 2: relative error < 1e-12


class ThreeLoopStabilized(_ThreeLoop):
    """3R: three-loop in the roll-stabilized frame; the integrators hold stabilized-frame fins.

    Anti-windup by magnitude: the integrator vector ``(xi_P, xi_Y)`` is a stabilized-frame fin
    that reaches the body fins rotated by the roll angle, ``dP = c xi_P + s xi_Y``, so a per-axis
    clamp (a square in the rotating frame) lets ``|xi|`` reach sqrt(2) x the limit, which the
    body fins (each clamped at the limit) cannot deliver at 45 deg of roll. The circle
    ``|xi| <= xi_max`` is the largest set the integrator alone maps inside the body fins' square
    at every roll angle; scaling radially onto it keeps the direction of the manoeuvre. After
    the per-axis clamp (``|xi|^2 <= 2 xi_max^2``) the step scales ``xi`` by ``y ~ xi_max/|xi|``
    from ``r = |xi|^2 / xi_max^2`` (Q30, by the init's reciprocal ``inv_xm2``) with
    :data:`_NEWTON` inverse-square-root Newton steps ``y <- y (3 - r y^2) / 2`` from 1 (no
    division, no sqrt), less 2 LSB of Q30 so that ``|xi| <= xi_max`` after the rounding.
    """

    __slots__ = ("xi_max2", "inv_xm2", "inv_h")

    def __init__(self, table: ThreeLoopTable = THREE_LOOP, fin_max: int = FIN_MAX_DEFAULT) -> None:
        super().__init__(table, fin_max, ACC_Q.frac_bits, ROT_FRAC)
        self.xi_max2 = self.xi_max * self.xi_max
        self.inv_xm2 = ((1 << (_TRIG + _INV_SH)) + self.xi_max2 // 2) // self.xi_max2
        self.inv_h = 1 << (_INV_SH - 1)

    def step(self, ay: int, az: int, q: int, r: int, ayc: int, azc: int, sn: int, cs: int) -> None:
        h = _ROT_H
        ayh = (cs * ay - sn * az + h) >> _ROT_SH  # stabilized frame, Q28
        azh = (sn * ay + cs * az + h) >> _ROT_SH
        qh = (cs * q - sn * r + h) >> _ROT_SH
        rh = (sn * q + cs * r + h) >> _ROT_SH
        ez = ((self.kss * azc + self.hss) >> self.fss) - azh
        ey = ayh - ((self.kss * ayc + self.hss) >> self.fss)
        xm = self.xi_max
        xp = self.xp + ((self.kia * ez + self.hia) >> self.shia) + ((self.kth * qh + self.hth) >> self.shth)
        xy = self.xy + ((self.kia * ey + self.hia) >> self.shia) + ((self.kth * rh + self.hth) >> self.shth)
        xp = xm if xp > xm else (-xm if xp < -xm else xp)
        xy = xm if xy > xm else (-xm if xy < -xm else xy)
        xx = xp * xp + xy * xy
        if xx > self.xi_max2:  # outside the circle: scale onto it (see the class docstring)
            r = (xx * self.inv_xm2 + self.inv_h) >> _INV_SH  # |xi|^2 / xi_max^2, Q30
            y = _ONE
            n = _NEWTON
            while n:
                y2 = (y * y + (_ONE >> 1)) >> _TRIG
                y = (y * (3 * _ONE - ((r * y2 + (_ONE >> 1)) >> _TRIG)) + _ONE) >> (_TRIG + 1)
                n -= 1
            y -= 2
            xp = (xp * y + (_ONE >> 1)) >> _TRIG
            xy = (xy * y + (_ONE >> 1)) >> _TRIG
        self.xp = xp
        self.xy = xy
        ph = xp + ((self.kq * qh + self.hq) >> self.shq)
        yh = xy + ((self.kq * rh + self.hq) >> self.shq)
        hb = _BACK_H
        p = (cs * ph + sn * yh + hb) >> _BACK_SH  # fins back to body axes, Q20
        y = (cs * yh - sn * ph + hb) >> _BACK_SH
        m = self.fin_max
        self.dp = m if p > m else (-m if p < -m else p)
        self.dy = m if y > m else (-m if y < -m else y)


LAWS = {"2B": TwoLoopBody, "2R": TwoLoopStabilized, "3B": ThreeLoopBody, "3R": ThreeLoopStabilized}
