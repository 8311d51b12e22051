"""Review 14b of issue 14 (fuzzing): on a udpin link without a key, a rejected (undecodable)
datagram changes state: its sender becomes a telemetry peer, and enough of them evict the
ground station.

Issue 14's fuzz property is "a rejected input changes no state and is counted"; the README says
"a rejected input is counted and changes no decoded state". ``TelemetryLink.poll`` calls
``_learn_peer(addr)`` for every datagram *before* parsing it when there is no key, so a
datagram that holds no MAVLink packet at all (counted in ``rx_bad``) still adds its sender to
the 8-entry peer list (MAX_UDP_PEERS), evicting the oldest: the ground station stops getting
telemetry, the senders of garbage get it. tests/fuzz/test_fuzz_mavlink.py cannot see this: its
links are a socketpair and a *connected* UDP socket, never a udpin server with a peer list
(the fsw's ``--mavlink udpin:HOST:PORT``). Without a key anyone may set parameters (documented),
but garbage is not a MAVLink sender. Oracle for "undecodable": a fresh pymavlink parser finds
no message in the datagram (tests/fuzz/test_fuzz_mavlink.contents). Fails on e150bc4 (the
ground station's recv times out).
"""

from __future__ import annotations

import select
import socket

from hypothesis import Phase, given, strategies as st

from interfaces.mavlink.telemetry import MAX_UDP_PEERS, TelemetryLink
from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.test_fuzz_mavlink import contents
from tests.interfaces.test_mavlink_telemetry import LOOPBACK
from pymavlink.dialects.v20 import common as mavlink2

#: datagrams a fresh parser finds no MAVLink message in (random bytes, 0xFD-led junk)
GARBAGE = (st.binary(min_size=1, max_size=120)
           | st.binary(max_size=40).map(lambda b: b"\xfd" + b)).filter(lambda d: not contents(d))


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    return s


@fuzz_settings(25, phases=(Phase.explicit, Phase.reuse, Phase.generate))  # no shrinking: a failing input waits 1 s
@given(junk=st.lists(GARBAGE, min_size=MAX_UDP_PEERS, max_size=MAX_UDP_PEERS + 2))
def test_undecodable_datagrams_are_counted_and_do_not_change_the_peer_list(junk):
    link = TelemetryLink(f"udpin:{LOOPBACK}:0")
    addr = (LOOPBACK, link.local_address[1])
    gcs = _udp()
    senders = [_udp() for _ in junk]
    try:
        mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        gcs.sendto(bytes(mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)), addr)
        for s, datagram in zip(senders, junk):
            s.sendto(datagram, addr)
        with bounded():
            while select.select([link], [], [], 0.05)[0] or link.rx_packets < 1:
                link.poll()
        # every rejected datagram counted (some twice: a BAD_DATA and the parser's leftover)
        assert link.rx_packets == 1 and link.rx_bad >= len(junk)
        link.attitude(5, 0.3, 0, 0, 0, 0, 0)
        gcs.settimeout(0.5)
        assert gcs.recv(65535)  # the ground station is still a peer
        for s in senders:  # and no sender of garbage became one
            s.setblocking(False)
            try:
                got = s.recv(65535)
            except BlockingIOError:
                got = None
            assert got is None, "a sender of an undecodable datagram got telemetry"
    finally:
        link.close()
        gcs.close()
        for s in senders:
            s.close()
