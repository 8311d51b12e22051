"""Review 14b of issue 14: an attacker without the key stalls the fsw's heartbeat group for
~0.1 s per second by packing thousands of unsigned packets into each datagram.

``TelemetryLink.poll`` bounds its work by datagrams (MAX_DATAGRAMS_PER_POLL = 64), not by
packets: every packet of every datagram is parsed, written to the tlog and, with a key, hashed
(``Verifier.check``) and counted as refused. A 65,000-byte UDP datagram holds 3,095 unsigned
HEARTBEATs of 21 bytes; the default socket receive queue (212,992 bytes) holds 3 such
datagrams, so one poll handles ~9,300 packets: 135 ms measured here (load ~4), in the rate
group that calls it (every app's ``heartbeat`` group, budget_us=5000:
fsw/apps/rv_roll/app.py RateGroup("heartbeat", ..., budget_us=5000)), once a second, as long
as the flood lasts. In lockstep the flown outputs stay the same, but every second is a
deadline miss (``deadline_miss_fraction`` in the summary, which a scenario's
``max_deadline_miss_fraction`` criterion fails on) and in ``--mode realtime`` a 1 kHz loop
stops for ~135 cycles. The issue asks that refused packets leave "the run unaffected".

Property tested: one poll of a keyed link whose socket is full of refused packets stays within
the heartbeat group's 5 ms budget (the group also sends HEARTBEAT and SYS_STATUS, so the poll's
share is less). Fails on e150bc4 (135 ms).
"""

from __future__ import annotations

import socket
import time

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK

HEARTBEAT_GROUP_BUDGET_S = 5e-3  # fsw/apps/*/app.py: RateGroup("heartbeat", ..., budget_us=5000)
UDP_MAX_PAYLOAD = 65_000  # a UDP datagram on loopback holds up to 65,507 bytes


def test_a_poll_flooded_with_unsigned_packets_stays_within_the_heartbeat_budget(tmp_path):
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall,
                         tlog_path=str(tmp_path / "telemetry.tlog"))
    attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        mav = packer(None, wall)  # no key
        packet = bytes(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav))
        datagram = packet * (UDP_MAX_PAYLOAD // len(packet))
        attacker.setblocking(False)
        queued = 0
        for _ in range(100):  # fill the link's receive queue (the kernel drops the rest)
            try:
                attacker.sendto(datagram, (LOOPBACK, link.local_address[1]))
                queued += 1
            except BlockingIOError:
                break
        assert queued >= 1
        t0 = time.perf_counter()
        link.poll()
        took = time.perf_counter() - t0
        assert link.rx_refused + link.rx_bad >= 1  # the flood was read and counted
        assert took < HEARTBEAT_GROUP_BUDGET_S, (
            f"one poll took {took * 1e3:.0f} ms for {link.rx_refused} refused packets")
    finally:
        link.close()
        attacker.close()
