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


def level_flight_state(plant: MrvPlant, h_ft: float, v_fps: float) -> tuple[list[float], tuple]:
    """Trimmed level flight at (h, V), wings level, heading east: the angle of attack whose
    normal force balances weight less centrifugal relief (plant aero, trim elevons) and the
    elevon angles of that trim."""
    aero = AeroModel(plant.settings.vehicle_cg_frac, mach=plant.settings.aero_mach,
                     scale_cn=plant.settings.aero_scale_cn, scale_cm=plant.settings.aero_scale_cm,
                     scale_ctrl=plant.settings.aero_scale_ctrl)
    r = EARTH_RADIUS_FT + h_ft
    need = MASS.mass_slug * (MU_EARTH_FT3_S2 / r**2 - v_fps**2 / r)
    qs = 0.5 * density_slug_ft3(h_ft) * v_fps**2 * GEOMETRY.s_ref_ft2
    alpha = 0.0
    for _ in range(20):  # fixed point on the nearly linear lift, slope CN_alpha(0) = 2.47 /rad
        cx, _, cz = aero.static(alpha, 0.0, *deflections(*trim(aero, alpha, 0.0)))[:3]
        lift = -qs * (cz * math.cos(alpha) - cx * math.sin(alpha))
        alpha += (need - lift) / (qs * 2.47)
    d = deflections(*trim(aero, alpha, 0.0))
    y = MrvPlant.initial_state(h_ft, v_fps, 0.0)
    # pitch the body up by alpha about its y axis, velocity unchanged
    c = np.array(quat_to_dcm(*y[6:10]))
    ca, sa = math.cos(alpha), math.sin(alpha)
    rot = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])  # body' -> body
    y[6:10] = list(dcm_to_quat((c @ rot.T).tolist()))
    return y, d
