"""The roll-out vehicle's equations of motion and their RK4 step, compiled (:mod:`.jit`).

:func:`deriv` is the time derivative of the 15 continuous states of :mod:`.model` (body
velocities u, v, w (m/s) and rates p, q, r (rad/s); Euler angles phi, theta, psi (rad);
inertial position x, y, z (m); the three wheel speeds (rad/s)) with the inputs held over the
tick; :func:`rk4` advances the states in place by classical RK4 steps. Everything a tick holds
constant comes in three float64 arrays laid out by the ``C_*``, ``H_*`` and ``S_*`` indices
below, filled by :class:`.model.RolloutPlant`:

* ``c``, the vehicle's constants (SI units; set once): per leg ``C_LEG + LEG_STRIDE * i`` its
  body contact point x, y, z (m), strut stiffness (N/m) and damping (N s/m), tyre vertical
  stiffness (N/m), longitudinal (N per unit slip) and cornering (N/rad) stiffness; then wheel
  radius, speed floor, rolling resistance, wheel inertia, nose-wheel damping, mass, g, the
  three inertias and the aerodynamic coefficients (:data:`.aircraft.AERO_FIELDS`);
* ``held``, the inputs of the tick (zero-order hold): nose-wheel angle (rad), castor flag,
  thrust (N), gust (m/s), friction under each wheel, brake capacities (N m), lock flags,
  linearization torques (N m) and flag, rudder angle (rad);
* ``stage``, what a stage leaves for the truth outputs: vertical loads (N), main-wheel slips,
  longitudinal forces (N) and effective radii (m); a leg off the ground leaves its values.

The arithmetic is that of the tyre, gear and aircraft functions it calls, in their order, so
its trajectory is the interpreter's bit for bit (``tests/plant_sim/rollout/test_compiled.py``).
"""

from __future__ import annotations

import math

from plant_sim.rollout.aircraft import aero_forces, euler_rates, rigid_body_rates
from plant_sim.rollout.gear import strut_force
from plant_sim.rollout.jit import compiled
from plant_sim.rollout.tyre import dugoff, slip_ratio

N_STATE = 15
IU, IV, IW, IP, IQ, IR, IPHI, ITHETA, IPSI, IX, IY, IZ, IWL, IWR, IWN = range(N_STATE)

# constants array c
LEG_STRIDE = 8  # x, y, z, k, c, kz, cx, cy of one leg
C_LEG = 0
C_RR, C_VEPS, C_FRR, C_IW, C_CWN, C_MASS, C_G0, C_IXX, C_IYY, C_IZZ = range(24, 34)
C_AERO = 34
# held inputs array
(H_DS, H_CASTOR, H_THRUST, H_VG, H_MU, H_MU1, H_MU2, H_TCAP, H_TCAP1, H_LOCK, H_LOCK1, H_LIN_T,
 H_LIN_T1, H_LIN_FREE, H_DR) = range(15)
N_HELD = 15
# stage outputs array
S_FZ, S_SLIP, S_FX, S_RE = 0, 3, 5, 7
N_STAGE = 9


