"""MAVLink 2 signing on the flight software's link: pymavlink as attacker and as ground station.

The signing block and its checks are those of the MAVLink 2 message signing spec
(https://mavlink.io/en/guide/message_signing.html): link id, 48-bit timestamp in 10 us units
since 2015-01-01, signature = first 6 bytes of sha256(key + packet up to the signature); a
timestamp not newer than the last one of the same (link id, system, component) stream is a
replay; a new stream's first timestamp may be at most one minute old.

The attacker packs messages with a bare pymavlink ``MAVLink`` object (its own signer, so the
packets are what a real signing ground station sends) and sends them over a socketpair; the
ground-station test uses a mavutil UDP connection with ``setup_signing``, as MAVProxy does.
"""

from __future__ import annotations

import hashlib
import socket
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink import signing as sig
from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_param_server import REAL32, FakeTable
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, drain, ground, pair_link, recv

KEY = hashlib.sha256(b"hilbench signing test key").digest()
OTHER_KEY = hashlib.sha256(b"somebody else's key").digest()


class FakeWall:
    """A settable Unix-seconds clock shared by the link and the attacker."""

    def __init__(self) -> None:
        self.t = 1_765_000_000.0  # Dec 2025: any time after 2015 will do

    def __call__(self) -> float:
        return self.t


def packer(key: bytes | None, wall: FakeWall, link_id: int = 1, offset_s: float = 0.0):
    """A ground station's encoder (system 255, component 190), signing with ``key`` at
    ``wall() + offset_s`` when a key is given."""
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.link_id = link_id
        mav.signing.sign_outgoing = True
        mav.signing.timestamp = sig.now_ticks(lambda: wall() + offset_s)
    return mav


def param_set(mav, value: float, name: bytes = b"RR_KP") -> bytes:
    return bytes(mav.param_set_encode(1, 1, name, value, REAL32).pack(mav))


@pytest.fixture
def signed_vehicle():
    """(link, other end, parser, table, wall): a keyed link with a parameter table."""
    wall = FakeWall()
    table = FakeTable()
    link, peer, parser = pair_link(params=table, signing_key=KEY, signing_link_id=3,
                                   signing_clock_s=wall)
    yield link, peer, parser, table, wall
    link.close()
    peer.close()


def _exchange(link, peer, parser, packet: bytes) -> list:
    peer.send(packet)
    link.poll()
    return drain(peer, parser)


def _warnings(msgs) -> list[str]:
    return [m.text for m in msgs if m.get_type() == "STATUSTEXT"
            and m.severity == mavlink2.MAV_SEVERITY_WARNING]


