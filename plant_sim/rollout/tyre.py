"""Tyre-runway forces by Dugoff's formulae (Dugoff, Fancher & Segel 1969; thesis section 4.1.2).

For a wheel rolling at longitudinal contact speed ``vx`` (m/s, along the wheel plane), lateral
contact speed ``vy`` and spin ``omega * r_e`` (m/s), the longitudinal slip ratio is
``s = (vx - omega r_e) / vx`` (braking, 0 free rolling, 1 locked) and the slip angle
``alpha = atan(vy / vx)``. With longitudinal stiffness ``cx`` (N per unit slip), cornering
stiffness ``cy`` (N/rad), friction coefficient ``mu`` and vertical load ``fz`` (N)::

    lambda = mu fz (1 - s) / (2 sqrt((cx s)^2 + (cy tan alpha)^2))
    f(lambda) = (2 - lambda) lambda   if lambda < 1,   1 otherwise
    Fx = cx s / (1 - s) f(lambda),   Fy = cy tan(alpha) / (1 - s) f(lambda)

In the sliding branch the (1 - s) cancels, which is how it is computed here (no division by
1 - s, so a locked wheel gives the finite force mu fz along the sliding direction). The
returned forces act on the aircraft and oppose the slip: ``fx`` < 0 when braking (s > 0),
``fy`` opposite to ``vy``.
"""

from __future__ import annotations

import math

from plant_sim.rollout.jit import compiled


@compiled
def slip_ratio(vx_mps: float, spin_mps: float, v_eps_mps: float) -> float:
    """Longitudinal slip ratio of a wheel, dimensionless, in [-1, 1].

    Braking form ``(vx - omega r_e) / vx``; when the wheel turns faster than it rolls (a
    numerical transient only: the wheels are never driven) the driving form divides by the
    spin speed instead, so the ratio stays bounded. ``v_eps_mps`` floors the divisor.
    """
    den = vx_mps if vx_mps >= spin_mps else spin_mps
    if den < v_eps_mps:
        den = v_eps_mps
    return (vx_mps - spin_mps) / den


@compiled
def dugoff(fz_n: float, mu: float, cx_n: float, cy_n_rad: float, s: float,
           tan_alpha: float) -> tuple[float, float]:
    """Dugoff longitudinal and lateral tyre forces on the aircraft, N, in the wheel frame.

    ``s`` is the slip ratio (positive braking), ``tan_alpha = vy / vx`` the tangent of the slip
    angle (positive when the contact point slides to the wheel's right). Returns ``(fx, fy)``:
    ``fx`` along the wheel heading (negative = drag), ``fy`` to the wheel's right.
    """
    if fz_n <= 0.0:
        return 0.0, 0.0
    a = cx_n * s
    b = cy_n_rad * tan_alpha
    d = math.sqrt(a * a + b * b)
    if d == 0.0:
        return 0.0, 0.0
    one_s = 1.0 - abs(s)
    lam = mu * fz_n * one_s / (2.0 * d)
    if lam >= 1.0:
        # adhesion everywhere in the contact patch: linear in the slips
        inv = 1.0 / one_s
        return -a * inv, -b * inv
    # partial sliding: Fx = cx s (2 - lam) mu fz / (2 d), the (1 - s) cancelled
    g = (2.0 - lam) * mu * fz_n / (2.0 * d)
    return -a * g, -b * g
