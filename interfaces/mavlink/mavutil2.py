"""pymavlink's ``mavutil`` in MAVLink 2 mode, for ground-side code (monitor, tlog reader, tests)."""

from __future__ import annotations

import os
from typing import Any


def mavutil_v2() -> Any:
    """Return ``pymavlink.mavutil`` set to MAVLink 2 for new connections (ground-side helper).

    Sets ``MAVLINK20=1`` in this process's environment and, if mavutil was already imported in
    MAVLink 1 mode, reloads its current dialect as MAVLink 2. Connections opened afterwards
    send 0xFD packets from their first message (a mavutil udpin link otherwise sends v1 until
    it hears a v2 packet).
    """
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil

    if mavutil.mavlink.WIRE_PROTOCOL_VERSION != "2.0":
        mavutil.set_dialect(mavutil.current_dialect)
    return mavutil
