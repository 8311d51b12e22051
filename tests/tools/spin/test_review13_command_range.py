"""Review of issue 13: the acceleration command's range against what the bench can measure.

``CMD_G`` (``control.cmd_g``) accepts -20..20 G (fsw/apps/spin/app.py PARAMS), but the
accelerometer signal ``IMU_ACC.AY/AZ`` of ``interfaces/can/spin.dbc`` is 16 bits at 2**-11 G,
+-16 G, and saturates there (plant_sim/spin/io.py). A command above 16 G can never be
measured, so the loop can never reach it; with atan aero the airframe cannot either
(|A| < |Z_alpha| / (m g) * pi/2 = 16.5 G). Measured: ``spin_nonrolling --set
control.topology=3R --set control.cmd_g=18`` runs and ends at 0.731 of the command
(``agrees_with_lti`` false) instead of being refused like ``control.cmd_g=25`` is.
"""

from __future__ import annotations

import pytest

from fsw.apps.spin.app import ACC_WIRE_FRAC
from tools import scenario as scenarios
from tools.errors import UsageError

ACC_RANGE_G = 2.0 ** 15 * 2.0 ** -ACC_WIRE_FRAC  # the IMU_ACC signals' full scale, 16 G


def test_a_command_beyond_the_accelerometer_range_is_refused():
    cmd = ACC_RANGE_G + 2.0   # 18 G
    with pytest.raises(UsageError):
        scenarios.load("spin_nonrolling", {"control.cmd_g": str(cmd)})
