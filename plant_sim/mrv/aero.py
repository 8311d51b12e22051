"""Analytic hypersonic aerodynamics of the cone / cruciform strake / elevon vehicle (seed 003).

The document's HyTex data base (CFD plus the flight-tested vehicle's wind-tunnel data) is not
public; this is the analytic model of the design notes (section 2), built so that it behaves
as the document says: neutrally stable at zero angle of attack with the CG at 69 %, less stable
as the angle of attack grows, unstable everywhere at 70 %, with induced roll and roll-yaw
coupling at high angle of attack. It serves both the plant (with damping and the multiplicative
model errors of section 7) and the design-time trim tables (static, nominal, at the
controller's CG).

Body axes x forward, y right, z down, origin at the CG. Coefficients: force ``F = qbar S_ref
(cx, cy, cz)``, moment about the CG ``M = qbar S_ref L_ref (cl, cm, cn)`` (dimensionless).
Inputs: body velocity relative to the air (u, v, w) in ft/s, body rates (p, q, r) in rad/s,
elevon angles (right, left, top, bottom) in rad.

Parts
-----
* **Cone** (sharp, half angle theta_c), modified Newtonian ``Cp = Cp_max (n.V_hat)^2`` on the
  windward side, 0 in the shadow, integrated in closed form (:func:`cone_coefficients`)::

      a = sin(theta_c) cos(aT),  b = cos(theta_c) sin(aT)
      phi* = pi if aT <= theta_c else acos(-tan(theta_c) / tan(aT))
      CN = Cp_max / (pi tan theta_c) [a^2 sin phi* + a b (phi* + sin phi* cos phi*)
                                      + b^2 (sin phi* - sin^3 phi* / 3)]
      CA = Cp_max / pi [a^2 phi* + 2 a b sin phi* + b^2 (phi* + sin phi* cos phi*) / 2] + CA0

  The transverse force acts where it crosses the axis, 2/3 l_c / cos^2 theta_c from the nose
  at every angle of attack (:attr:`~plant_sim.mrv.params.Geometry.cone_cp_station_ft`).
* **Eight plates** (four strakes, four elevons), first-order piston theory, Mach frozen at 8 as
  the document's tables: a plate of area A and unit normal n has incidence
  ``eta = n.V_hat (+ ((omega x r).n) / V with damping)`` and carries
  ``F = -qbar sigma (4 / M) eta A n`` at its centroid r. Elevon normals tilt with the
  deflection d: ``n = cos(d) n0 + sin(d) e_x`` (n0 = +z for right/left, +y for top/bottom), so
  a positive deflection adds incidence: positive ``daatk`` pitches nose down, positive
  ``dasds`` yaws nose right, positive ``ddatk = d_r - d_l`` rolls left (negative p').
  Piston theory holds for M sin(eta) <~ 1 (eta <~ 7 deg at M 8): beyond that the fins are
  linear by choice (notes: Newtonian or tangent-wedge fins would move the neutral point aft
  with alpha, the wrong trend).
* **Leeward shielding** of each plate, ``sigma = 1 - depth S(aT) max(0, -cos(psi_k - psi_w))^2``,
  psi_w the cross-flow direction (90 deg - phia), S a half cosine from theta_c to 3 theta_c.
* **Damping** (plant only; the controller's model (4-4) has none): the plates' rotation term
  above and the cone by strip theory, the cone's local cross-flow incidence
  ``(omega x s e_x)_perp / V`` acting on its linear normal-force distribution
  ``dCN/ds = Cp_max cos^2(theta_c) 2 s / l_c^2``: ``Cm_q = -2 Cp_max cos^2(theta_c) I2 / L^2``
  (per q L / 2V; -0.192 at 69 %), ``I2 = int (2 s / l_c^2) (x_cg - s)(x_cg - s / cos^2 theta_c) ds``.

Model errors (section 7: "each parameter of the aerodynamic model can be perturbed by a
multiplicative factor"): ``scale_cn`` multiplies the transverse force of the undeflected
airframe, ``scale_cm`` its moment about the CG, ``scale_ctrl`` the elevon increment (force and
moment, the deflected elevons less the undeflected ones). Damping is never scaled.
"""

