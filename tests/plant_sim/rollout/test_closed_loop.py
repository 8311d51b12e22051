"""Seed 001 roll-out plant under the thesis' own heading and ground-path controllers (float).

A plant-side check that the calibrated vehicle is the plant the thesis designed for: the
section 3.2-3.4 model-inversion controllers and the section 4.2 ground-path controller,
continuous, with a 1000 rad/s roll-off on the improper heading controllers, Tustin at 1 kHz
(ground path at 100 Hz), in plain floating point. The brakes are a torque test double that
applies a symmetric 1500 N m from 2 s plus the differential command (right minus left), so
the test exercises the vehicle, not the hydraulics (those are another module's tests).

The ground-path gain: the printed ``C_y = 172 (s+0.68)/(s+3)`` does not give the printed
phase margin 67.7 deg at 1.23 rad/s with ``G = 34/(s(s+0.68))``; ``L = K 34/(s(s+3))`` has
|L(1.23j)| = 1 for K 34 = 4.0, i.e. ``K = 0.1176``, which is also the gain of the printed
discrete ``Cd_y = 0.11751 (z - 0.9993)/...``. So K = 4/34 here.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.signal

from plant_sim.rollout.model import RolloutConfig, RolloutPlant
from tests.plant_sim.rollout.test_vehicle import TorqueBrake

DT = 1e-3
NUM = ((1.0, 2.5), (1.0, 0.8939, 0.7089), (1.0, 0.6772, 5.353))  # common numerator, 3.2-3.4


class _Discrete:
    """Float state-space filter from a continuous TF by Tustin (test reference only)."""

    def __init__(self, num, den, dt):
        a, b, c, d = scipy.signal.tf2ss(num, den)
        ad, bd, cd, dd, _ = scipy.signal.cont2discrete((a, b, c, d), dt, method="bilinear")
        self.a, self.b, self.c, self.d = ad, bd[:, 0], cd[0], float(dd[0, 0])
        self.x = np.zeros(ad.shape[0])

    def step(self, e: float) -> float:
        y = float(self.c @ self.x) + self.d * e
        self.x = self.a @ self.x + self.b * e
        return y


def _heading(k: float, den_factors) -> _Discrete:
    num = np.array([k])
    for f in NUM:
        num = np.polymul(num, f)
    den = np.array([1.0, 0.0])
    for f in den_factors:
        den = np.polymul(den, f)
    return _Discrete(num, np.polymul(den, [1e-3, 1.0]), DT)


def _fly(cfg: RolloutConfig, axes: str) -> dict:
    cs = _heading(2.9238, ((1.0, 0.7821), (1.0, 0.6682, 5.265)))  # 3.2 steering
    cr = _heading(-12.74, ((1.0, 0.6907), (1.0, 0.6491, 5.316)))  # 3.4 rudder (G < 0)
    cb = _heading(95725.0, ((1.0, 0.7349), (1.0, 0.6413, 5.155)))  # 3.3 brake, N m/rad
    k_y = 4.0 / 34.0
    cy = _Discrete([k_y, k_y * 0.68], [1.0, 3.0], 10 * DT)  # 4.2 ground path, 100 Hz
    bl, br = TorqueBrake(), TorqueBrake()
    p = RolloutPlant(cfg, DT, brakes=(bl, br))
    psi_ref = 0.0
    nose = 0.0
    k = 0
    while not p.stopped and p.t_s < 40.0:
        if k % 10 == 0:
            psi_ref = cy.step(-p.y_m)
        e = psi_ref - p.psi_rad
        ds = cs.step(e) if "s" in axes else 0.0
        dr = cr.step(e) if "r" in axes else 0.0
        dc = cb.step(e) if "b" in axes else 0.0
        base = 1500.0 if p.t_s >= 2.0 else 0.0  # chapter 5: brakes at 2 s
        bl.torque = max(0.0, base - 0.5 * dc) if base else 0.0
        br.torque = max(0.0, base + 0.5 * dc) if base else 0.0
        p.step(0.0, 0.0, ds, dr)
        nose = max(nose, abs(p.nose_y_m))
        k += 1
    return {"nose": nose, "psi_deg": math.degrees(p.psi_rad), "stopped": p.stopped,
            "x": p.x_m, "locks": p.wheel_lock_events}


def test_three_axes_hold_the_centre_line_in_the_chapter_5_gust():
    # chapter 5: touchdown at 50 m/s, gust of U_de = 50 ft/s at 3 s, dry runway. MIL-HDBK-1797
    # "desired": nose wheel within 10 ft (3.05 m); the thesis reports ~0.6 m and a final
    # heading of -0.05 deg. Measured here: ~0.17 m, -0.003 deg (bound: the corridor, 0.5 deg).
    r = _fly(RolloutConfig(), "srb")
    assert r["stopped"] and r["locks"] == 0
    assert r["nose"] < 3.05
    assert abs(r["psi_deg"]) < 0.5


def test_castoring_nose_wheel_is_carried_by_rudder_and_brakes():
    # fail-operative (chapter 5): steering fails at touchdown and castors; rudder and
    # differential brakes keep the nose wheel in the desired corridor through the gust
    r = _fly(RolloutConfig(steer_fail_t_s=0.0), "rb")
    assert r["stopped"] and r["nose"] < 3.05
