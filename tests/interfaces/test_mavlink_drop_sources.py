"""The per-sender drop table is bounded and a least-recently-refused table (review 14c hole 5;
``interfaces.mavlink.telemetry.MAX_DROP_SOURCES``): 20 senders each refused once leave 8 named
entries and ``other``, the counts still add up to ``rx_refused``, the next report has at most
9 lines, and the most recent sender is among those named. An unsigned PARAM_SET carrying the
vehicle's own system id is refused as ``unsigned`` (hole 4), a reflection signed with the
vehicle's key only counted in ``rx_own_system_id``."""

from __future__ import annotations

import socket

from interfaces.mavlink.telemetry import DROP_REPORT_PERIOD_S, MAX_DROP_SOURCES, OTHER_SOURCE, TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer, param_set
from tests.interfaces.test_review14c_silent_drops import _recv_texts, _udp

from pymavlink.dialects.v20 import common as mavlink2

LOOPBACK = "127.0.0.1"
SENDERS = 20


def test_drop_table_stays_bounded_and_names_the_latest_senders():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    gcs = _udp()
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = True
    senders = [_udp() for _ in range(SENDERS)]
    try:
        station = packer(KEY, wall)
        gcs.sendto(bytes(station.heartbeat_encode(6, 8, 0, 0, 4).pack(station)), addr)
        link.poll()
        _recv_texts(gcs, parser)
        attacker = packer(None, wall)
        for s in senders:
            s.sendto(param_set(attacker, 1.0), addr)
            link.poll()
            if s is senders[0]:
                _recv_texts(gcs, parser)  # the first drop is reported at once: not counted below
        wall.t += DROP_REPORT_PERIOD_S + 0.1
        link.poll()
        table = link.refused_by_source
        named = [s for s in table if s != OTHER_SOURCE]
        assert len(named) == MAX_DROP_SOURCES and table[OTHER_SOURCE] == SENDERS - MAX_DROP_SOURCES
        assert sum(table.values()) == link.rx_refused == SENDERS
        last = "%s:%d" % senders[-1].getsockname()
        assert last in named
        chunks = _recv_texts(gcs, parser)  # a report over 50 bytes comes in STATUSTEXT chunks
        texts = [t for t in chunks if t.startswith("dropped")]
        assert 1 <= len(texts) <= MAX_DROP_SOURCES + 1, texts
        assert f"from {last}" in "".join(chunks), chunks
    finally:
        for s in (gcs, *senders):
            s.close()
        link.close()


def test_own_system_id_unsigned_is_refused_signed_reflection_only_counted():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        forger = packer(None, wall)
        forger.srcSystem = 1
        s.sendto(param_set(forger, 9.0), addr)
        ours = packer(KEY, wall)  # as the vehicle signs: with its key, system id 1
        ours.srcSystem, ours.srcComponent = 1, 1
        s.sendto(bytes(ours.heartbeat_encode(6, 8, 0, 0, 4).pack(ours)), addr)
        for _ in range(5):
            link.poll()
        assert link.refused_by_reason["unsigned"] == 1 and link.rx_refused == 1
        assert link.rx_own_system_id == 1
    finally:
        s.close()
        link.close()
