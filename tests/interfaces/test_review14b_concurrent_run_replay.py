"""Review 14b of issue 14: a signed PARAM_SET captured from one fsw run is accepted by another
run that uses the same key and is running at the same time.

The README: "Replays across fsw runs: ... a correctly signed PARAM_SET captured in one run was
accepted by the next one started within 60 s; now a new stream's first timestamp must also be
no older than the fsw's start", and in "Not done yet": "replays across fsw runs are refused".
That holds for a run started *after* the capture only. Every fsw is system 1 / component 1, and
the README's setup gives all of them one key (``~/.hil/mav.key`` or ``HIL_MAVLINK_KEY_FILE``),
so two runs at once (two terminals, a campaign with the variable set) are the same vehicle to
the signature: a run that has not yet heard the ground station's stream (link id, 255, 190)
takes the first packet of it it sees, from whoever sends it. The attacker needs no key, only
the packet: e.g. from run A's ``telemetry.tlog``, which records every received packet and is
created with the process umask (0644 here). Reproduced on e150bc4: CTRL_PD becomes 27 in run B,
which no ground station addressed, ``rx_refused`` 0.

A fix is either technical (a per-run system id or link key) or a stated limitation (one key
per concurrently running fsw, the tlog private): if the latter, make this a strict xfail
naming the README sentence.

Decision (h-sec4): a documented limitation, this test a strict xfail. A per-run system id would
need every ground station told which id each run has, and a broadcast (target 0) write would
still reach both; the tlog that handed the attacker the packet is now private (mode 0600,
tests/interfaces/test_review14b_setup_signing_key_in_tlog.py).
"""

from __future__ import annotations

import socket
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from fsw import main as fsw_main
from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK

def _vehicle(wall: FakeWall):
    """A keyed rv_roll fsw link in flight (udpin on loopback) and its parameter table."""
    table = fsw_main.app_module("rv_roll").new_param_table()
    table.start_flight()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", params=table, signing_key=KEY, signing_clock_s=wall)
    return link, table


def _deliver(link: TelemetryLink, datagram: bytes, sender: socket.socket) -> None:
    n = link.rx_packets
    sender.sendto(datagram, (LOOPBACK, link.local_address[1]))
    deadline = time.monotonic() + 2
    while link.rx_packets == n and time.monotonic() < deadline:
        link.poll()
        time.sleep(0.002)
    assert link.rx_packets == n + 1


@pytest.mark.xfail(strict=True, reason=(
    "documented limitation (README, MAVLink 2 signing: 'One key per vehicle'): the signing "
    "spec's streams are per (link id, system id, component id) of the sender, so two fsw runs "
    "with one key and the same ids cannot tell a packet meant for the other; give each "
    "concurrently running vehicle its own key"))
def test_a_packet_captured_from_one_run_is_refused_by_a_concurrent_run_with_the_same_key():
    wall = FakeWall()
    run_a, table_a = _vehicle(wall)
    run_b, table_b = _vehicle(wall)  # started at the same moment, same key file
    gcs, attacker = (socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2))
    try:
        wall.t += 1.0
        before = table_b.get("CTRL_PD")
        gcs_mav = packer(KEY, wall, link_id=0)
        # the operator sets CTRL_PD=27 on run A (CTRL_PD: rv_roll FLIGHT parameter, 25 by default)
        packet = bytes(mavlink2.MAVLink_param_set_message(1, 1, b"CTRL_PD", 27.0, 9).pack(gcs_mav))
        _deliver(run_a, packet, gcs)
        assert table_a.get("CTRL_PD") == 27.0  # accepted where it was meant to go
        _deliver(run_b, packet, attacker)  # the same bytes, re-sent to run B
        assert table_b.get("CTRL_PD") == before, "run B applied a PARAM_SET captured from run A"
        assert run_b.rx_refused == 1
    finally:
        for s in (gcs, attacker):
            s.close()
        run_a.close()
        run_b.close()
