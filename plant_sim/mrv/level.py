"""Trimmed level flight of the seed 003 plant: the initial state of the short level-flight
manoeuvre runs (section 7: "after the vehicle is in level flight ..."), flown from 80 kft so
that a run needs seconds, not the whole entry."""

from __future__ import annotations

import math

import numpy as np

from plant_sim.atmosphere import density_slug_ft3
from plant_sim.mrv.aero import AeroModel
from plant_sim.mrv.model import MrvPlant, dcm_to_quat, quat_to_dcm
from plant_sim.mrv.params import EARTH_RADIUS_FT, GEOMETRY, MASS, MU_EARTH_FT3_S2
from plant_sim.mrv.trim import deflections, trim

ALPHA_MAX_DEG = 22.5   #: the controller's aero tables end there (fsw/apps/mrv/coefficients.py grid)
LIFT_TOL = 1e-6        #: [C] converged: |lift - need| below this fraction of need (trimmed starts: ~1e-15)


def _lift(aero: AeroModel, qs: float, alpha: float, d) -> float:
    """Lift (lbf, up) at alpha (rad) with the elevons ``d`` (rad): -(Z cos alpha - X sin alpha)."""
    cx, _, cz = aero.static(alpha, 0.0, *d)[:3]
    return -qs * (cz * math.cos(alpha) - cx * math.sin(alpha))


def level_flight_state(plant: MrvPlant, h_ft: float, v_fps: float) -> tuple[list[float], tuple]:
    """Trimmed level flight at (h, V), wings level, heading east: the angle of attack whose
    normal force balances weight less centrifugal relief (plant aero, trim elevons) and the
    elevon angles of that trim.

    Raises RuntimeError when there is none: the pitch trim fails, the lift iteration does not
    converge (``LIFT_TOL``), or it ends outside 0 < alpha <= ``ALPHA_MAX_DEG`` (below orbital
    speed a level trim needs positive lift)."""
    aero = AeroModel(plant.settings.vehicle_cg_frac, mach=plant.settings.aero_mach,
                     scale_cn=plant.settings.aero_scale_cn, scale_cm=plant.settings.aero_scale_cm,
                     scale_ctrl=plant.settings.aero_scale_ctrl)
    r = EARTH_RADIUS_FT + h_ft
    need = MASS.mass_slug * (MU_EARTH_FT3_S2 / r**2 - v_fps**2 / r)
    qs = 0.5 * density_slug_ft3(h_ft) * v_fps**2 * GEOMETRY.s_ref_ft2
    alpha = 0.0
    for _ in range(20):  # fixed point on the nearly linear lift, slope CN_alpha(0) = 2.47 /rad
        alpha += (need - _lift(aero, qs, alpha, deflections(*trim(aero, alpha, 0.0)))) / (qs * 2.47)
    d = deflections(*trim(aero, alpha, 0.0))
    miss = abs(need - _lift(aero, qs, alpha, d))
    if not (miss <= LIFT_TOL * abs(need) and 0.0 < alpha <= math.radians(ALPHA_MAX_DEG)):
        raise RuntimeError(f"no level trim at h={h_ft:g} ft, V={v_fps:g} ft/s: alpha "
                           f"{math.degrees(alpha):.2f} deg, lift short by {miss:.3g} lbf")
    y = MrvPlant.initial_state(h_ft, v_fps, 0.0)
    # pitch the body up by alpha about its y axis, velocity unchanged
    c = np.array(quat_to_dcm(*y[6:10]))
    ca, sa = math.cos(alpha), math.sin(alpha)
    rot = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])  # body' -> body
    y[6:10] = list(dcm_to_quat((c @ rot.T).tolist()))
    return y, d