def test_everything_sent_is_signed_with_link_id_and_wall_clock_timestamp(signed_vehicle):
    link, peer, _, _, wall = signed_vehicle
    link.heartbeat("INIT", False, False)
    link.attitude(1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
    check = sig.Verifier(KEY, wall)
    packets = []
    peer.settimeout(0.5)
    for _ in range(3):  # HEARTBEAT, mode STATUSTEXT, ATTITUDE
        packets.append(peer.recv(65535))
    for packet in packets:
        assert packet[2] & sig.IFLAG_SIGNED
        assert packet[-13] == 3  # signing_link_id
        stamp = int.from_bytes(packet[-12:-6], "little")
        # spec: 10 us units since 2015-01-01 00:00 UTC (Unix 1420070400)
        assert abs(stamp - (wall.t - 1_420_070_400) * 100_000) <= 10
        assert check.check(packet) == sig.OK
    assert sig.Verifier(OTHER_KEY, wall).check(packets[0]) == sig.BAD_SIGNATURE


def test_signed_write_accepted(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    answers = _exchange(link, peer, parser, param_set(packer(KEY, wall), 2.5))
    assert table.values["RR_KP"] == 2.5
    assert [m.param_value for m in answers if m.get_type() == "PARAM_VALUE"] == [2.5]
    assert link.rx_refused == 0 and not _warnings(answers)


def _bit_flipped(packet: bytes) -> bytes:
    return packet[:-1] + bytes([packet[-1] ^ 0x01])


ATTACKS = {
    # name: (how the packet is made, the reason counted)
    "unsigned": (lambda wall: param_set(packer(None, wall), 9.0), "unsigned"),
    "bit_flipped_signature": (lambda wall: _bit_flipped(param_set(packer(KEY, wall), 9.0)),
                              "bad_signature"),
    "wrong_key": (lambda wall: param_set(packer(OTHER_KEY, wall), 9.0), "bad_signature"),
    # a new stream more than one minute behind our clock (spec): 61 s
    "past_timestamp": (lambda wall: param_set(packer(KEY, wall, offset_s=-61.0), 9.0),
                       "stale_timestamp"),
    # [C] MAX_FUTURE_S = 60: 3600 s ahead is far beyond it
    "far_future_timestamp": (lambda wall: param_set(packer(KEY, wall, offset_s=3600.0), 9.0),
                             "future_timestamp"),
}


@pytest.mark.parametrize("attack", sorted(ATTACKS))
def test_each_attack_is_dropped_counted_and_reported(signed_vehicle, attack):
    link, peer, parser, table, wall = signed_vehicle
    make, reason = ATTACKS[attack]
    answers = _exchange(link, peer, parser, make(wall))
    assert table.values["RR_KP"] == 1.5 and table.set_calls == []  # unchanged, never reached
    assert not [m for m in answers if m.get_type() == "PARAM_VALUE"]
    assert link.rx_refused == 1 and link.refused_by_reason[reason] == 1
    assert link.counters()["refused"][reason] == 1
    [text] = _warnings(answers)
    assert text.startswith("dropped 1: ") and text.endswith(" PARAM_SET 255/190")


def test_replayed_packet_is_refused(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    gcs = packer(KEY, wall)
    captured = param_set(gcs, 2.5)
    _exchange(link, peer, parser, captured)
    _exchange(link, peer, parser, param_set(gcs, 3.0))
    assert table.values["RR_KP"] == 3.0
    answers = _exchange(link, peer, parser, captured)  # the attacker re-sends what it recorded
    assert table.values["RR_KP"] == 3.0
    assert link.refused_by_reason["replayed"] == 1 and link.rx_refused == 1
    assert "replayed PARAM_SET" in _warnings(answers)[0]


def test_packet_captured_in_one_fsw_run_is_refused_by_the_next_one():
    # Issue 14: replays refused across fsw processes too. A process's whole signing state is
    # its link's Verifier (nothing is shared or persisted), so "a new fsw process" is a new
    # keyed link made after the capture, both on the real wall clock. The spec's rule alone
    # (a new stream at most one minute old) accepted the capture in the second run: the new
    # link knows no stream. Failed before the start-time rule (signing.Verifier.start_ticks).
    first = FakeTable()
    link, peer, parser = pair_link(params=first, signing_key=KEY)
    try:
        captured = param_set(packer(KEY, time.time), 2.5)  # the attacker records it on the wire
        _exchange(link, peer, parser, captured)
        assert first.values["RR_KP"] == 2.5  # accepted by the run it was made for
    finally:
        link.close()
        peer.close()
    time.sleep(0.01)  # the next run starts (well within the spec's 60 s window)
    second = FakeTable()
    link, peer, parser = pair_link(params=second, signing_key=KEY)
    try:
        answers = _exchange(link, peer, parser, captured)
        assert second.values["RR_KP"] == 1.5 and second.set_calls == []  # unchanged, never reached
        assert link.rx_refused == 1 and link.refused_by_reason["stale_timestamp"] == 1
        assert "stale timestamp PARAM_SET 255/190" in _warnings(answers)[0]
        # a ground station signing at the wall clock is taken by the new run
        _exchange(link, peer, parser, param_set(packer(KEY, time.time), 3.0))
        assert second.values["RR_KP"] == 3.0
    finally:
        link.close()
        peer.close()


def test_older_timestamp_on_a_known_stream_is_a_replay(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    _exchange(link, peer, parser, param_set(packer(KEY, wall), 2.5))
    # same link id, system and component, 1 s older: not newer than the last one seen
    _exchange(link, peer, parser, param_set(packer(KEY, wall, offset_s=-1.0), 4.0))
    assert table.values["RR_KP"] == 2.5 and link.refused_by_reason["replayed"] == 1


def test_forged_future_packet_does_not_lock_out_the_ground_station(signed_vehicle):
    """pymavlink's own check records a stream's timestamp before checking the signature; a
    forged packet with a timestamp 50 s ahead (inside the future bound) would then make every
    genuine packet of that stream a replay. Here only verified packets move the stream on."""
    link, peer, parser, table, wall = signed_vehicle
    _exchange(link, peer, parser, param_set(packer(OTHER_KEY, wall, offset_s=50.0), 9.0))
    _exchange(link, peer, parser, param_set(packer(KEY, wall), 2.5))
    assert link.refused_by_reason["bad_signature"] == 1 and link.rx_refused == 1
    assert table.values["RR_KP"] == 2.5


def test_unsigned_commands_are_refused_and_never_reach_the_handler():
    wall = FakeWall()
    calls = []
    link, peer, parser = pair_link(signing_key=KEY, signing_clock_s=wall,
                                   on_command=lambda cmd, args: calls.append(cmd) or 0)
    try:
        attacker = packer(None, wall)
        for packet in (attacker.command_long_encode(1, 1, 31000, 0, 1, 0, 0, 0, 0, 0, 0),
                       attacker.command_int_encode(1, 1, 0, 31000, 0, 0, 1, 0, 0, 0, 0, 0, 0)):
            peer.send(bytes(packet.pack(attacker)))
        link.poll()
        assert calls == [] and link.refused_by_reason["unsigned"] == 2
        assert not [m for m in drain(peer, parser) if m.get_type() == "COMMAND_ACK"]
        gcs = packer(KEY, wall)
        peer.send(bytes(gcs.command_long_encode(1, 1, 31000, 0, 1, 0, 0, 0, 0, 0, 0).pack(gcs)))
        link.poll()
        assert calls == [31000]
    finally:
        link.close()
        peer.close()


def test_warning_at_most_once_per_second(signed_vehicle):
    link, peer, parser, _, wall = signed_vehicle
    attacker = packer(None, wall)
    texts = []
    for _ in range(10):  # 10 packets within 0.9 s
        texts += _warnings(_exchange(link, peer, parser, param_set(attacker, 9.0)))
        wall.t += 0.1
    assert link.rx_refused == 10
    assert texts == ["dropped 1: unsigned PARAM_SET 255/190"]
    wall.t += 0.2  # more than 1 s after the first report: the other 9 are reported in one line
    link.poll()
    assert _warnings(drain(peer, parser)) == ["dropped 9: unsigned PARAM_SET 255/190"]


@pytest.mark.parametrize("unsigned_reads", [False, True])
def test_unsigned_reads_only_when_allowed(unsigned_reads):
    wall = FakeWall()
    table = FakeTable()
    link, peer, parser = pair_link(params=table, signing_key=KEY, signing_clock_s=wall,
                                   unsigned_reads=unsigned_reads)
    try:
        attacker = packer(None, wall)
        read = bytes(attacker.param_request_read_encode(1, 1, b"RR_KP", -1).pack(attacker))
        values = [m for m in _exchange(link, peer, parser, read) if m.get_type() == "PARAM_VALUE"]
        assert len(values) == (1 if unsigned_reads else 0)
        assert link.refused_by_reason["unsigned"] == (0 if unsigned_reads else 1)
        _exchange(link, peer, parser, param_set(attacker, 9.0))  # a write never passes unsigned
        assert table.values["RR_KP"] == 1.5 and table.set_calls == []
    finally:
        link.close()
        peer.close()


def test_without_a_key_the_link_is_open_as_before():
    table = FakeTable()
    link, peer, parser = pair_link(params=table)
    try:
        _exchange(link, peer, parser, param_set(packer(None, FakeWall()), 2.5))
        assert table.values["RR_KP"] == 2.5
        counters = link.counters()
        assert counters["signed"] is False and counters["rx_refused"] == 0
    finally:
        link.close()
        peer.close()


def test_pymavlink_ground_station_with_the_key_sets_a_parameter_over_udp():
    """mavutil with setup_signing (what MAVProxy's signing module does) against the link."""
    conn, port = ground()
    conn.setup_signing(KEY, sign_outgoing=True, link_id=5)
    table = FakeTable()
    link = TelemetryLink(f"udpout:{LOOPBACK}:{port}", params=table, signing_key=KEY)
    try:
        link.heartbeat("INIT", False, False)
        hb = recv(conn, "HEARTBEAT")
        assert hb._signed  # pymavlink verified our signature with the same key
        conn.mav.param_set_send(1, 1, b"RR_DEADBAND", 0.25, REAL32)
        answer = recv(conn, "PARAM_VALUE", link=link)
        assert answer._signed and answer.param_id == "RR_DEADBAND"
        assert answer.param_value == pytest.approx(0.25)
        assert table.values["RR_DEADBAND"] == 0.25 and link.rx_refused == 0
    finally:
        link.close()
        conn.close()


def test_keyed_udpin_link_learns_peers_only_from_accepted_packets():
    """An unsigned sender gets no telemetry and cannot push the ground station out of the
    (8-entry) peer list; the signed ground station gets it."""
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(10)]
    try:
        gcs, attackers = socks[0], socks[1:]
        gcs_mav = packer(KEY, wall)
        gcs.sendto(bytes(gcs_mav.heartbeat_encode(6, 8, 0, 0, 4).pack(gcs_mav)), addr)
        for s in attackers:  # nine unsigned senders, more than the peer list holds
            mav = packer(None, wall)
            s.sendto(bytes(mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)), addr)
        deadline = time.monotonic() + 2
        while link.rx_packets < 10 and time.monotonic() < deadline:
            link.poll()
            time.sleep(0.005)
        assert link.refused_by_reason["unsigned"] == 9
        link.attitude(5, 0.3, 0, 0, 0, 0, 0)
        gcs.settimeout(1.0)
        assert gcs.recv(65535)  # the signed station is still a peer
        for s in attackers:
            s.setblocking(False)
            with pytest.raises(BlockingIOError):
                s.recv(65535)
    finally:
        link.close()
        for s in socks:
            s.close()
