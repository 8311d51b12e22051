"""Trim of the seed 003 aero model: the elevon setting that zeroes the moment about the CG.

Controls ``u = (dx, dy, dz)`` = roll, pitch, yaw (rad), allocated as (5-4)/(5-5) with the roll
shared by all four elevons, ``d_r - d_l = d_t - d_b = dx`` (5-2)::

    d_r, d_l = dy +- dx / 2        d_t, d_b = dz +- dx / 2

so the elevon modes (5-3) are ``daatk = dy``, ``dasds = dz``, ``ddatk = ddsds = dx``. The trim
``u0`` of (4-5) is the exact root of the nonlinear static moment (Newton's method with a
central-difference Jacobian), not the linearised ``-g_a^-1 m_a``.
"""

from __future__ import annotations

from plant_sim.mrv.aero import AeroModel


def deflections(dx: float, dy: float, dz: float) -> tuple[float, float, float, float]:
    """Elevon angles (right, left, top, bottom) of the roll / pitch / yaw controls, (5-4/5-5)."""
    return dy + 0.5 * dx, dy - 0.5 * dx, dz + 0.5 * dx, dz - 0.5 * dx


def moments(model: AeroModel, alpha_t: float, phi_a: float, u) -> tuple[float, float, float]:
    """Static moment coefficients (cl, cm, cn) at the flow angles (rad) with controls u (rad)."""
    return model.static(alpha_t, phi_a, *deflections(*u))[3:]


def control_jacobian(model: AeroModel, alpha_t: float, phi_a: float, u, h: float = 1e-6):
    """d(cl, cm, cn)/d(dx, dy, dz) per rad by central differences (rows: moments)."""
    cols = []
    for j in range(3):
        up = list(u)
        dn = list(u)
        up[j] += h
        dn[j] -= h
        mp, mn = moments(model, alpha_t, phi_a, up), moments(model, alpha_t, phi_a, dn)
        cols.append([(a - b) / (2.0 * h) for a, b in zip(mp, mn)])
    return [[cols[j][i] for j in range(3)] for i in range(3)]


def _solve3(a, b):
    """x with a x = b for a 3x3 matrix (Cramer's rule; a is far from singular here)."""
    def det(m):
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    d = det(a)
    out = []
    for j in range(3):
        m = [[b[i] if k == j else a[i][k] for k in range(3)] for i in range(3)]
        out.append(det(m) / d)
    return out


def trim(model: AeroModel, alpha_t: float, phi_a: float, tol: float = 1e-13,
         max_iter: int = 30) -> tuple[float, float, float]:
    """Trim controls (dx, dy, dz), rad, at total angle of attack and aero roll (rad).

    Raises RuntimeError if Newton's method does not bring max |moment coefficient| below
    ``tol`` in ``max_iter`` iterations.
    """
    u = [0.0, 0.0, 0.0]
    for _ in range(max_iter):
        m = moments(model, alpha_t, phi_a, u)
        if max(abs(x) for x in m) < tol:
            return u[0], u[1], u[2]
        step = _solve3(control_jacobian(model, alpha_t, phi_a, u), [-x for x in m])
        u = [a + b for a, b in zip(u, step)]
    raise RuntimeError(f"no trim at alpha_t={alpha_t} rad, phi_a={phi_a} rad")
