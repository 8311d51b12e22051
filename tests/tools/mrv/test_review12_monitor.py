"""Review of issue 12 (``hil monitor`` on the mrv app): the monitor must show pitch.

The mrv vehicle flies its entry and pull-out in pitch (section 7: gamma -15 deg to level
flight at 80 kft); its ATTITUDE carries pitch and pitchspeed (MAVLink common.xml: rad, rad/s).
``hil monitor`` (``tools/monitor_cmd.py``) keeps ``pitch_deg`` in its snapshot but prints only
roll / rollspeed and yaw / yawspeed, in the screen and in the one-line view: a GNC engineer
watching the pull-out cannot see the pitch axis nor q. Seen with
``hil run mrv_roll90 --mavlink udpout:127.0.0.1:14571`` and
``hil monitor --url udpin:127.0.0.1:14571 --once``.
"""

from __future__ import annotations

import pytest

import math

from pymavlink.dialects.v20 import common as mavlink2

from tools import monitor_cmd as mc


def _snapshot():
    state = mc.MonitorState()
    # pitch -12 deg, pitchspeed 3 deg/s (distinct from every other field)
    msg = mavlink2.MAVLink_attitude_message(1000, math.radians(5.0), math.radians(-12.0), 0.0,
                                            math.radians(1.0), math.radians(3.0), 0.0)
    state.ingest(msg, 0.0)
    return state.snapshot(0.1)


def test_screen_and_line_show_pitch_and_pitchspeed():
    snap = _snapshot()
    assert abs(snap["attitude"]["pitch_deg"] + 12.0) < 1e-4
    screen, line = mc.format_screen(snap), mc.format_line(snap)
    for text in (screen, line):
        # before: "ATTITUDE    roll   +5.000 deg ... yaw ..." with no pitch at all
        assert "pitch" in text and "-12.0" in text, text
        assert "+3.0" in text, text      # pitchspeed (q), deg/s
