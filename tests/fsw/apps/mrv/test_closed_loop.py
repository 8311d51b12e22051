"""The fixed-point DI chain against its float reference in closed loop (in process): the same
6-DOF plant, the same quantised sensor words (``plant_sim.mrv.sensors``), the level-flight
roll manoeuvre of section 7 from a trimmed start at 80 kft (``tools.mrv.sim``), 5 ms ticks
(fast every tick, slow every 2nd, guidance every 10th). Bounds: trajectory (phi, alpha,
beta) within 0.007 deg and elevon deflections within 0.05 deg of the float run over the whole
manoeuvre: twice what was measured (phi 0.0035, alpha 0.0028, beta 0.0003 deg; elevons
0.025 deg), the margin for the float reference's platform arithmetic (numpy solve and trig),
not for the fixed-point chain, which is deterministic; the roll itself reaches 90 % of the
step within 1.3 x the model's rise time."""

from __future__ import annotations

import math

import numpy as np

from fsw.apps.mrv.controller import MrvController
from fsw.apps.mrv.flow import bam_to_angle
from fsw.apps.mrv.modes import GUIDE
from fsw.apps.mrv.scales import ANGLE_Q, DEFL_Q
from plant_sim.mrv.model import MrvPlant
from plant_sim.mrv.sensors import Sensors
from tools.mrv.reference import DIReference, Measurement, euler_alpha_beta
from tools.mrv.sim import GUIDANCE_EVERY, SLOW_EVERY, SUBSTEPS, TICK_S, level_flight_state

DEG = math.pi / 180.0


def fly(fixed: bool, steps=((0.5, 90.0),), duration_s: float = 3.5):
    plant = MrvPlant(None, dt_s=TICK_S / SUBSTEPS)
    y, d_trim = level_flight_state(plant, 80_000.0, 9_000.0)
    plant.state = y
    for i in range(4):
        plant.servos.angle[i] = d_trim[i]
    sensors = Sensors()
    ctrl = MrvController() if fixed else DIReference()
    if fixed:
        ctrl.modes.phase = GUIDE
        ctrl.beta_from_cmd = True
    n = round(duration_s / TICK_S) + 1
    xs, ds = np.zeros((n, 3)), np.zeros((n, 4))
    phi_c = 0.0
    raw0 = sensors.measure(plant.truth())
    if not fixed:
        ctrl.set_commands(0.0, euler_alpha_beta(Measurement.from_sensors(sensors.decode(raw0)))[1], 0.0)
    else:
        ctrl.slow_loop.x_cmd[1] = bam_to_angle(ctrl.flow._cordic.step(raw0["w_fps"], raw0["u_fps"]))
    for k in range(n):
        raw = sensors.measure(plant.truth())
        m = Measurement.from_sensors(sensors.decode(raw))
        for t_s, val in steps:
            if abs(k * TICK_S - t_s) < 0.5 * TICK_S:
                phi_c = val * DEG
        if fixed:
            g = [raw[s] for s in ("p_rad_s", "q_rad_s", "r_rad_s", "u_fps", "v_fps", "w_fps",
                                  "c31", "c32", "c33", "h_ft", "hdot_fps", "vh_fps", "qbar_psf")]
            p, q, r, u, v, w, c31, c32, c33, h, hd, vh, qb = g
            ctrl.phi_cmd = ANGLE_Q.from_float(phi_c)
            ctrl.locate(u, v, w)
            if k % GUIDANCE_EVERY == 0:
                ctrl.guidance(h, hd, vh, c32, c33, qb)
            if k % SLOW_EVERY == 0:
                ctrl.slow(u, v, w, c31, c32, c33, qb)
            ctrl.fast(p, q, r, qb, h, True, True)
            cmd = [x * DEFL_Q.lsb for x in ctrl.fast_loop.d]
        else:
            if k % GUIDANCE_EVERY == 0:
                ctrl.guidance(m, phi_c, 0.0)
            if k % SLOW_EVERY == 0:
                ctrl.slow(m, SLOW_EVERY * TICK_S)
            cmd = list(ctrl.fast(m))
        xs[k] = euler_alpha_beta(m)
        ds[k] = cmd
        if k < n - 1:
            for _ in range(SUBSTEPS):
                plant.step(cmd)
    return xs, ds


def test_fixed_point_chain_flies_the_roll_like_the_float_reference():
    xf, df = fly(True)
    xr, dr = fly(False)
    assert np.degrees(np.max(np.abs(xf - xr))) <= 0.007      # measured 0.0035 (phi)
    assert np.degrees(np.max(np.abs(df - dr))) <= 0.05       # measured 0.025
    # and the roll happened: 90 % of the 90 deg step within 1.3 x the model's 3.89 / wn
    reach = np.nonzero(np.degrees(xf[:, 0]) >= 81.0)[0]
    assert reach.size and (reach[0] * TICK_S - 0.5) <= 1.3 * 3.89 / (3 * math.sqrt(10)) + 0.2
