"""The antiskid's speed reference: what a free-rolling main wheel would turn at (integer step).

The thesis takes the slip from the wheel speeds alone (the ``Sx`` block of Figure 3.1), the
free-rolling nose wheel being the reference. On the bench that reference reads fast while the
aircraft decelerates (the nose wheel follows the ground speed through its own spin-up lag,
``I_w / C_wn`` = 0.25 s: 0.75-1.2 m/s at 3-5 m/s^2), so the antiskid held far less slip than
its 0.1 target and the braking faded at low speed; and a nose-wheel sensor failing to zero
would have read as "every main wheel turns too fast" and driven both brakes to lock. So:

* the primary reference is the INS ground speed ``INS_VEL.VX`` over the main wheels' loaded
  rolling radius ``r_main`` (a vehicle constant of the flight software, parameter ``AS_RE``);
* the nose wheel, scaled by ``r_nose / r_main``, is cross-checked against it once it has
  agreed with it (``nose_seen``: at touchdown the nose wheel is not turning yet, which is no
  failure) and once the rolling radius has been learned (``settled``, below): beyond ``tol_rel`` of the reference plus ``tol_abs`` for ``n`` ticks (up/down
  counter) the nose sensor is declared failed (latched: ``nose_failed``). ``tol_abs`` = 2 m/s
  covers the nose wheel's lag at the hardest braking the tyres allow (0.8 g x 0.25 s); a
  nose sensor reading 0 is caught above about 2.2 m/s;
* without the INS velocity a nose wheel that has agreed and not failed is the reference
  (``source`` 2, the thesis' scheme); otherwise ``valid`` is 0 and the app releases the brakes
  (no reference, no braking that could lock a wheel).

Rolling radius learned before brake-on (:meth:`SpeedReference.learn`): ``AS_RE`` is a nominal
radius, the tyre's true loaded radius is not (pressure, wear, load). With a radius 10 % larger
than the constant, V / r_main puts the antiskid's ``(1 - s*) omega_ref`` target at the wheel's
free-rolling speed: true slip 0.01, the brakes barely work, and the aircraft did not stop
(``rollout_robust``). So between touchdown and brake-on, while the main wheels roll free, the
conversion ``k_vx`` (wheel counts per VX count) is adapted by a least-mean-squares step on the
error ``e = omega_main - ref``: ``k += e * vx * MU >> MU_SHIFT``, which converges to the wheels'
own ``omega / V`` with a time constant of 50 ticks at 50 m/s (``vx^2 MU 2**-(16 + MU_SHIFT)`` =
0.02 per tick; stable below the 100 m/s where it may run). It runs only where a free-rolling
main wheel can be: both main wheels within ``LEARN_WINDOW`` (15 %) of the nominal reference (a
wheel still spinning up is far below), and ``k_vx`` stays within that window of nominal.

Design range: the plant's unloaded rolling radius within +-12 % of the nominal 0.275 m
(``plant.wheel_radius_scale`` 0.88-1.12: wear, pressure, make): free-rolling wheel speeds
0.89-1.12 of the nominal reference (measured at 0.88: ``k_vx`` learned to 1.11 of nominal by
brake-on), inside the 15 % window with 3 % to spare.

The nose-wheel cross-check judges against what has been learned: it counts no disagreement
until ``settled`` (:meth:`settle`, called when the learning ends at brake-on). Until then the
conversion is still moving (the main wheels spin up from rest for ~2 s after touchdown and the
step tracks them), and judged against it a healthy nose wheel on tyres 10-12 % small read
fast by more than its tolerance and was declared FAILED 1.7 s after touchdown, the app
running DEGRADED for the rest of the roll-out (``tests/tools/rollout/test_radius_range.py``).
Before brake-on nothing uses the nose wheel unless the INS velocity is lost (then, as before,
a nose wheel that has once agreed is the fallback).

Scaling: in ``VX`` counts (0.01 m/s) and ``W_NOSE`` counts (:data:`fsw.apps.rollout.antiskid.WHEEL_LSB`);
out ``ref`` in main-wheel speed counts (WHEEL_LSB). The two conversions are Q16 multipliers
fixed at init, rounded to nearest; the tolerance factor is Q16 too. The INS velocity is 100 Hz
and held between samples: at 7 m/s^2 it is stale by at most 0.07 m/s (0.14 % of slip at
50 m/s, 1.4 % at 5 m/s).
"""

from __future__ import annotations

from fsw.apps.rollout.antiskid import WHEEL_LSB

VX_LSB_MPS = 0.01   #: INS_VEL.VX count
LEARN_WINDOW_Q16 = round(0.15 * (1 << 16))   #: learning window and clamp, +-15 % of nominal k_vx
MU, MU_SHIFT = 880, 24                        #: LMS step: 0.02 per tick at vx = 5000 counts (50 m/s)
LEARN_VX_MIN, LEARN_VX_MAX = 1000, 10000      #: 10..100 m/s: enough signal, and the step stays stable
_Q = 16

