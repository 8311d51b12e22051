"""Issue 14, left by review 14b: a keyed udpin ``hil monitor`` must take a sender as a peer
only for a datagram of its own that held an accepted packet (the fsw's rule,
``TelemetryLink.poll``: packets are attributed to the datagram they came in).

pymavlink's ``mavudp.recv_msg`` reads one datagram per call and returns the next packet its
parser holds, which may be one buffered from an *earlier* datagram: a vehicle datagram with
two signed packets, then one byte of garbage from another address, and the second call reads the
garbage (pymavlink adds its sender to ``conn.clients``) while returning the vehicle's second
packet, accepted, so the garbage sender stayed a client and received the monitor's signed
writes (``mavudp.write`` sends to every client). Failed before the fix (the attacker's
address in ``conn.clients``, the HEARTBEAT received); README "MAVLink 2 signing".
"""

from __future__ import annotations

import socket
import time

from tests.interfaces.test_mavlink_signing import packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK
from tests.tools.test_monitor_cmd import SIGN_KEY
from tests.tools.test_monitor_verify import _heartbeat, _received
from tools import monitor_cmd as mc


def _bound_socket() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    return s


def _got_anything(s: socket.socket, timeout: float = 0.3) -> bool:
    s.settimeout(timeout)
    try:
        s.recv(65535)
    except socket.timeout:
        return False
    return True


def test_garbage_after_a_two_packet_datagram_does_not_make_its_sender_a_peer():
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0", key=SIGN_KEY)
    vehicle, attacker = _bound_socket(), _bound_socket()
    addr = conn.port.getsockname()
    try:
        mav = packer(SIGN_KEY, time.time, link_id=1)
        vehicle.sendto(_heartbeat(mav, custom_mode=3) + _heartbeat(mav, custom_mode=4), addr)
        attacker.sendto(b"\x00", addr)
        time.sleep(0.05)  # both datagrams wait in the socket before the first read
        got = _received(conn, 0.3)
        # both signed packets are handed on, in order, and only the vehicle is a peer
        assert [m.custom_mode for m in got] == [3, 4]
        assert conn.clients == {vehicle.getsockname()}
        conn.mav.heartbeat_send(6, 8, 0, 0, 4)  # what the monitor sends once a second
        assert _got_anything(vehicle)
        assert not _got_anything(attacker), "the garbage sender received the monitor's signed packet"
    finally:
        vehicle.close()
        attacker.close()
        conn.close()


def test_a_packet_cut_by_a_datagram_end_does_not_join_the_next_datagram():
    """A datagram holding a truncated signed packet, then one from another sender with the
    rest: the fsw's parser starts afresh on every datagram, so must the monitor's; otherwise
    the second sender's bytes complete the first's packet and it is taken as a peer."""
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0", key=SIGN_KEY)
    first, second = _bound_socket(), _bound_socket()
    addr = conn.port.getsockname()
    try:
        packet = _heartbeat(packer(SIGN_KEY, time.time, link_id=1), custom_mode=5)
        first.sendto(packet[:10], addr)
        second.sendto(packet[10:], addr)
        time.sleep(0.05)
        assert _received(conn, 0.3) == []
        assert conn.clients == set()
    finally:
        first.close()
        second.close()
        conn.close()
