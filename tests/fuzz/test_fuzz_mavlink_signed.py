"""Fuzzing the MAVLink receive path of a link that has a signing key (issue 14).

Each input is a sequence of datagrams sent to a keyed ``TelemetryLink`` serving a real app's
parameter table in flight. A datagram holds packets that are, each: signed with the right key
(its timestamp moving on), replayed (an earlier such packet sent again), signed with the wrong
key, unsigned, signed with the right key but a timestamp 61 s old on a new stream or 3600 s
ahead, a right-key packet with one bit flipped; datagrams are also concatenated, truncated or
padded.

Oracles, none of them the code under test: which packets are correctly signed is known from how
they were made (a packet counts as authentic only when its bytes are exactly those the
right-key signer produced; any flipped bit makes another packet); whether it is fresh follows
the MAVLink signing spec's rules, kept here per (link id, system, component) stream: newer than
the last accepted timestamp of its stream, at most 60 s old (the spec's rule for a new stream;
ours for every packet), [C] at most 60 s ahead, and a new stream not older than the link's
start (``before_start`` packets, 30 s old, are refused by that rule alone: removing it fails
this test); what a datagram contains is a fresh pymavlink parser's reading; whether a PARAM_SET may
change the table is the table's declared contract (tests/fuzz/test_fuzz_mavlink.py).
Properties: ``poll`` never raises and returns within the bound; every decodable packet that is
not authentic and fresh is counted once in ``rx_refused`` and changes nothing; the table holds
exactly the values of the authentic, fresh, acceptable PARAM_SETs.
"""

from __future__ import annotations

import socket

from hypothesis import event, given, strategies as st
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink import signing as sig
from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.test_fuzz_mavlink import FLOAT, Vehicle, contents, flip, for_me, param_id_variants, \
    param_values, targets
from fsw import main as fsw_main

APP = "rv_roll"
KEY = bytes(range(1, 33))
WRONG_KEY = bytes(range(2, 34))
WALL_S = 1_765_000_000.0  # a fixed wall clock for link and oracle (Dec 2025)
NOW = sig.now_ticks(lambda: WALL_S)
TICKS_PER_S = 100_000  # spec: 10 us units
WINDOW = 60 * TICKS_PER_S  # spec: a new stream at most one minute old; [C] at most 60 s ahead

KINDS = ("signed", "signed", "signed", "replay", "wrong_key", "unsigned", "stale", "future", "flip",
         "before_start")
START = NOW  # the link's Verifier is made at the fixed wall clock: no new stream before it


def messages():
    defs = {d.name: d for d in fsw_main.app_module(APP).PARAMS}
    names = sorted(defs)
    param_set = st.sampled_from(names).flatmap(lambda n: st.builds(
        mavlink2.MAVLink_param_set_message, targets(), targets(), param_id_variants(n), param_values(defs[n]),
        st.integers(0, 255)))
    read = st.builds(mavlink2.MAVLink_param_request_read_message, targets(), targets(),
                     st.sampled_from(names).map(str.encode), st.integers(-1, 40))
    command = st.builds(mavlink2.MAVLink_command_long_message, targets(), targets(),
                        st.sampled_from([400, 512, 520]) | st.integers(0, 65535), st.integers(0, 255),
                        *([FLOAT] * 7))
    return st.one_of(param_set, param_set, read, command)


#: one packet: (message, how it is made, its link id, a number for bit flips / replays)
PACKET = st.tuples(messages(), st.sampled_from(KINDS), st.integers(0, 2), st.integers(0, 10**6))
#: one datagram: packets, then cut to a length or padded (None: as is)
DATAGRAM = st.tuples(st.lists(PACKET, min_size=1, max_size=3),
                     st.none() | st.none() | st.integers(0, 200) | st.binary(min_size=1, max_size=16))


