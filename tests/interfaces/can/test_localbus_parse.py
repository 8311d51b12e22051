"""localbus ``parse_datagram``'s common-frame path (classic, 11-bit, data: every frame of the
bench catalogs) sets every slot of the can.Message it returns itself, without the constructor:
the message must be the one ``can.Message(...)`` makes from the same fields, slot for slot
(``is_rx``, ``bitrate_switch``, ``error_state_indicator`` and ``channel`` included, which the
fuzz test's field list does not compare), and equal under python-can's own ``equals``."""

from __future__ import annotations

import struct

import can
from hypothesis import given, settings, strategies as st

from interfaces.can.localbus import parse_datagram

HEADER = struct.Struct("<dIBB")  # the layout LocalBus.send writes: timestamp, id, flags, dlc
SLOTS = [s for s in can.Message.__slots__ if s != "__weakref__"]


@settings(max_examples=300, deadline=None)
@given(stamp=st.floats(0.0, 1e6), arb_id=st.integers(0, 0x7FF), data=st.binary(max_size=8),
       channel=st.sampled_from(["bench", "fsw", None]))
def test_common_frame_is_the_constructors_message_slot_for_slot(stamp, arb_id, data, channel):
    msg = parse_datagram(HEADER.pack(stamp, arb_id, 0, len(data)) + data, channel)
    ref = can.Message(timestamp=stamp, arbitration_id=arb_id, is_extended_id=False, dlc=len(data),
                      data=data, channel=channel)
    assert {s: getattr(msg, s) for s in SLOTS} == {s: getattr(ref, s) for s in SLOTS}
    assert type(msg.data) is bytearray
    assert msg.equals(ref, timestamp_delta=None, check_channel=True)
