"""With ``--mavlink-unsigned-reads`` an unsigned reader's PARAM_REQUEST_LIST must not restart a
list being streamed (issue 14, review 14b, minor): the parameter server answers a list request
by streaming every PARAM_VALUE, ``burst`` per poll, and a new request restarts the stream at
index 0; an unsigned reader repeating its request faster than the stream runs kept the signed
ground station from ever getting the end of the list. Now an unsigned PARAM_REQUEST_LIST that
arrives while a list is streamed is ignored (counted in ``unsigned_list_restarts_ignored``); a
signed one still restarts it, and an unsigned one starts a list when none runs.
"""

from __future__ import annotations

import socket
import time

from pymavlink.dialects.v20 import common as mavlink2

from fsw import main as fsw_main
from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK

BURST = 2  # PARAM_VALUE per poll, small so the rv_roll list (8 parameters) takes 4 polls


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    return s


def _indices(sock: socket.socket) -> set[int]:
    parser = mavlink2.MAVLink(None)
    got = set()
    sock.setblocking(False)
    try:
        while True:
            for m in parser.parse_buffer(sock.recv(65535)) or ():
                if m.get_type() == "PARAM_VALUE":
                    got.add(m.param_index)
    except BlockingIOError:
        return got


def _poll_one(link: TelemetryLink) -> None:
    n = link.rx_packets
    deadline = time.monotonic() + 2
    while link.rx_packets == n and time.monotonic() < deadline:
        link.poll()
        time.sleep(0.002)


def test_an_unsigned_reader_does_not_restart_the_signed_stations_list():
    wall = FakeWall()
    table = fsw_main.app_module("rv_roll").new_param_table()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", params=table, signing_key=KEY,
                         signing_clock_s=wall, unsigned_reads=True)
    link.params.burst = BURST
    addr = (LOOPBACK, link.local_address[1])
    gcs, reader = _udp(), _udp()
    try:
        signed, plain = packer(KEY, wall), packer(None, wall)
        gcs.sendto(bytes(signed.param_request_list_encode(1, 1).pack(signed)), addr)
        _poll_one(link)
        count = link.params.count
        polls = 0
        while link.params.pending and polls < 2 * count:
            # the unsigned reader asks for the whole list again before every poll
            reader.sendto(bytes(plain.param_request_list_encode(1, 1).pack(plain)), addr)
            _poll_one(link)
            polls += 1
        assert _indices(gcs) == set(range(count))  # the signed station got the whole list
        assert polls == -(-count // BURST) - 1  # in ceil(8 / 2) polls, the first included
        assert link.unsigned_list_restarts_ignored == polls
        # with no list running, an unsigned reader's request is served
        reader.sendto(bytes(plain.param_request_list_encode(1, 1).pack(plain)), addr)
        _poll_one(link)
        assert link.params.pending == count - BURST
    finally:
        link.close()
        gcs.close()
        reader.close()
