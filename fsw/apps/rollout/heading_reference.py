"""The engagement transition of the heading reference: a critically damped second-order model.

When the heading axes engage (touchdown, or the INS back after a loss) the measured heading
``psi`` and the ground path's command differ by ``d0`` (a touchdown heading of 3 deg: ``d0 = 3
deg``). The three model-inversion controllers C (:mod:`fsw.apps.rollout.heading`) are improper
(one more zero than poles, kept by the 200 Hz roll-off): on the error ``r - psi`` their
derivative action acts on the reference too, so the reference cannot jump (a step saturated
every axis and grew into a 28 deg swing) and a reference ramping at a rate ``w`` asks for
``K w`` at once (the rudder's K = -12.74 reaches its 25 deg at 2 deg/s). The flight code used to
slew the whole difference at 1 deg/s: the vehicle then flies the touchdown heading while the
reference ramps and drifts by ``V d0^2 / (2 slew)`` plus the loop's lag (3 deg: 6.3 m).

Here the difference decays through the free response of

    M(s) = wn^2 / (s^2 + 2 wn s + wn^2)      (critically damped: no overshoot)

started at rest at ``d0``: ``d(t) = d0 (1 + wn t) e^(-wn t)``, added to the (slewed) command.
Its rate starts at zero and is continuous, so the controllers' derivative action sees no rate
step (the reference path of the transition, ``C s M``-like, is proper); the transition is over in
about ``5 / wn`` and its drift is ``2 V d0 / wn`` of ideal tracking (3 deg at 50 m/s and 2 rad/s:
2.6 m; the loop's lag and the actuators' limits add to it). The model is *not* in the ground-path
loop: a prefilter there at 2-3 rad/s costs 44-63 deg of that loop's phase at its 1.23 rad/s
crossover (measured: heading swings of 10-20 deg). The content of a 3 deg transition above 3
rad/s (section 4.2's bound: at most 1 deg there) is 0.32 deg at wn = 2 rad/s
(``tests/fsw/apps/rollout/test_heading_reference.py``).

Integer step at ``dt`` (semi-implicit Euler: ``v += k1 (r - x) - k2 v``, clamped to
``+-vmax``; ``x += v``; ``k1 = (wn dt)^2``, ``k2 = 2 wn dt``): poles of
``z^2 - (2 - k2 - k1) z + (1 - k2)``, a double pole near ``1 - wn dt``, inside the unit circle
for ``wn dt < 1``; the DC gain is 1, and the rounding of ``k1 (r - x)`` leaves a dead band of
``2**-(STATE_BITS + 1) / (wn dt)^2`` input counts around ``r`` (0.12 count at 2 rad/s; 47 counts,
2e-5 rad, at the parameter's floor 0.1 rad/s). Scales: input and output in the caller's counts (PSI_FINE); state
``x`` in those counts with :data:`STATE_BITS` more fraction bits, ``v`` in state units per
tick; ``k1``, ``k2`` with :data:`COEF_BITS` fraction bits (relative error of ``k1`` 2e-6 at
wn = 2 rad/s and 1 kHz, 7e-4 at the parameter's floor 0.1 rad/s); products rounded to nearest; state clamped to
``[lo, hi]`` and the rate to ``+-vmax`` on store.
"""

from __future__ import annotations

STATE_BITS = 20   #: fraction bits of the model state below an input count
COEF_BITS = 36    #: fraction bits of k1, k2


class HeadingReferenceModel:
    """``step(r) -> x``: integer command in, integer reference out (same counts);
    ``reset(x)`` starts the model at rest at ``x`` (bumpless engagement)."""

    __slots__ = ("k1", "k2", "vmax", "lo", "hi", "x", "v", "value", "rate_limit_count")

    def __init__(self, wn_rad_s: float, rate_max: float, dt_s: float, lo: int, hi: int) -> None:
        """``wn_rad_s``: natural frequency (rad/s); ``rate_max``: fastest reference rate in
        counts per second; ``dt_s``: the step (s); ``[lo, hi]``: the output's travel (counts)."""
        self.x = self.v = self.value = 0
        self.rate_limit_count = 0
        self.configure(wn_rad_s, rate_max, dt_s, lo, hi)

    def configure(self, wn_rad_s: float, rate_max: float, dt_s: float, lo: int, hi: int) -> None:
        """New coefficients between steps; the state is kept (clamped into the new limits)."""
        if not 0 < wn_rad_s * dt_s < 1:
            raise ValueError(f"reference model wn {wn_rad_s} rad/s must be in (0, 1/dt)")
        if rate_max <= 0 or not lo < hi:
            raise ValueError("reference model rate must be positive and its travel lo < hi")
        w = wn_rad_s * dt_s
        self.k1 = max(1, round(w * w * (1 << COEF_BITS)))
        self.k2 = round(2.0 * w * (1 << COEF_BITS))
        self.vmax = max(1, round(rate_max * dt_s * (1 << STATE_BITS)))
        self.lo = lo << STATE_BITS
        self.hi = hi << STATE_BITS
        self.v = min(max(self.v, -self.vmax), self.vmax)
        self.x = min(max(self.x, self.lo), self.hi)

    def reset(self, value: int = 0) -> None:
        """At rest at ``value`` (counts)."""
        self.x = value << STATE_BITS
        self.v = 0
        self.value = value

    def step(self, r: int) -> int:
        a = (self.k1 * ((r << STATE_BITS) - self.x) - self.k2 * self.v + (1 << (COEF_BITS - 1))) >> COEF_BITS
        v = self.v + a
        if v > self.vmax:
            v = self.vmax
            self.rate_limit_count += 1
        elif v < -self.vmax:
            v = -self.vmax
            self.rate_limit_count += 1
        self.v = v
        x = self.x + v
        if x > self.hi:
            x = self.hi
        elif x < self.lo:
            x = self.lo
        self.x = x
        self.value = (x + (1 << (STATE_BITS - 1))) >> STATE_BITS
        return self.value
