"""Random flight states for the mrv law tests: the plant's quantised sensor words and the
float reference's :class:`~tools.mrv.reference.Measurement` decoded from the same words."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from plant_sim.mrv.params import SENSOR_SCALES as S
from tools.mrv.reference import Measurement

DEG = math.pi / 180.0


def dcm_row3(phi: float, theta: float) -> tuple[float, float, float]:
    """Third row of C_b^n (body to NED) for roll phi, pitch theta (3-2-1 Euler)."""
    return -math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)


def words(speed, alpha_t, phi_a, rates, phi, theta, qbar, h, hdot, vh) -> dict[str, int]:
    """Sensor words (raw ints) of one state in physical units (ft, s, rad, psf)."""
    u = speed * math.cos(alpha_t)
    v = speed * math.sin(alpha_t) * math.sin(phi_a)
    w = speed * math.sin(alpha_t) * math.cos(phi_a)
    c31, c32, c33 = dcm_row3(phi, theta)
    raw = {"p": rates[0] / S.rate_rad_s, "q": rates[1] / S.rate_rad_s, "r": rates[2] / S.rate_rad_s,
           "u": u / S.vel_fps, "v": v / S.vel_fps, "w": w / S.vel_fps,
           "c31": c31 / S.dcm, "c32": c32 / S.dcm, "c33": c33 / S.dcm,
           "h": h / S.h_ft, "hdot": hdot / S.hdot_fps, "vh": vh / S.vel_fps, "qbar": qbar / S.qbar_psf}
    return {k: int(round(x)) for k, x in raw.items()}


def measurement(wd: dict[str, int]) -> Measurement:
    """The float reference's input decoded from the words."""
    return Measurement(wd["p"] * S.rate_rad_s, wd["q"] * S.rate_rad_s, wd["r"] * S.rate_rad_s,
                       wd["u"] * S.vel_fps, wd["v"] * S.vel_fps, wd["w"] * S.vel_fps,
                       wd["c31"] * S.dcm, wd["c32"] * S.dcm, wd["c33"] * S.dcm,
                       wd["h"] * S.h_ft, wd["hdot"] * S.hdot_fps, wd["vh"] * S.vel_fps,
                       wd["qbar"] * S.qbar_psf)


@st.composite
def flight_states(draw, max_alpha_t_deg: float = 21.0):
    """Sensor words over the envelope of section 7: speed 3-12.5 kft/s, aT <= 21 deg, any
    aero roll, rates +-2 rad/s, any roll, pitch +-40 deg, qbar 5-12,000 psf."""
    f = st.floats
    return words(draw(f(3000.0, 12500.0)), draw(f(0.0, max_alpha_t_deg)) * DEG,
                 draw(f(-180.0, 180.0)) * DEG,
                 (draw(f(-2.0, 2.0)), draw(f(-2.0, 2.0)), draw(f(-2.0, 2.0))),
                 draw(f(-180.0, 180.0)) * DEG, draw(f(-40.0, 40.0)) * DEG,
                 draw(f(5.0, 12000.0)), draw(f(60_000.0, 300_000.0)), draw(f(-3000.0, 500.0)),
                 draw(f(3000.0, 12500.0)))


def array(xs) -> np.ndarray:
    return np.array(xs, dtype=float)