SOURCE_NONE, SOURCE_INS, SOURCE_NOSE = 0, 1, 2


class SpeedReference:
    """``step(w_nose, vx, nose_ok, vel_ok) -> ref``; also ``valid``, ``source``, ``nose_failed``."""

    __slots__ = ("k_vx", "k_vx_nom", "k_lo", "k_hi", "learn_ticks", "k_nose", "k_tol", "tol_abs", "n", "count",
                 "nose_failed", "nose_seen", "settled", "ref", "valid", "source", "resid")

    def __init__(self, r_main_m: float = 0.256, r_nose_m: float = 0.2605, tol_rel: float = 0.1,
                 tol_abs_mps: float = 2.0, fail_time_s: float = 0.1, dt_s: float = 1e-3) -> None:
        self.count = 0
        self.nose_failed = 0
        self.nose_seen = 0
        self.settled = 0
        self.learn_ticks = 0
        self.ref = self.valid = self.source = self.resid = 0
        self.configure(r_main_m, r_nose_m, tol_rel, tol_abs_mps, fail_time_s, dt_s)

    def configure(self, r_main_m: float, r_nose_m: float, tol_rel: float, tol_abs_mps: float = 2.0,
                  fail_time_s: float = 0.1, dt_s: float = 1e-3) -> None:
        """New radii and tolerances between steps; the cross-check's counter and latch are kept (a
        new ``r_main_m`` restarts the learned conversion from it)."""
        if not 0.1 < r_main_m < 1.0 or not 0.1 < r_nose_m < 1.0:
            raise ValueError("rolling radii must be in (0.1, 1) m")
        if not 0.0 < tol_rel < 1.0 or tol_abs_mps <= 0:
            raise ValueError("nose-wheel check tolerances must be 0 < tol_rel < 1, tol_abs > 0")
        k_nom = round(VX_LSB_MPS / (r_main_m * WHEEL_LSB) * (1 << _Q))
        if getattr(self, "k_vx_nom", None) != k_nom:   # a new main radius restarts the learning from it
            self.k_vx = self.k_vx_nom = k_nom
        self.k_lo = self.k_vx_nom - ((self.k_vx_nom * LEARN_WINDOW_Q16) >> _Q)
        self.k_hi = self.k_vx_nom + ((self.k_vx_nom * LEARN_WINDOW_Q16) >> _Q)
        self.k_nose = round(r_nose_m / r_main_m * (1 << _Q))
        self.k_tol = round(tol_rel * (1 << _Q))
        self.tol_abs = round(tol_abs_mps / (r_main_m * WHEEL_LSB))
        self.n = max(1, round(fail_time_s / dt_s))

    def step(self, w_nose: int, vx: int, nose_ok: int, vel_ok: int) -> int:
        half = 1 << (_Q - 1)
        nose = (w_nose * self.k_nose + half) >> _Q
        if vel_ok:
            ins = (vx * self.k_vx + half) >> _Q
            r = nose - ins
            self.resid = r
            tol = self.tol_abs + ((ins * self.k_tol + half) >> _Q)
            if r > tol or r < -tol:
                if nose_ok and self.nose_seen and self.settled:
                    self.count += 1
                    if self.count >= self.n:
                        self.nose_failed = 1
            else:
                if nose_ok:
                    self.nose_seen = 1
                if self.count:
                    self.count -= 1
            self.ref = ins
            self.valid = 1
            self.source = SOURCE_INS
        elif nose_ok and self.nose_seen and not self.nose_failed:
            self.ref = nose
            self.valid = 1
            self.source = SOURCE_NOSE
        else:
            self.ref = 0
            self.valid = 0
            self.source = SOURCE_NONE
        return self.ref

    def learn(self, w_left: int, w_right: int, vx: int) -> None:
        """One LMS step of ``k_vx`` toward the main wheels' own omega / V (see the module
        docstring); the caller runs it only between touchdown and brake-on with healthy wheel
        speeds and INS velocity. Outside the window nothing changes."""
        if vx < LEARN_VX_MIN or vx > LEARN_VX_MAX:
            return
        half = 1 << (_Q - 1)
        nom = (vx * self.k_vx_nom + half) >> _Q
        tol = (nom * LEARN_WINDOW_Q16 + half) >> _Q
        if w_left < nom - tol or w_left > nom + tol or w_right < nom - tol or w_right > nom + tol:
            return
        e = ((w_left + w_right + 1) >> 1) - ((vx * self.k_vx + half) >> _Q)
        k = self.k_vx + ((e * vx * MU + (1 << (MU_SHIFT - 1))) >> MU_SHIFT)
        if k < self.k_lo:
            k = self.k_lo
        elif k > self.k_hi:
            k = self.k_hi
        self.k_vx = k
        self.learn_ticks += 1

    def settle(self) -> None:
        """The learning is over (the brakes are armed): the nose-wheel check judges from now on."""
        self.settled = 1
