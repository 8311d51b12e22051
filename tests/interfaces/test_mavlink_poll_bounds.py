"""The work of one ``TelemetryLink.poll`` is bounded by packets and bytes, not only datagrams
(issue 14, review 14b: a flood packed in 65 kB datagrams stalled the heartbeat group 110-135 ms),
and what a bound leaves unparsed is counted.

Numbers: an unsigned MAVLink 2 HEARTBEAT is 10 header + 9 payload + 2 CRC = 21 bytes (MAVLink 2
serialization, the HEARTBEAT message of common.xml); a UDP datagram on loopback holds up to
65,507 bytes. Bounds: ``MAX_PACKETS_PER_POLL`` (64) and ``MAX_BYTES_PER_POLL`` (8192).
"""

from __future__ import annotations

import select
import socket

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import MAX_BYTES_PER_POLL, MAX_PACKETS_PER_POLL, TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK

HEARTBEAT_LEN = 21  # MAVLink 2: 10-byte header, 9-byte HEARTBEAT payload, 2-byte CRC
FLOOD_LEN = 65_000


def _link_and_sender(**kwargs):
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", **kwargs)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.bind((LOOPBACK, 0))
    return link, sender, (LOOPBACK, link.local_address[1])


def test_one_poll_parses_at_most_the_packet_bound_and_counts_the_rest_unread():
    wall = FakeWall()
    link, sender, addr = _link_and_sender(signing_key=KEY, signing_clock_s=wall)
    try:
        mav = packer(None, wall)  # unsigned: refused by the keyed link, one by one
        packet = bytes(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav))
        assert len(packet) == HEARTBEAT_LEN
        flood = packet * (FLOOD_LEN // HEARTBEAT_LEN)  # 3,095 packets in one datagram
        sender.sendto(flood, addr)
        sender.sendto(flood, addr)
        select.select([link], [], [], 1.0)
        link.poll()
        assert link.rx_packets == MAX_PACKETS_PER_POLL == link.rx_refused
        assert link.rx_unread_bytes == len(flood) - MAX_PACKETS_PER_POLL * HEARTBEAT_LEN
        assert link.rx_bad == 0  # cut off by the bound, not malformed
        assert select.select([link], [], [], 0)[0]  # the second datagram waits for the next poll
        link.poll()
        assert link.rx_packets == 2 * MAX_PACKETS_PER_POLL
        assert link.rx_unread_bytes == 2 * (len(flood) - MAX_PACKETS_PER_POLL * HEARTBEAT_LEN)
    finally:
        link.close()
        sender.close()


def test_one_poll_hands_at_most_the_byte_bound_to_the_parser():
    # garbage after a MAVLink marker (0xFD) is skipped by pymavlink byte by byte: only the byte
    # bound limits that work. Garbage with no marker at all is dropped whole, unparsed
    # (MAX_DATAGRAMS_PER_POLL: a junk datagram costs a recv, not parser work)
    link, sender, addr = _link_and_sender()
    try:
        junk = bytes((i * 7 + 1) % 0xFC for i in range(FLOOD_LEN - 1))
        assert b"\xfd" not in junk and b"\xfe" not in junk
        sender.sendto(b"\xfd" + junk, addr)
        select.select([link], [], [], 1.0)
        link.poll()
        assert link.rx_unread_bytes == FLOOD_LEN - MAX_BYTES_PER_POLL
        assert link.rx_bad >= 1 and link.rx_packets == 0
        sender.sendto(junk, addr)
        select.select([link], [], [], 1.0)
        bad = link.rx_bad
        link.poll()
        assert link.rx_bad == bad + 1 and link.rx_unread_bytes == FLOOD_LEN - MAX_BYTES_PER_POLL
        assert link.peers == ()  # nothing decoded: no peer learned
    finally:
        link.close()
        sender.close()


def test_a_ground_station_behind_small_datagrams_is_served_within_the_bounds():
    # the bounds cut floods, not ordinary traffic: 60 one-packet datagrams are all handled
    link, sender, addr = _link_and_sender()
    try:
        mav = packer(None, FakeWall())
        for _ in range(60):
            sender.sendto(bytes(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav)), addr)
        select.select([link], [], [], 1.0)
        assert link.poll() == 60
        assert link.rx_unread_bytes == 0 and link.peers == (sender.getsockname(),)
    finally:
        link.close()
        sender.close()