@compiled
def deriv(y, c, held, stage, out):
    """Write the time derivative of the states ``y`` into ``out`` (see the module docstring)."""
    u, v, w, p, q, r, phi, th, psi, z = y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[11]
    sin, cos = math.sin, math.cos
    sphi, cphi, sth, cth = sin(phi), cos(phi), sin(th), cos(th)
    spsi, cpsi = sin(psi), cos(psi)
    # heading frame from body: v_H = Hb v_B (rows h0., h1., h2.)
    h00, h01, h02 = cth, sphi * sth, cphi * sth
    h11, h12 = cphi, -sphi
    h20, h21, h22 = -sth, sphi * cth, cphi * cth
    fxb = fyb = fzb = mlb = mmb = mnb = 0.0
    rr = c[C_RR]
    veps = c[C_VEPS]
    frr = c[C_FRR]
    iw = c[C_IW]
    ds = held[H_DS]
    sds, cds = sin(ds), cos(ds)
    lin_free = held[H_LIN_FREE] != 0.0
    out[IWL] = out[IWR] = out[IWN] = 0.0
    for i in range(3):
        j = C_LEG + LEG_STRIDE * i
        xi, yi, zi, k, cd, kz, cx, cy = c[j], c[j + 1], c[j + 2], c[j + 3], c[j + 4], c[j + 5], c[j + 6], c[j + 7]
        pu = u + q * zi - r * yi
        pv = v + r * xi - p * zi
        pw = w + p * yi - q * xi
        vxh = h00 * pu + h01 * pv + h02 * pw
        vyh = h11 * pv + h12 * pw
        vzh = h20 * pu + h21 * pv + h22 * pw
        d = z + h20 * xi + h21 * yi + h22 * zi
        fz = strut_force(k, cd, d, vzh)
        stage[S_FZ + i] = fz
        if fz <= 0.0:
            continue
        re = rr - fz / kz
        if i < 2:
            vxw, vyw = vxh, vyh
        else:
            vxw = cds * vxh + sds * vyh
            vyw = -sds * vxh + cds * vyh
        tan_a = vyw / (vxw if vxw > veps else veps)
        if i < 2:
            s = 0.0 if lin_free else slip_ratio(vxw, y[IWL + i] * re, veps)
            stage[S_SLIP + i] = s
            fxt, fyt = dugoff(fz, held[H_MU + i], cx, cy, s, tan_a)
            if lin_free or held[H_LOCK + i] != 0.0:
                out[IWL + i] = 0.0
            else:
                out[IWL + i] = (-fxt * re - held[H_TCAP + i] - held[H_LIN_T + i]) / iw
            stage[S_FX + i] = fxt
            stage[S_RE + i] = re
        else:
            fxt, fyt = dugoff(fz, held[H_MU + i], cx, cy, 0.0, tan_a)
            if held[H_CASTOR] != 0.0:
                fyt = 0.0
            out[IWN] = c[C_CWN] * (vxw / re - y[IWN]) / iw
        if vxw > 0.0:
            fxt -= frr * fz
        if i < 2 and lin_free:
            # linearization: the wheel torque goes straight to the ground (quasi-static)
            fxt -= (held[H_TCAP + i] + held[H_LIN_T + i]) / re
        if i == 2:
            fxh = cds * fxt - sds * fyt
            fyh = sds * fxt + cds * fyt
        else:
            fxh, fyh = fxt, fyt
        # body force = Hb^T (fxh, fyh, -fz)
        bx = h00 * fxh - h20 * fz
        by = h01 * fxh + h11 * fyh - h21 * fz
        bz = h02 * fxh + h12 * fyh - h22 * fz
        fxb += bx
        fyb += by
        fzb += bz
        mlb += yi * bz - zi * by
        mmb += zi * bx - xi * bz
        mnb += xi * by - yi * bx
    # aerodynamics at the air-relative velocity (gust along inertial +y)
    vg = held[H_VG]
    ua = u - vg * cth * spsi
    va = v - vg * (sphi * sth * spsi + cphi * cpsi)
    wa = w - vg * (cphi * sth * spsi - sphi * cpsi)
    ax, ay, az, al, am, an = aero_forces(c[C_AERO:], ua, va, wa, p, q, r, held[H_DR])
    m = c[C_MASS]
    mg = m * c[C_G0]
    fxb += ax + held[H_THRUST] - mg * sth
    fyb += ay + mg * h21
    fzb += az + mg * h22
    mlb += al
    mmb += am
    mnb += an
    out[0], out[1], out[2], out[3], out[4], out[5] = rigid_body_rates(
        m, c[C_IXX], c[C_IYY], c[C_IZZ], fxb, fyb, fzb, mlb, mmb, mnb, u, v, w, p, q, r)
    out[6], out[7], out[8] = euler_rates(p, q, r, sphi, cphi, sth, cth)
    # eq 4.1: inertial velocity = T_BE v_B
    out[9] = cth * cpsi * u + (h01 * cpsi - cphi * spsi) * v + (h02 * cpsi + sphi * spsi) * w
    out[10] = cth * spsi * u + (h01 * spsi + cphi * cpsi) * v + (h02 * spsi - sphi * cpsi) * w
    out[11] = h20 * u + h21 * v + h22 * w


@compiled
def rk4(y, c, held, stage, h, n, work):
    """Advance ``y`` in place by ``n`` classical RK4 steps of ``h`` s; ``work`` is a scratch
    array of 5 rows of ``N_STATE``. ``stage`` is left with the last stage's values."""
    k1, k2, k3, k4, yt = work[0], work[1], work[2], work[3], work[4]
    hh = 0.5 * h
    h6 = h / 6.0
    for _ in range(n):
        deriv(y, c, held, stage, k1)
        for j in range(N_STATE):
            yt[j] = y[j] + hh * k1[j]
        deriv(yt, c, held, stage, k2)
        for j in range(N_STATE):
            yt[j] = y[j] + hh * k2[j]
        deriv(yt, c, held, stage, k3)
        for j in range(N_STATE):
            yt[j] = y[j] + h * k3[j]
        deriv(yt, c, held, stage, k4)
        for j in range(N_STATE):
            y[j] = y[j] + h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
