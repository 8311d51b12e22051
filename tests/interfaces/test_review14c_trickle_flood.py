"""Review 14c of issue 14: 128 bytes a second of garbage lock a keyed link's ground station out.

The link is polled once per heartbeat (1 Hz, ``FlightApp._heartbeat``) and one poll reads at
most ``MAX_DATAGRAMS_PER_POLL`` = 64 datagrams and ``MAX_PACKETS_PER_POLL`` = 64 parsed
packets, BAD_DATA fragments included, whatever their size: a one-byte garbage datagram uses one
of each (and 1 byte of the 8 kB bound). So anyone on the machine who sends more than 64 datagrams a second, one byte
each, makes the socket's queue grow without end: the ground station's packets wait behind it
for ever longer and, once the socket buffer is full, the kernel drops them. The bytes bound
(8 kB a poll) already bounds the parsing work; 64 one-byte datagrams are 64 bytes of it.

README (MAVLink 2 signing, "Floods"): "A flood still delays the ground station's own packets
(they wait behind it in the socket) and can fill the socket so the kernel drops them"; and "Not
done yet" lists it as left. What it does not say: the "flood" is 65 one-byte datagrams a second
(65 B/s), far below anything the word suggests; with the key the station still cannot set a
parameter or send a command for as long as any local user keeps that up.

Here: 128 one-byte datagrams a second (128 B/s); the station's signed HEARTBEAT, sent in the
third second, must be taken within three polls (it is queued behind at most 3 x 128
datagrams). Reproduced on main 8a9c7be: not taken after 9 polls (rx_bad grows by 64 a poll);
passes with both bounds raised to 1024 (checked locally, not a proposed fix).
"""

from __future__ import annotations

import socket

from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer

LOOPBACK = "127.0.0.1"
GARBAGE_PER_S = 128  # one-byte datagrams per heartbeat period (1 s): 128 B/s


def test_a_trickle_of_tiny_datagrams_does_not_lock_out_the_signed_ground_station():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs.bind((LOOPBACK, 0))
    station = packer(KEY, wall)
    taken_at = None
    try:
        for second in range(6):  # one poll a second, as the heartbeat group does
            for _ in range(GARBAGE_PER_S):
                attacker.sendto(b"x", addr)
            if second == 2:
                gcs.sendto(bytes(station.heartbeat_encode(6, 8, 0, 0, 4).pack(station)), addr)
            link.poll()
            wall.t += 1.0
            if taken_at is None and gcs.getsockname() in link.peers:
                taken_at = second
        assert taken_at is not None, (
            f"the station's signed HEARTBEAT (second 2) not taken by second 5; "
            f"rx_bad={link.rx_bad}, rx_packets={link.rx_packets}")
    finally:
        attacker.close()
        gcs.close()
        link.close()