from __future__ import annotations

import math

from plant_sim.mrv.params import GEOMETRY, MACH_REF, SHIELDING, Geometry, ShieldingParams, pitot_cp_max

#: Plate roll positions, rad: right (+y), bottom (+z), left (-y), top (-z).
PSI_RIGHT, PSI_BOTTOM, PSI_LEFT, PSI_TOP = 0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi
#: Elevon order everywhere in this package: right, left, top, bottom (document section 5).
ELEVON_PSI = (PSI_RIGHT, PSI_LEFT, PSI_TOP, PSI_BOTTOM)


def flow_angles(u: float, v: float, w: float) -> tuple[float, float]:
    """Total angle of attack aT = acos(u / V) and aerodynamic roll phia = atan2(v, w), rad."""
    return math.atan2(math.hypot(v, w), u), math.atan2(v, w)


def velocity_direction(alpha_t: float, phi_a: float) -> tuple[float, float, float]:
    """Unit body velocity (u, v, w) / V for total angle of attack and aerodynamic roll (rad)."""
    s = math.sin(alpha_t)
    return math.cos(alpha_t), s * math.sin(phi_a), s * math.cos(phi_a)


def cone_coefficients(alpha_t: float, theta_c: float, cp_max: float) -> tuple[float, float]:
    """Modified-Newtonian sharp cone: normal and axial force coefficients (S_ref = base area).

    ``alpha_t`` and ``theta_c`` in rad, 0 <= alpha_t <= 180 deg (a tumbling plant stays
    defined; beyond 90 deg the base, not modelled, would be windward). Returns (CN, CA) without the
    base/friction axial term CA0. CN is along the cross-flow, opposite to it (a lift for a
    positive angle of attack).
    """
    a = math.sin(theta_c) * math.cos(alpha_t)
    b = math.cos(theta_c) * math.sin(alpha_t)
    if b <= abs(a):  # fully wetted (a >= b) or, flying base first, fully shadowed
        phi = math.pi if a >= 0.0 else 0.0
    else:
        phi = math.acos(-a / b)
    s, c = math.sin(phi), math.cos(phi)
    cn = cp_max / (math.pi * math.tan(theta_c)) * (
        a * a * s + a * b * (phi + s * c) + b * b * (s - s**3 / 3.0)
    )
    ca = cp_max / math.pi * (a * a * phi + 2.0 * a * b * s + b * b * 0.5 * (phi + s * c))
    return cn, ca


def shielding_onset(alpha_t: float, theta_c: float, shield: ShieldingParams = SHIELDING) -> float:
    """S(aT): 0 up to start x theta_c, half cosine to 1 at full x theta_c, 1 beyond."""
    a0 = shield.start_cone_angles * theta_c
    a1 = shield.full_cone_angles * theta_c
    if alpha_t <= a0:
        return 0.0
    if alpha_t >= a1:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * (alpha_t - a0) / (a1 - a0)))


def cone_damping_integrals(geom: Geometry, cg_station_ft: float) -> tuple[float, float]:
    """Strip-theory integrals of the cone about the CG, ft and ft^2 (closed form).

    ``I1 = int_0^l (2 s / l^2)(x_cg - s) ds = x_cg - 2 l / 3`` and
    ``I2 = int_0^l (2 s / l^2)(x_cg - s)(x_cg - s / c) ds = x_cg^2 - 2/3 x_cg l (1 + 1/c) + l^2 / (2c)``,
    c = cos^2(theta_c), x_cg the CG station.
    """
    length = geom.cone_length_ft
    c = math.cos(geom.cone_half_angle_rad) ** 2
    x = cg_station_ft
    i1 = x - 2.0 * length / 3.0
    i2 = x * x - 2.0 / 3.0 * x * length * (1.0 + 1.0 / c) + length * length / (2.0 * c)
    return i1, i2


