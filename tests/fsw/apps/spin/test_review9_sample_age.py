"""Review of issue 9 ("Freshness is measured by arrival, not by the sample's own SAMPLE_TICK: a
late old sample counts as fresh. Age samples by their tick") on the spin app (seed 002).

README (bench protocol, health): rv_roll ages its inputs from their SAMPLE_TICK, "so do the sensor
frames of the other apps". The spin app reads IMU_ACC / IMU_RATE's SAMPLE_TICK only to compare
the two halves of a sample with each other and calls ``InputMonitor.arrived()`` without it, so
freshness is by arrival; its ROLL frame has no SAMPLE_TICK at all (the project's own
``tests/tools/test_claims_protocol.py::test_every_sensor_frame_carries_a_sample_tick[spin]``
fails on 0bbe9dc for that reason). Here: an IMU sample 100 ticks old (both halves stamped alike,
deadline HLTH_IMU_TMO = 3 ticks) arriving every tick keeps the autopilot ACTIVE. FAILS on the
current code.
"""

from __future__ import annotations

from fsw.apps.spin import app as sp
from tests.fsw.apps.spin.test_app import Feed, codec, make_app  # noqa: F401  (fixture)


class LateImu(Feed):
    """Every frame on time, but the IMU samples it carries were taken ``age`` ticks earlier."""

    age = 100

    def tick(self):
        a, k = self.app, self.k
        stamp = (k - self.age) & 0xFFFF
        a.on_input("IMU_ACC", {"STATUS": 1, "AY": self.ay, "AZ": self.az, "SAMPLE_TICK": stamp})
        a.on_input("IMU_RATE", {"STATUS": 1, "Q": self.q, "R": self.r, "SAMPLE_TICK": stamp})
        a.on_input("ROLL", {"STATUS": 1, "PHI": self.phi(k), "SAMPLE_TICK": k & 0xFFFF})  # on time
        a.executive.run_tick(k)
        self.k += 1
        return dict(a.tx_frames(k))["FIN_CMD"]


def test_an_imu_sample_older_than_its_deadline_is_stale(codec):  # noqa: F811
    app = make_app(codec, CTRL_TOPO="3R")
    f = LateImu(app)
    f.age = 0                      # on time first: every input seen, ACTIVE (never fresh: INIT)
    f.k = 1000                     # well into the run, so k - 100 is a real earlier tick
    assert f.run(50)["MODE"] == sp.ACTIVE
    f.age = 100
    frame = f.run(50)
    assert app.mode != sp.ACTIVE and frame["MODE"] == sp.FAILSAFE, (
        f"IMU samples {LateImu.age} ticks old (deadline {app.mon_acc.deadline_ticks}) flown as fresh")


def test_the_same_feed_on_time_is_active(codec):  # noqa: F811
    app = make_app(codec, CTRL_TOPO="3R")
    f = LateImu(app)
    f.age = 0
    f.k = 1000
    assert f.run(50)["MODE"] == sp.ACTIVE
