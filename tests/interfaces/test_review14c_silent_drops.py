"""Review 14c of issue 14 (MAVLink 2 signing): two ways an attacker without the key silences the
drop reports the issue requires.

Issue 14: "unsigned, wrongly signed and replayed ... packets are dropped, counted
(``fsw_stats.json``, summary) and reported once per second as a WARNING STATUSTEXT". README
(MAVLink 2 signing): "reported as a WARNING STATUSTEXT ``dropped N: REASON KIND SYS/COMP from
IP:PORT`` at most once per second per sender (ground stations sharing 255/190 each see their
own drops ...)", and ``hil monitor --key`` "tells you when the vehicle dropped its packet ...
taking as its own only the drop reports that name its socket's address".

1. Own system id. ``TelemetryLink._receive`` drops a packet carrying the vehicle's own system
   id (1) *before* the signature check, counting it only in ``rx_own_system_id``: no
   ``refused`` reason, no WARNING. That rule was made for the vehicle's own signed packets
   reflected back (review 14b); but an attacker who puts system id 1 in an *unsigned* PARAM_SET
   (or COMMAND_LONG) is never reported: the operator's alarm is silenced by one header byte.
   The vehicle never sends PARAM_SET, so such a packet is no reflection.
2. Drop attribution by sender is capped for ever. ``refused_by_source`` names at most
   ``MAX_DROP_SOURCES`` (8) addresses over the whole run, and the report's ``from IP:PORT``
   comes from it: once 8 ports have each sent one refused packet (even long ago), every later
   sender's drops are reported without an address, so a ground station with the wrong key (or
   none) is never told its packet was dropped (``hil monitor`` matches ``from`` its own address).

Reproduced on main 8a9c7be: both tests fail (1: no WARNING at all; 2: the report of the
ninth sender has no ``from``).
"""

from __future__ import annotations

import socket

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import DROP_REPORT_PERIOD_S, MAX_DROP_SOURCES, TelemetryLink
from tests.interfaces.test_mavlink_signing import (  # noqa: F401  (signed_vehicle: a fixture)
    KEY, FakeWall, _exchange, _warnings, packer, param_set, signed_vehicle)
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, drain


def test_unsigned_write_with_the_vehicles_own_system_id_is_reported(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    forger = packer(None, wall)
    forger.srcSystem = 1  # the vehicle's own id, as any attacker can write in the header
    texts = _warnings(_exchange(link, peer, parser, param_set(forger, 9.0)))
    wall.t += DROP_REPORT_PERIOD_S + 0.1  # the once-per-second report is due by now
    link.poll()
    texts += _warnings(drain(peer, parser))
    assert table.set_calls == [] and table.values["RR_KP"] == 1.5  # never reached the handler
    # issue 14: dropped, counted and reported once per second as a WARNING STATUSTEXT
    assert any(t.startswith("dropped 1:") and "PARAM_SET" in t for t in texts), \
        f"unsigned PARAM_SET with system id 1 dropped silently (WARNINGs: {texts}, " \
        f"rx_own_system_id={link.rx_own_system_id}, rx_refused={link.rx_refused})"


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    s.settimeout(1.0)
    return s


def _recv_texts(sock: socket.socket, parser) -> list[str]:
    sock.setblocking(False)
    texts = []
    try:
        while True:
            for m in parser.parse_buffer(sock.recv(65535)) or []:
                if m.get_type() == "STATUSTEXT" and m.severity == mavlink2.MAV_SEVERITY_WARNING:
                    texts.append(m.text)
    except BlockingIOError:
        pass
    return texts


def test_drops_of_a_new_sender_are_attributed_after_old_senders_went_quiet():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    addr = (LOOPBACK, link.local_address[1])
    gcs = _udp()  # the signed ground station: a peer, so it gets the vehicle's STATUSTEXTs
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = True
    probes = [_udp() for _ in range(MAX_DROP_SOURCES)]
    late = _udp()  # a ground station started later, e.g. with the wrong key file
    try:
        station = packer(KEY, wall)
        gcs.sendto(bytes(station.heartbeat_encode(6, 8, 0, 0, 4).pack(station)), addr)
        link.poll()
        attacker = packer(None, wall)
        for s in probes:  # one unsigned packet from each of 8 ports, at the start of the run
            s.sendto(param_set(attacker, 1.0), addr)
        for _ in range(20):
            link.poll()
        wall.t += 60.0  # a minute later, the 8 ports long silent
        link.poll()
        _recv_texts(gcs, parser)
        late_port = late.getsockname()[1]
        late.sendto(param_set(packer(None, wall), 2.0), addr)
        for _ in range(20):
            link.poll()
        wall.t += DROP_REPORT_PERIOD_S + 0.1
        link.poll()
        texts = _recv_texts(gcs, parser)
        assert texts, "no drop report at all"
        # README: reported per sender, "dropped N: REASON KIND SYS/COMP from IP:PORT"
        # (a report longer than 50 bytes comes in STATUSTEXT chunks: joined here)
        assert f"from {LOOPBACK}:{late_port}" in "".join(texts), \
            f"the late sender's drop is not attributed to it: {texts}"
    finally:
        for s in (gcs, late, *probes):
            s.close()
        link.close()
