"""Why the 70 % CG vehicle departs in the -15 deg sideslip (README, seed 003), in process
(float reference controller, 6-DOF plant, level flight at 80 kft / 9,000 ft/s).

The document (section 7) says of the 70 % case that "the control system was able to fly the
required profile" with "an error in the achieved angle of attack and angle of sideslip". On
the notes' analytic aero model the error is the low-frequency gain of a moment error (the
proof in ``test_proofs.py``): the controller keeps its 69 % tables, so the rate loop leaves
``r - r_c = dN / (I_z k)`` and the desired dynamics settle where
``beta = beta_c + 2 zeta qbar S L dCn(beta) / (I_z k wn)``, dCn the wind-plane moment
difference of the 70 % and 69 % models (phi_a = 90 deg). For beta_c = +10 deg that is
11.65 deg; for -15 deg, 17.8 deg, where the 70 % model needs 20.6 deg of elevon to trim
(limit 20 deg, Table 7-1): no steady state within the elevons' authority, so the vehicle
departs. This model's static instability grows with total alpha faster than the document's
vehicle's did: the document's outcome is not reproduced, and this test pins down the reason.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant_sim.mrv.aero import AeroModel, wind_plane
from plant_sim.mrv.params import ACTUATOR, GEOMETRY, MASS
from plant_sim.mrv.settings import MrvSettings
from plant_sim.mrv.trim import trim
from tools.mrv import sim
from tools.mrv.analysis import desired_wn
from tools.mrv.reference import ControllerConfig

SLIPS = (sim.Step(0.5, 2, 10.0), sim.Step(4.5, 2, -15.0))


def predicted_beta(beta_c_deg: float, qbar_psf: float, cg_frac: float = 0.70) -> float:
    """Steady sideslip (deg) of the vehicle with its CG at ``cg_frac`` under the 69 %
    controller (module docstring)."""
    cfg = ControllerConfig()
    m69, m70 = AeroModel(0.69), AeroModel(cg_frac)
    gain = 2 * cfg.zeta * qbar_psf * GEOMETRY.s_ref_ft2 * GEOMETRY.l_ref_ft / (
        MASS.izz_slug_ft2 * cfg.k_rate * desired_wn(qbar_psf))
    b = math.radians(abs(beta_c_deg))
    x = b
    for _ in range(100):   # contraction: the slope of gain * dCn is ~0.2 here
        x = b + gain * (wind_plane(m70, x, math.pi / 2)[1] - wind_plane(m69, x, math.pi / 2)[1])
    return math.copysign(math.degrees(x), beta_c_deg)


def test_cg70_departs_in_the_minus_15_sideslip_for_want_of_trim_authority():
    res = sim.run(sim.Scenario("cg70", SLIPS, 6.5), MrvSettings.from_overrides({"vehicle.cg_frac": 0.70}))
    q0 = float(res.qbar_psf[0])
    k = (res.t > 4.3) & (res.t <= 4.5)
    beta_10 = float(np.degrees(np.mean(res.x[k, 2])))
    # +10 deg: held, at the predicted steady state (alpha 1.8 deg adds to the total angle:
    # measured 11.77 against 11.65)
    assert abs(beta_10 - predicted_beta(10.0, q0)) <= 0.3, beta_10
    # -15 deg: the steady state would be 17.8 deg (total alpha 17.9 with alpha 1.8), where
    # trim alone takes 20 deg of the 20 deg limit: nothing left to manoeuvre or to hold
    # the unstable airframe with (at 69 % and 15 deg: 14.5 deg left)
    b15 = predicted_beta(-15.0, q0)
    assert -18.5 <= b15 <= -17.0
    a_t = math.hypot(math.radians(b15), float(np.mean(res.x[k, 1])))
    left = ACTUATOR.limit_deg - math.degrees(trim(AeroModel(0.70), a_t, math.pi / 2)[2])
    assert left < 0.5, left
    left69 = ACTUATOR.limit_deg - math.degrees(trim(AeroModel(0.69), math.radians(15.0), math.pi / 2)[2])
    assert left69 > 10.0, left69
    # and the vehicle departs (|beta| far past the command) within 1.5 s of the step
    after = res.t > 4.5
    assert np.max(np.abs(np.degrees(res.x[after, 2]))) > 30.0


def test_cg69_holds_the_same_sideslips():
    # the same prediction at 69 % is the command itself (no moment error), and it holds
    assert predicted_beta(-15.0, 3471.0, cg_frac=0.69) == pytest.approx(-15.0, abs=1e-9)
    res = sim.run(sim.Scenario("cg69", SLIPS, 6.5))
    k = res.t > 6.3
    assert abs(float(np.degrees(np.mean(res.x[k, 2]))) + 15.0) <= 0.3
