"""Paced telemetry (interfaces/mavlink/telemetry.py ``sends_per_cycle``; the realtime fsw's).

The rv_roll app runs 1 s of 1 kHz ticks twice, with a link that sends at once (lockstep) and a
paced one (``REALTIME_SENDS_PER_CYCLE`` = 1, ``service()`` after each tick, as the realtime
node does). The wire must carry the same packets, byte for byte (same fields, same order, same
sequence numbers; SYS_STATUS.load aside, the control group's measured CPU time, which no two
runs share), at most one per cycle, at the promised rates: TLM_HZ 50 -> 50 ATTITUDE and
50 of each NAMED_VALUE_FLOAT a second (the app's rate-group table, fsw/apps/rv_roll/app.py),
HEARTBEAT at 1 Hz; each sent within MAX_BACKLOG cycles of its group's tick (in fact within the
8 messages queued ahead of it at tick 0: the telemetry and heartbeat groups' burst).
"""

from __future__ import annotations

import socket

from pymavlink.dialects.v20 import common as mavlink2

from fsw import main as fsw_main
from interfaces.mavlink.telemetry import MAX_BACKLOG, REALTIME_SENDS_PER_CYCLE, TelemetryLink
from tools import apps

TICKS = 1000  #: 1 s at the 1 kHz base rate


def _run(sends_per_cycle: int) -> list[list[bytes]]:
    """The datagrams on the wire after each tick of a 1 s rv_roll run (no inputs: INIT, then
    FAILSAFE; what is sent is what matters here, not the mode)."""
    # UDP on loopback: its receive queue holds a whole burst (a Unix datagram socket's, 10 packets)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b.bind(("127.0.0.1", 0))
    b.setblocking(False)
    table = apps.get("rv_roll").fsw.new_param_table()
    link = TelemetryLink(f"udpout:127.0.0.1:{b.getsockname()[1]}", modes=("INIT", "ACTIVE", "FAILSAFE"),
                         params=table, sends_per_cycle=sends_per_cycle)
    app, _ = fsw_main.build("rv_roll", table, link)
    for g in app.executive.groups:  # no budget overrun (a timing, not a content, question: a
        g.budget_ns = 10**12        # slow first tick on a loaded machine adds a deadline STATUSTEXT)
    per_tick = []
    try:
        for tick in range(TICKS):
            app.executive.run_tick(tick)
            if sends_per_cycle:
                link.service()
            got = []
            while True:
                try:
                    got.append(b.recv(65535))
                except BlockingIOError:
                    break
            per_tick.append(got)
        assert link.tx_errors == 0
    finally:
        link.close()
        b.close()
    return per_tick


def _content(datagrams: list[bytes]) -> list[tuple]:
    """(type, sequence number, fields) of each packet, SYS_STATUS's measured load left out."""
    parser = mavlink2.MAVLink(None)
    out = []
    for d in datagrams:
        msg = parser.parse_char(d)
        fields = msg.to_dict()
        if msg.get_type() == "SYS_STATUS":
            fields.pop("load")
        out.append((msg.get_type(), msg.get_seq(), fields))
    return out


def test_paced_link_sends_the_same_packets_one_per_cycle_at_the_promised_rates():
    now, paced = _run(0), _run(REALTIME_SENDS_PER_CYCLE)
    flat_now = [d for tick in now for d in tick]
    flat_paced = [d for tick in paced for d in tick]
    assert len(flat_paced) == len(flat_now)
    assert _content(flat_paced) == _content(flat_now)  # same messages, order, sequence numbers
    same = [p == n for p, n in zip(flat_paced, flat_now)]
    assert sum(same) >= len(same) - 1  # byte for byte but the one SYS_STATUS of this second
    assert max(len(t) for t in now) >= 8  # the immediate link bursts (the groups at tick 0)
    assert max(len(t) for t in paced) == 1  # the paced one: one packet a cycle
    parser = mavlink2.MAVLink(None)
    kinds: dict[str, int] = {}
    for tick, datagrams in enumerate(paced):
        for d in datagrams:
            msg = parser.parse_char(d)
            kinds[msg.get_type()] = kinds.get(msg.get_type(), 0) + 1
            if hasattr(msg, "time_boot_ms"):  # stamped with its group's tick (ms = tick at 1 kHz)
                assert 0 <= tick - msg.time_boot_ms < MAX_BACKLOG
    assert kinds["ATTITUDE"] == 50 and kinds["HEARTBEAT"] == 1
    assert kinds["NAMED_VALUE_FLOAT"] >= 50 * 6  # p, u, thrust, qbar, impulse, mode at 50 Hz
