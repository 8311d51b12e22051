"""Review 14b of issue 14 (MAVLink 2 signing): a keyed link accepts its own packets sent back
to it, so an attacker without the key pushes the signed ground station out of a udpin link's
peer list.

The fsw signs what it sends with the same key it checks with, and its stream (link id 0,
system 1, component 1) is one it never receives itself, so any packet it sent, reflected back
within 60 s (``Verifier.check``: new stream, not older than the fsw's start), is "correctly
signed and fresh": accepted, and its sender learned as a *signed* peer
(``TelemetryLink._learn_peer(addr, signed=True)``). Eight reflections from eight source ports
fill the 8 signed slots (MAX_UDP_PEERS) and evict the real ground station: it gets no
telemetry, the attacker's sockets get it all.

The attacker needs some of the vehicle's packets, not the key: as an unsigned reader with
``--mavlink-unsigned-reads`` (first test), or, with no unsigned reads at all, from the run's
``telemetry.tlog``, which records every packet sent, is flushed every 100 ms and is created
with the process umask (0644 here: readable by every local user; second test).

Claims this contradicts: telemetry.py "With a key a udpin link learns a peer only from an
accepted packet, and keeps unsigned readers apart from the signed peers: an unsigned sender
cannot push the ground station out of the peer list"; README "A udpin link with a key learns
peers only from accepted packets" (true, but the fsw's own packets are accepted). Reproduced on
e150bc4: both tests fail at ``gcs.recv`` (timeout: the station was evicted).
"""

from __future__ import annotations

import socket
import time

from interfaces.mavlink.tlog import read_tlog
from interfaces.mavlink.telemetry import MAX_UDP_PEERS, TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    return s


def _poll_until(link: TelemetryLink, n_packets: int) -> None:
    deadline = time.monotonic() + 2
    while link.rx_packets < n_packets and time.monotonic() < deadline:
        link.poll()
        time.sleep(0.005)
    assert link.rx_packets == n_packets


def _reflect_and_check(link: TelemetryLink, gcs: socket.socket, vehicle_packets: list[bytes],
                       received_before: int) -> None:
    """Send one captured vehicle packet (in the order sent: each newer) from each of 8 new
    ports; then the signed ground station must still get the vehicle's telemetry."""
    addr = (LOOPBACK, link.local_address[1])
    reflectors = [_udp() for _ in range(MAX_UDP_PEERS)]
    try:
        assert len(vehicle_packets) >= len(reflectors)
        for s, packet in zip(reflectors, vehicle_packets):
            s.sendto(packet, addr)
        _poll_until(link, received_before + len(reflectors))
        gcs.setblocking(False)
        try:  # drop what the station got before the attack
            while gcs.recv(65535):
                pass
        except BlockingIOError:
            pass
        link.attitude(5, 0.3, 0, 0, 0, 0, 0)
        gcs.settimeout(1.0)
        assert gcs.recv(65535), "the signed ground station got no telemetry"
    finally:
        for s in reflectors:
            s.close()


def test_reflected_vehicle_packets_do_not_evict_the_signed_ground_station_unsigned_reads():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall,
                         unsigned_reads=True)
    addr = (LOOPBACK, link.local_address[1])
    gcs, spy = _udp(), _udp()
    try:
        gcs_mav = packer(KEY, wall)
        gcs.sendto(bytes(gcs_mav.heartbeat_encode(6, 8, 0, 0, 4).pack(gcs_mav)), addr)
        spy_mav = packer(None, wall)  # no key: an unsigned reader (allowed by unsigned_reads)
        spy.sendto(bytes(spy_mav.heartbeat_encode(6, 8, 0, 0, 4).pack(spy_mav)), addr)
        _poll_until(link, 2)
        for _ in range(MAX_UDP_PEERS):  # the vehicle's 1 Hz heartbeat, signed
            link.heartbeat("ACTIVE", True, False)
        spy.settimeout(1.0)
        captured = []
        while len(captured) < MAX_UDP_PEERS:
            captured.append(spy.recv(65535))
        _reflect_and_check(link, gcs, captured, 2)
    finally:
        link.close()
        gcs.close()
        spy.close()


def test_reflected_packets_from_the_tlog_do_not_evict_the_signed_ground_station(tmp_path):
    wall = FakeWall()
    tlog = tmp_path / "telemetry.tlog"
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall,
                         tlog_path=str(tlog))
    addr = (LOOPBACK, link.local_address[1])
    gcs = _udp()
    try:
        gcs_mav = packer(KEY, wall)
        gcs.sendto(bytes(gcs_mav.heartbeat_encode(6, 8, 0, 0, 4).pack(gcs_mav)), addr)
        _poll_until(link, 1)
        for _ in range(MAX_UDP_PEERS):
            link.heartbeat("ACTIVE", True, False)
        link.flush()  # the fsw's node flushes every 100 ms of sim time
        sent = [bytes(msg.get_msgbuf()) for _, msg in read_tlog(str(tlog))
                if (msg.get_srcSystem(), msg.get_srcComponent()) == (link.system_id, link.component_id)]
        _reflect_and_check(link, gcs, sent, 1)
    finally:
        link.close()
        gcs.close()