class AeroModel:
    """Force and moment coefficients of the vehicle about a CG at ``cg_frac`` of the length.

    ``mach`` sets Cp_max and the piston-theory slope 4/M (8: the document's tables);
    ``damping`` adds the rotation terms (plant: True; the flight model (4-4): False);
    ``scale_*`` are the multiplicative model errors described in the module docstring.

    The eight plates sit at four roll positions (a strake and the elevon behind it at each,
    sharing the position's shielding). The right / left positions have normals +z and lie on
    the y axis; turned 90 deg about x (``y' = -z, z' = y``) the top / bottom positions are such
    a pair too, with their own elevons. :meth:`_pair` is that pair in its own axes, and
    :meth:`coefficients` (four calls per 1 ms RK4 step of the plant) calls it twice: once in
    body axes, once in the turned ones, and turns the second result back. Moments are summed
    in ft and divided by L_ref once.
    """

    __slots__ = ("geom", "shield", "cg_station_ft", "mach", "cp_max", "piston", "damping",
                 "scale_cn", "scale_cm", "scale_ctrl", "_plate", "_cone_arm", "_cone_i1",
                 "_cone_i2", "_cone_kf", "_cone_km", "_lref")

    def __init__(self, cg_frac: float = 0.69, mach: float = MACH_REF, damping: bool = False,
                 scale_cn: float = 1.0, scale_cm: float = 1.0, scale_ctrl: float = 1.0,
                 geom: Geometry = GEOMETRY, shield: ShieldingParams = SHIELDING) -> None:
        self.geom = geom
        self.shield = shield
        self.cg_station_ft = cg_frac * geom.length_ft
        self.mach = mach
        self.cp_max = pitot_cp_max(mach)
        self.piston = 4.0 / mach
        self.damping = damping
        self.scale_cn = scale_cn
        self.scale_cm = scale_cm
        self.scale_ctrl = scale_ctrl
        self._lref = geom.l_ref_ft
        self._cone_arm = self.cg_station_ft - geom.cone_cp_station_ft
        self._cone_i1, self._cone_i2 = cone_damping_integrals(geom, self.cg_station_ft)
        c2 = math.cos(geom.cone_half_angle_rad) ** 2
        self._cone_kf = -self.cp_max * c2 * self._cone_i1   # cone damping force per (rate / V)
        self._cone_km = -self.cp_max * c2 * self._cone_i2   # and moment (ft) per (rate / V)
        s_ref = geom.s_ref_ft2
        (s_station, s_radius), (e_station, e_radius) = geom.strake_centroid, geom.elevon_centroid
        # strake, then elevon: centroid station from the CG (ft, forward positive), centroid
        # radius (ft), piston slope times area (4/M) A / S_ref; the same at every roll position
        self._plate = (self.cg_station_ft - s_station, s_radius, self.piston * geom.strake_area_ft2 / s_ref,
                       self.cg_station_ft - e_station, e_radius, self.piston * geom.elevon_area_ft2 / s_ref)

    @property
    def cone_cm_q(self) -> float:
        """Cone pitch damping per (q L_ref / 2V), strip theory: -0.192 at 69 %."""
        return 2.0 * self._cone_km / self._lref**2

    @property
    def plate_cm_q(self) -> float:
        """Plates' pitch damping per (q L_ref / 2V): -2 sum (4/M)(A/S)(x_k / L)^2 over the
        four horizontal plates (-0.066 at 69 %)."""
        xs, _, ks, xe, _, ke = self._plate
        return -4.0 * (ks * xs * xs + ke * xe * xe) / self._lref**2

    def _pair(self, ux: float, uz: float, ey: float, depth: float, p: float, q: float,
              r: float, d_plus: float, d_minus: float) -> tuple:
        """The strakes and elevons at +y (elevon ``d_plus``) and -y (``d_minus``), normals +z,
        in axes where they are so: unit velocity x and z components ``ux``, ``uz``, cross-flow
        direction y component ``ey`` (0 without cross flow), shielding ``depth``, rates (rad/s),
        deflections (rad). Returns (fz, mx, my) of the undeflected plates, (fx, fz, mx, my, mz)
        of the control increment and (fx, fz, mx, my, mz) of the damping times V (ft/s); forces
        per qbar S_ref, moments per qbar S_ref in ft (horizontal plates carry no y force, and
        undeflected ones no x force nor z moment)."""
        xs, rs, ks0, xe, re, ke0 = self._plate
        fz0 = mx0 = my0 = 0.0
        fxc = fzc = mxc = myc = mzc = 0.0
        fxd = fzd = mxd = myd = mzd = 0.0
        damping = self.damping
        for side, d in ((1.0, d_plus), (-1.0, d_minus)):
            lee = -side * ey
            sigma = 1.0 - depth * lee * lee if lee > 0.0 else 1.0
            ks, ke = -sigma * ks0, -sigma * ke0
            ys, ye = side * rs, side * re
            # undeflected: incidence uz, force along +z at (x, y, 0)
            fs, fe = ks * uz, ke * uz
            fz0 += fs + fe
            mx0 += ys * fs + ye * fe
            my0 -= xs * fs + xe * fe
            # deflected elevon, normal (sin d, 0, cos d)
            sd, cd = math.sin(d), math.cos(d)
            f1 = ke * (sd * ux + cd * uz)
            gx, gz = f1 * sd, f1 * cd - fe
            fxc += gx
            fzc += gz
            mxc += ye * gz
            myc -= xe * gz
            mzc -= ye * gx
            if damping:
                # velocity of the centroid from rotation, omega x r, along the normal
                fd = ks * (p * ys - q * xs)
                fzd += fd
                mxd += ys * fd
                myd -= xs * fd
                fd = ke * ((p * ye - q * xe) * cd - r * ye * sd)
                hx, hz = fd * sd, fd * cd
                fxd += hx
                fzd += hz
                mxd += ye * hz
                myd -= xe * hz
                mzd -= ye * hx
        return fz0, mx0, my0, fxc, fzc, mxc, myc, mzc, fxd, fzd, mxd, myd, mzd

    def coefficients(self, u: float, v: float, w: float, p: float, q: float, r: float,
                     d_r: float, d_l: float, d_t: float, d_b: float
                     ) -> tuple[float, float, float, float, float, float]:
        """(cx, cy, cz, cl, cm, cn) at body velocity (ft/s), rates (rad/s), elevons (rad)."""
        speed = math.sqrt(u * u + v * v + w * w)
        ux, uy, uz = u / speed, v / speed, w / speed
        cross = math.hypot(uy, uz)
        alpha_t = math.atan2(cross, ux)
        geom = self.geom
        # cone, static
        cn_c, ca_c = cone_coefficients(alpha_t, geom.cone_half_angle_rad, self.cp_max)
        if cross > 0.0:
            ey, ez = uy / cross, uz / cross
            sy, sz = ey, ez
        else:
            ey, ez = 0.0, 1.0
            sy = sz = 0.0          # no cross flow: no leeward side
        depth = self.shield.depth * shielding_onset(alpha_t, geom.cone_half_angle_rad, self.shield)
        # right / left in body axes; top / bottom in the turned axes (y' = -z, z' = y: the
        # rates q' = -r, r' = q), their results turned back (y = z', z = -y')
        (fz0, mx0, my0, fxc, fzc, mxc, myc, mzc,
         fxd, fzd, mxd, myd, mzd) = self._pair(ux, uz, sy, depth, p, q, r, d_r, d_l)
        (fy0, tmx0, mz0, txc, fyc, tmxc, tmzc, tmyc,
         txd, fyd, tmxd, tmzd, tmyd) = self._pair(ux, uy, -sz, depth, p, -r, q, d_t, d_b)
        mx0 += tmx0
        fxc += txc
        mxc += tmxc
        myc += tmyc
        mzc -= tmzc
        fxd += txd
        mxd += tmxd
        myd += tmyd
        mzd -= tmzd
        mz0 = -mz0
        # the cone's transverse force at its centre of pressure
        arm = self._cone_arm
        fy0 -= cn_c * ey
        fz0 -= cn_c * ez
        my0 += arm * cn_c * ez
        mz0 -= arm * cn_c * ey
        if self.damping:
            kf, km = self._cone_kf, self._cone_km
            fyd += kf * r
            fzd -= kf * q
            myd += km * q
            mzd += km * r
        scn, scm, sct = self.scale_cn, self.scale_cm, self.scale_ctrl
        inv_v, inv_l = 1.0 / speed, 1.0 / self._lref
        return (-(ca_c + geom.ca0) + sct * fxc + inv_v * fxd,
                scn * fy0 + sct * fyc + inv_v * fyd,
                scn * fz0 + sct * fzc + inv_v * fzd,
                inv_l * (scm * mx0 + sct * mxc + inv_v * mxd),
                inv_l * (scm * my0 + sct * myc + inv_v * myd),
                inv_l * (scm * mz0 + sct * mzc + inv_v * mzd))

    def static(self, alpha_t: float, phi_a: float, d_r: float = 0.0, d_l: float = 0.0,
               d_t: float = 0.0, d_b: float = 0.0) -> tuple[float, float, float, float, float, float]:
        """Coefficients at zero body rates for total angle of attack and aero roll (rad)."""
        u, v, w = velocity_direction(alpha_t, phi_a)
        return self.coefficients(u, v, w, 0.0, 0.0, 0.0, d_r, d_l, d_t, d_b)


