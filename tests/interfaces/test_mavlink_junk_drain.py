"""Junk datagrams cost the fsw's link a ``recvfrom``, not a packet slot (review 14c hole 2;
``interfaces.mavlink.telemetry.MAX_DATAGRAMS_PER_POLL``): a signed ground station's packet
queued behind 200 one-byte junk datagrams is handled by the next poll, and a poll that drains
a full budget of junk stays far inside the heartbeat group's 5 ms budget
(fsw/apps/*/app.py RateGroup("heartbeat", ..., budget_us=5000); the telemetry group, which now
polls too, has the same order of budget). Failed before the fix (64 datagrams a poll)."""

from __future__ import annotations

import select
import socket
import time

from interfaces.mavlink.telemetry import MAX_DATAGRAMS_PER_POLL, TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer

LOOPBACK = "127.0.0.1"
POLL_BUDGET_S = 5e-3  # the heartbeat group's budget_us=5000


def test_junk_datagrams_do_not_starve_a_signed_packet_and_a_poll_stays_bounded():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gcs.bind((LOOPBACK, 0))
    station = packer(KEY, wall)
    try:
        for _ in range(200):
            attacker.sendto(b"x", addr)
        gcs.sendto(bytes(station.heartbeat_encode(6, 8, 0, 0, 4).pack(station)), addr)
        select.select([link], [], [], 1.0)
        time.sleep(0.05)  # every datagram queued
        link.poll()
        assert link.peers == (gcs.getsockname(),), (link.rx_bad, link.rx_packets)
        assert link.rx_bad == 200 and link.rx_packets == 1
        # a full poll's worth of junk, timed (best of 3: the machine is shared)
        best = float("inf")
        for _ in range(3):
            for _ in range(MAX_DATAGRAMS_PER_POLL):
                attacker.sendto(b"x", addr)
            time.sleep(0.05)
            t0 = time.perf_counter()
            link.poll()
            best = min(best, time.perf_counter() - t0)
        assert link.rx_bad == 200 + 3 * MAX_DATAGRAMS_PER_POLL
        print(f"poll of {MAX_DATAGRAMS_PER_POLL} junk datagrams: {best * 1e3:.2f} ms")
        assert best < POLL_BUDGET_S / 2
    finally:
        attacker.close()
        gcs.close()
        link.close()
