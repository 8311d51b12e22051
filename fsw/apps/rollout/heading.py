"""Heading control through nose-wheel steering, differential brakes and rudder (chapter 3).

Three model-inversion controllers (:mod:`tools.rollout.design`), each as an
:class:`fsw.integral_cascade.IntegralCascade` on the same heading error
``psi_cmd - psi``, run at 1 kHz (Table 4.1) on the INS heading that changes at 100 Hz.
Each axis can be off (``axes`` bit clear): its output is then 0 and its state reset, so a
re-enabled axis starts from rest; the other axes carry on unchanged (fail-operative).

Signals and scales:

* heading, heading command and error: :data:`PSI_FINE_LSB_RAD` per count, the INS count
  (:data:`HEADING_LSB_RAD`, ``INS_NAV.PSI``) with :data:`PSI_FINE_BITS` more fraction bits:
  the heading the controllers see is the 1 kHz estimate of
  :class:`fsw.apps.rollout.heading_estimate.HeadingEstimator`, which moves by fractions of an INS count
  between INS samples (these improper controllers have a gain of K times the roll-off
  frequency at high frequency: fed the 100 Hz staircase of the raw INS heading, the rudder
  command kicked by ~9 deg every 10 ms); the error saturates at +-pi;
* nose-wheel and rudder angle commands: :data:`ANGLE_LSB_RAD` per count (``STEER_CMD``),
  clamped to the axis limits (parameters);
* differential torque ``delta_c = T_right - T_left``: :data:`fsw.apps.rollout.antiskid.TORQUE_Q`.

Axis share: each controller is the document's model inversion ``C_i = G_des / G_i`` (sections
3.2-3.4: ``C_i G_i = 3.6 (s + 2.5) / s^2``, crossover 4.1 rad/s), designed as if its axis flew
alone. Summed, three axes make the heading loop ``3 G_des``: crossover 10.3 rad/s (62.6 deg on
the printed plants), far beyond the 3 rad/s above which section 4.2 finds the rate limits of
steering (13 deg/s) and rudder (70 deg/s) saturating (Figures 4.18-4.19: a sawtooth of +-5 deg
of steering at 0.64 Hz). In that regime the loop's effective gain and phase collapse (section
4.2's "jump"), the type-2 loop (controller integrator and heading) has no phase left at the
lower crossover, and at high speed and low friction (v0 52-55 m/s, mu 0.60-0.62 in the
dispersion campaign) a touchdown transition grew into a three-axis saturated oscillation at
0.65 Hz and then a 10-30 deg swing (``tests/tools/rollout/test_axis_share.py``). So each
active axis gets the share ``1 / n`` of the heading error, ``n`` the number of active axes
(:data:`SHARE_Q16`): the summed loop is ``G_des`` again, the document's requirement, with all
three axes, with two after a failure, or with one.

Signs: psi positive nose right; positive delta_s turns the nose right (plant gain +1.23),
positive delta_c yaws the nose right (+3.76e-5 per N m), positive delta_r yaws the nose left
(-0.28): the rudder controller's gain is negative (-12.74), so all three axes push the nose
the same way for the same error.
"""

from __future__ import annotations

import math

from fsw.coefficients import Series
from fsw.apps.rollout.antiskid import TORQUE_Q
from fsw.integral_cascade import IntegralCascade

HEADING_LSB_RAD = 1e-4        #: INS_NAV.PSI, and the ground path's heading command
PSI_FINE_BITS = 8             #: extra fraction bits of the heading the controllers run on
PSI_FINE_LSB_RAD = HEADING_LSB_RAD / (1 << PSI_FINE_BITS)  #: heading-controller input count
ANGLE_LSB_RAD = 1e-4          #: STEER_CMD.DELTA_S / DELTA_R and STEER_POS
AXIS_STEER, AXIS_RUDDER, AXIS_DIFF = 1, 2, 4   #: bits of STEER_CMD.AXES
_PI_COUNTS = round(math.pi / PSI_FINE_LSB_RAD)
SHARE_BITS = 16               #: fraction bits of the axis share
#: share of the heading error each active axis gets, by the number of active axes (Q16)
SHARE_Q16 = (0, 1 << SHARE_BITS, round((1 << SHARE_BITS) / 2), round((1 << SHARE_BITS) / 3))


class HeadingControl:
    """``step(psi_cmd, psi, axes)`` (both in PSI_FINE counts): sets ``delta_s``, ``delta_r``
    (angle counts), ``dc`` (TORQUE_Q); ``err`` is the heading error, ``shared`` the share of it
    each active axis ran on (PSI_FINE counts)."""

    __slots__ = ("steer", "brake", "rudder", "delta_s", "delta_r", "dc", "err", "shared")

    def __init__(self, steering: Series, brake: Series, rudder: Series) -> None:
        """The three controllers from heading-error counts (PSI_FINE) to STEER_CMD angle
        counts (steering, rudder) and TORQUE_Q (brake), each clamped at its limit
        (generated, ``coefficients.HEADING_*``)."""
        self.steer = IntegralCascade(steering)
        self.brake = IntegralCascade(brake)
        self.rudder = IntegralCascade(rudder)
        self.delta_s = self.delta_r = self.dc = self.err = self.shared = 0

    def reset(self) -> None:
        self.steer.reset()
        self.brake.reset()
        self.rudder.reset()
        self.delta_s = self.delta_r = self.dc = self.err = self.shared = 0

    def step(self, psi_cmd: int, psi: int, axes: int) -> None:
        e = psi_cmd - psi
        if e > _PI_COUNTS:
            e = _PI_COUNTS
        elif e < -_PI_COUNTS:
            e = -_PI_COUNTS
        self.err = e
        n = (axes & AXIS_STEER) + ((axes & AXIS_RUDDER) >> 1) + ((axes & AXIS_DIFF) >> 2)
        e = (e * SHARE_Q16[n] + (1 << (SHARE_BITS - 1))) >> SHARE_BITS
        self.shared = e
        if axes & AXIS_STEER:
            self.delta_s = self.steer.step(e)
        elif self.delta_s or self.steer.w:
            self.steer.reset()
            self.delta_s = 0
        if axes & AXIS_DIFF:
            self.dc = self.brake.step(e)
        elif self.dc or self.brake.w:
            self.brake.reset()
            self.dc = 0
        if axes & AXIS_RUDDER:
            self.delta_r = self.rudder.step(e)
        elif self.delta_r or self.rudder.w:
            self.rudder.reset()
            self.delta_r = 0
