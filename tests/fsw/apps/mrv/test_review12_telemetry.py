"""Review of issue 12 (MAVLink of the mrv app): ATTITUDE must carry the vehicle's attitude.

MAVLink common.xml, ATTITUDE: "The attitude in the aeronautical frame (right-handed, Z-down,
Y-right, X-front, ZYX, intrinsic)": roll, pitch, yaw in rad. A ground station (QGroundControl,
MAVProxy, ``hil monitor``) draws its horizon from it. The mrv app sends the flow angle alpha
(eq 4-14, the angle of the velocity in the body) as ``pitch``; alpha equals the Euler pitch only
in level flight (gamma = 0). In the entry of section 7 (gamma -15 deg) and through the pull-out
the two differ by the flight-path angle. alpha and beta already have their own
NAMED_VALUE_FLOAT.

The app is fed its frames directly (as ``test_app.py``), with a descending state: alpha_t 3
deg, Euler pitch theta = -12 deg (gamma = theta - alpha = -15 deg, the section 7 entry angle),
roll 0 then 60 deg. The fsw gets the third row of C_b^n (c31 = -sin theta, c32 = cos theta
sin phi, c33 = cos theta cos phi; ``states.dcm_row3``), enough for roll and pitch.
"""

from __future__ import annotations

import math

import pytest

from fsw.apps.mrv import app as mrv
from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.modes import GUIDE
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.mrv.states import DEG, words
from tests.fsw.apps.mrv.test_app import Feed

#: DCM words at 2^-14 (plant_sim.mrv.params.SENSOR_SCALES.dcm): asin/atan2 of them within
#: 1e-4 rad; CORDIC angles within 2 LSB of ANGLE_Q (test_laws.py). 0.02 deg covers both.
TOL_DEG = 0.02


class _Recorder:
    """Telemetry stand-in: every call kept as (method name, args)."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple]] = []

    def __getattr__(self, name):
        def call(*args, **kwargs):
            self.calls.append((name, args))
        return call

    def last(self, name):
        return [a for n, a in self.calls if n == name][-1]


@pytest.fixture(scope="module")
def codec():
    return E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES)


@pytest.mark.parametrize("phi_deg", [0.0, 60.0])
def test_attitude_pitch_is_the_euler_pitch_not_alpha(codec, phi_deg):
    tlm = _Recorder()
    app = mrv.build(mrv.new_param_table(), tlm, codec, C)
    f = Feed(app)
    v, alpha_t, theta, gamma = 9000.0, 3.0 * DEG, -12.0 * DEG, -15.0 * DEG
    f.wd = words(v, alpha_t, 0.0, (0.0, 0.0, 0.0), phi_deg * DEG, theta, 3400.0, 80_000.0,
                 v * math.sin(gamma), v * math.cos(gamma))
    f.run(200)
    assert app.mode == GUIDE
    _, roll, pitch, _yaw, *_ = tlm.last("attitude")
    assert math.degrees(roll) == pytest.approx(phi_deg, abs=TOL_DEG)
    # before: pitch = alpha = 3 deg at phi 0 (and alpha's own value when rolled), not -12 deg
    assert math.degrees(pitch) == pytest.approx(-12.0, abs=TOL_DEG)


@pytest.mark.parametrize("lim_deg", [20.0, 5.0])
def test_servo_output_raw_spans_the_elevon_limit(codec, lim_deg):
    # SERVO_OUTPUT_RAW (MAVLink common.xml: microseconds): 1500 +- 500 us is +- the elevon
    # limit CTRL_LIM (Table 7-1: 20 deg; any other the scenario gives, PLANT_KEYS), so a
    # servo at its limit reads 1000 / 2000 us whatever the limit. Before, the scale was a
    # hard-coded 20 deg: a 5 deg limit read 1625 us at the limit.
    tlm = _Recorder()
    table = mrv.new_param_table()
    assert table.update({"CTRL_LIM": lim_deg}) is None
    app = mrv.build(table, tlm, codec, C)
    f = Feed(app)
    f.run(200)
    fl = app.ctrl.fast_loop
    fl.d[:] = [fl.limit, -fl.limit, fl.limit // 2, 0]
    app._telemetry(200)
    _, us = tlm.last("servo_output_raw")
    assert list(us) == [2000, 1000, 1750, 1500]
