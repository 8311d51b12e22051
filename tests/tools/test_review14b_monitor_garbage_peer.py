"""Review 14b of issue 14: a keyed udpin ``hil monitor`` takes the sender of an undecodable
datagram as a peer, and sends it its signed writes.

README: "a udpin monitor does not take their sender as a peer" (of refused packets);
``VerifiedConnection.recv_msg`` forgets a sender pymavlink's ``mavudp.recv`` added to
``conn.clients`` only when the packet was decoded and refused: a datagram from which pymavlink
decodes nothing (``recv_msg`` None) or BAD_DATA is returned before that (``if msg is None or
msg.get_type() == "BAD_DATA": return msg``), so its sender stays a client, and pymavlink's udpin ``write`` sends every packet to
every client: the attacker receives the monitor's signed PARAM_SET / COMMAND_LONG (capturing
fresh signed writes the vehicle may not have seen yet) without any key, by sending one byte.
tests/tools/test_monitor_verify.py checks only decodable packets. Fails on e150bc4 (the
sender of b"\\x00garbage" is in ``conn.clients`` and receives the GCS HEARTBEAT); passes with ``conn.clients &= known`` on that
return too (tried locally with tests/tools/test_monitor_verify.py: 12 passed; not committed).
"""

from __future__ import annotations

import socket
import time

from tests.interfaces.test_mavlink_telemetry import LOOPBACK
from tests.tools.test_monitor_cmd import SIGN_KEY
from tools import monitor_cmd as mc


def test_keyed_monitor_does_not_take_the_sender_of_garbage_as_a_peer():
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0", key=SIGN_KEY)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.bind((LOOPBACK, 0))
    try:
        sender.sendto(b"\xfd\x09garbage, not MAVLink", conn.port.getsockname())
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            if conn.recv_msg() is None:
                conn.select(0.02)
        assert sender.getsockname() not in conn.clients
        conn.mav.heartbeat_send(6, 8, 0, 0, 4)  # what the monitor sends once a second
        sender.settimeout(0.3)
        try:
            got = sender.recv(65535)
        except socket.timeout:
            got = None
        assert got is None, "the sender of garbage received the monitor's signed packet"
    finally:
        sender.close()
        conn.close()