def wind_plane(model: AeroModel, alpha_t: float, phi_a: float) -> tuple[float, float]:
    """Normal force and pitching moment coefficients in the wind plane, elevons at zero.

    The wind plane holds the body axis and the velocity (aero roll ``phi_a``); its normal
    force is opposite the cross-flow direction e_w = (0, sin phi_a, cos phi_a) and its
    pitching moment is about e_x x e_w (positive: nose further into the wind, i.e. towards
    larger alpha_t).
    """
    c = model.static(alpha_t, phi_a)
    ey, ez = math.sin(phi_a), math.cos(phi_a)
    return -(c[1] * ey + c[2] * ez), c[4] * ez - c[5] * ey


def cm_alpha(model: AeroModel, alpha_t: float, phi_a: float, h: float = 1e-5) -> float:
    """Wind-plane static stability dCm/d(alpha_t), per rad, about the model's CG (central
    difference with step ``h`` rad; one-sided at alpha_t < h). Positive: unstable."""
    lo = max(alpha_t - h, 0.0)
    hi = lo + 2.0 * h
    return (wind_plane(model, hi, phi_a)[1] - wind_plane(model, lo, phi_a)[1]) / (hi - lo)


def neutral_point_frac(model: AeroModel, alpha_t: float, phi_a: float, h: float = 1e-5) -> float:
    """Neutral point (station where dCm/d(alpha_t) = 0) as a fraction of the length.

    A normal-force change dCN acting at station x_np gives dCm = dCN (x_cg - x_np) / L_ref
    about the CG, so ``x_np = x_cg - L_ref dCm / dCN`` (central differences in the wind plane).
    """
    lo = max(alpha_t - h, 0.0)
    hi = lo + 2.0 * h
    n1, m1 = wind_plane(model, hi, phi_a)
    n0, m0 = wind_plane(model, lo, phi_a)
    geom = model.geom
    return (model.cg_station_ft - geom.l_ref_ft * (m1 - m0) / (n1 - n0)) / geom.length_ft
