"""Review of issue 14 (MAVLink 2 signing): with ``--mavlink-unsigned-reads`` an unsigned sender
pushes the signed ground station out of a keyed udpin link's peer list.

interfaces/mavlink/telemetry.py says "With a key a udpin link learns a peer only from an
accepted packet (an unsigned sender cannot push the ground station out of the peer list)", and
the README "A udpin link with a key learns peers only from accepted packets". With
``unsigned_reads`` an unsigned HEARTBEAT is an accepted packet (UNSIGNED_READ_KINDS), so nine
unsigned HEARTBEATs from nine source ports fill the 8-entry list (MAX_UDP_PEERS) and the
ground station that signs gets no telemetry any more, while the attackers get it. Reproduced
on 4e7521d: the ground station's recv times out and all 8 attacker sockets receive ATTITUDE.
This is tests/interfaces/test_mavlink_signing.py::
test_keyed_udpin_link_learns_peers_only_from_accepted_packets with unsigned_reads=True (that
test only covers unsigned_reads=False). Fails on 4e7521d.
"""

from __future__ import annotations

import socket
import time

from interfaces.mavlink.telemetry import MAX_UDP_PEERS, TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK


def test_unsigned_heartbeats_do_not_evict_the_signed_ground_station_with_unsigned_reads():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall,
                         unsigned_reads=True)
    addr = (LOOPBACK, link.local_address[1])
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(MAX_UDP_PEERS + 2)]
    try:
        gcs, attackers = socks[0], socks[1:]
        gcs_mav = packer(KEY, wall)
        gcs.sendto(bytes(gcs_mav.heartbeat_encode(6, 8, 0, 0, 4).pack(gcs_mav)), addr)
        for s in attackers:  # more unsigned senders than the peer list holds
            mav = packer(None, wall)
            s.sendto(bytes(mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)), addr)
        deadline = time.monotonic() + 2
        while link.rx_packets < len(socks) and time.monotonic() < deadline:
            link.poll()
            time.sleep(0.005)
        assert link.rx_packets == len(socks)
        link.attitude(5, 0.3, 0, 0, 0, 0, 0)
        gcs.settimeout(1.0)
        assert gcs.recv(65535)  # the signed station must still get telemetry
    finally:
        link.close()
        for s in socks:
            s.close()
