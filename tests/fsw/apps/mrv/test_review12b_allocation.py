"""Review of issue 12 (b): the elevon allocation's constraint (5-2) in saturation.

The issue asks for "elevon allocation with roll on all four and d_r - d_l = d_t - d_b"; the
README says "the allocation `d_r - d_l = d_t - d_b` exact". ``FastLoop._allocate`` clips each
deflection on its own at the limit, so as soon as one elevon of a pair saturates the two
pairs' differentials differ: the four deflections sent are then no longer a point of the
(5-3) mode space, and dx = ddatk = ddsds (the roll mode the inversion asked for) is flown as
two different rolls. ``test_laws.test_allocation_round_trip_is_exact`` draws |u| <= 0.125 rad,
so |d| <= 10.7 deg: it never reaches the 20 deg limit (Table 7-1).

Example (design notes section 2, (5-4/5-5)): pitch dy = 18 deg, roll dx = 8 deg, yaw 0:
d_r = 22 -> 20 deg (clipped), d_l = 14, d_t = +4, d_b = -4: d_r - d_l = 6, d_t - d_b = 8.
"""

from __future__ import annotations

import math

import pytest

from fsw.apps.mrv.controller import MrvController
from fsw.apps.mrv.scales import ANGLE_Q, DEFL_Q

LIM = DEFL_Q.from_float(math.radians(20.0))        # Table 7-1: +-20 deg (CTRL_LIM default)


@pytest.mark.parametrize("dx_deg, dy_deg, dz_deg", [(8.0, 18.0, 0.0), (-6.0, 0.0, -19.0),
                                                    (10.0, 16.0, 12.0)])
def test_saturated_allocation_keeps_d_r_minus_d_l_equal_to_d_t_minus_d_b(dx_deg, dy_deg, dz_deg):
    fl = MrvController().fast_loop
    fl.u[:] = [ANGLE_Q.from_float(math.radians(v)) for v in (dx_deg, dy_deg, dz_deg)]
    fl._allocate()
    r, l, t, b = fl.d
    assert fl.saturated                                   # the case is a saturated one
    assert max(abs(r), abs(l), abs(t), abs(b)) <= LIM     # every elevon within its limit
    assert r - l == t - b                                 # (5-2), in DEFL_Q counts