class Ground:
    """The sending side: signers per link id, and the oracle's record of what was made."""

    def __init__(self) -> None:
        self.signers: dict[tuple[bytes, int, int], mavlink2.MAVLink] = {}
        self.authentic: dict[bytes, tuple[tuple[int, int, int], int]] = {}  # bytes -> (stream, ts)
        self.made: list[bytes] = []
        self.last: dict[tuple[int, int, int], int] = {}  # oracle: last accepted ts per stream

    def _signer(self, key: bytes | None, link_id: int, start: int) -> mavlink2.MAVLink:
        mav = self.signers.get((key, link_id, start))
        if mav is None:
            mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
            if key is not None:
                mav.signing.secret_key = key
                mav.signing.link_id = link_id
                mav.signing.sign_outgoing = True
                mav.signing.timestamp = start
            self.signers[(key, link_id, start)] = mav
        return mav

    def make(self, msg, kind: str, link_id: int, n: int) -> bytes:
        if kind == "replay" and self.made:
            return self.made[n % len(self.made)]
        if kind == "unsigned":
            return bytes(msg.pack(self._signer(None, 0, 0)))
        if kind == "wrong_key":
            return bytes(msg.pack(self._signer(WRONG_KEY, link_id, NOW)))
        # right key: a fresh stream timestamp, one 61 s old (on link ids 10+), 3600 s ahead (20+),
        # or 30 s old (30+: inside the spec's minute, but before the link started)
        start = {"stale": NOW - 61 * TICKS_PER_S, "future": NOW + 3600 * TICKS_PER_S,
                 "before_start": NOW - 30 * TICKS_PER_S}.get(kind, NOW)
        lid = link_id + {"stale": 10, "future": 20, "before_start": 30}.get(kind, 0)
        mav = self._signer(KEY, lid, start)
        stamp = mav.signing.timestamp
        packet = bytes(msg.pack(mav))
        self.authentic[packet] = ((lid, 255, 190), stamp)
        self.made.append(packet)
        if kind == "flip":
            return flip(packet, n)
        return packet

    def accepts(self, packet: bytes) -> bool:
        """Oracle: authentic (made with the right key, unchanged) and fresh (spec rules)."""
        made = self.authentic.get(bytes(packet))
        if made is None:
            return False
        stream, stamp = made
        if stamp > NOW + WINDOW:
            return False
        last = self.last.get(stream)
        if (last is not None and stamp <= last) or stamp < NOW - WINDOW or (last is None and stamp < START):
            return False
        self.last[stream] = stamp
        return True


def signed_vehicle() -> tuple[Vehicle, socket.socket]:
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    v = Vehicle(APP, b, a)
    link = v.link
    # the same link, keyed: rebuilt over the same socket with the key and the fixed clock
    fd = link._sock.detach()
    link.close()
    v.link = type(link).from_socket_fd(fd, modes=v.module.MODES, params=v.table, signing_key=KEY,
                                       signing_clock_s=lambda: WALL_S)
    return v, b


@fuzz_settings(200)
@given(datagrams=st.lists(DATAGRAM, min_size=1, max_size=6))
def test_signed_link_handles_only_authentic_fresh_packets(datagrams):
    v, ground_sock = signed_vehicle()
    ground = Ground()
    try:
        expected_values = v.table.values()
        for packets, shape in datagrams:
            datagram = b"".join(ground.make(*p) for p in packets)
            if isinstance(shape, int):
                datagram = datagram[:shape]
            elif isinstance(shape, bytes):
                datagram += shape
            refused = v.link.rx_refused
            v.answers()
            ground_sock.send(datagram)
            with bounded():
                v.link.poll()
            expected_refused = 0
            for msg in contents(datagram):
                if not ground.accepts(msg.get_msgbuf()):
                    expected_refused += 1
                    event("refused")
                    continue
                event("accepted")
                if msg.get_type() == "PARAM_SET" and for_me(msg) and \
                        v.accepts(msg.param_id, msg.param_value, expected_values):
                    expected_values[msg.param_id] = msg.param_value
                    event("authentic PARAM_SET applied")
            assert v.link.rx_refused - refused == expected_refused
            assert v.table.values() == expected_values
            assert sum(v.link.refused_by_reason.values()) == v.link.rx_refused
    finally:
        v.close()
