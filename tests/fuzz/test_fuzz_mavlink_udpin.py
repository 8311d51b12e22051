"""Fuzzing the peer list of a udpin ``TelemetryLink`` (the fsw's ``--mavlink udpin:HOST:PORT``),
with and without a signing key (issue 14, review 14b).

Each input: up to 12 datagrams from up to 10 sender sockets. A datagram holds 1-3 packets,
each a ground station's (255/190) HEARTBEAT or PARAM_REQUEST_READ, unsigned, signed with the
link's key or with another key, or a packet carrying the vehicle's own system id (1: a
reflection of what the vehicle sent, signed with its key when it has one), or garbage; a
datagram may be truncated. Oracles, none the code under test: what a datagram holds is a fresh
pymavlink parser's reading (``contents``); a packet is authentic when its bytes are exactly
those the right-key signer made (its timestamps only move on, so every authentic packet is
fresh); the peer list follows the documented rule: a sender is learned from a decoded,
accepted packet only (not its own id; with a key, authentic), at most 8 (``MAX_UDP_PEERS``),
the oldest evicted first. Properties: the peer list is exactly the model's; ``rx_packets``,
``rx_own_system_id`` and (with a key) ``rx_refused`` count exactly the decoded, own-id and
refused packets; a sender of nothing accepted never receives telemetry.
"""

from __future__ import annotations

import select
import socket

import pytest
from hypothesis import event, given, strategies as st
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import MAX_UDP_PEERS, TelemetryLink
from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.test_fuzz_mavlink import contents
from tests.interfaces.test_mavlink_signing import KEY, OTHER_KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK

SENDERS = 10  # more than MAX_UDP_PEERS: eviction is exercised
KINDS = ("gcs", "gcs", "own", "wrong_key", "unsigned", "garbage")
PACKET = st.tuples(st.sampled_from(KINDS), st.booleans(), st.binary(min_size=1, max_size=40))
DATAGRAM = st.tuples(st.integers(0, SENDERS - 1), st.lists(PACKET, min_size=1, max_size=3),
                     st.none() | st.none() | st.none() | st.integers(0, 120))


class Makers:
    """The encoders of every kind of packet; ``authentic`` records the right-key signer's."""

    def __init__(self, keyed: bool, wall: FakeWall) -> None:
        self.keyed = keyed
        self.gcs = packer(KEY if keyed else None, wall)
        self.wrong = packer(OTHER_KEY, wall)
        self.plain = packer(None, wall)
        self.own = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)  # the vehicle's ids
        if keyed:
            self.own.signing.secret_key = KEY
            self.own.signing.sign_outgoing = True
            self.own.signing.timestamp = self.gcs.signing.timestamp
        self.authentic: set[bytes] = set()

    def make(self, kind: str, read: bool, junk: bytes) -> bytes:
        if kind == "garbage":
            return junk
        mav = {"gcs": self.gcs, "own": self.own, "wrong_key": self.wrong, "unsigned": self.plain}[kind]
        msg = (mavlink2.MAVLink_param_request_read_message(1, 1, b"RR_KP", -1) if read
               else mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3))
        packet = bytes(msg.pack(mav))
        if kind == "gcs":
            self.authentic.add(packet)
        return packet


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    s.setblocking(False)
    return s


@pytest.mark.parametrize("keyed", [False, True], ids=["no_key", "key"])
@fuzz_settings(120)
@given(datagrams=st.lists(DATAGRAM, min_size=1, max_size=12))
def test_udpin_learns_peers_only_from_decoded_accepted_packets(keyed, datagrams):
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY if keyed else None,
                         signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    senders = [_udp() for _ in range(SENDERS)]
    makers = Makers(keyed, wall)
    try:
        model: list = []  # the documented peer rule, in learning order
        decoded = own = refused = 0
        for who, packets, cut in datagrams:
            datagram = b"".join(makers.make(*p) for p in packets)
            if cut is not None:
                datagram = datagram[:cut] or b"\0"
            senders[who].sendto(datagram, addr)
            for msg in contents(datagram):
                decoded += 1
                if msg.get_srcSystem() == 1:
                    own += 1
                elif keyed and bytes(msg.get_msgbuf()) not in makers.authentic:
                    refused += 1
                else:
                    peer = senders[who].getsockname()
                    if peer not in model:
                        if len(model) >= MAX_UDP_PEERS:
                            model.pop(0)
                        model.append(peer)
        with bounded():
            while select.select([link], [], [], 0.02)[0]:
                link.poll()
        event(f"{len(model)} peers")
        assert list(link.peers) == model
        assert (link.rx_packets, link.rx_own_system_id) == (decoded, own)
        assert link.rx_refused == refused
        link.attitude(5, 0.3, 0, 0, 0, 0, 0)
        for s in senders:
            try:
                got = s.recv(65535)
            except BlockingIOError:
                got = None
            if s.getsockname() in model:
                if got is None:
                    select.select([s], [], [], 1.0)
                    got = s.recv(65535)
                assert got
            else:
                assert got is None, "a sender of nothing accepted got telemetry"
    finally:
        link.close()
        for s in senders:
            s.close()
