#!/usr/bin/env python
"""Coverage-guided fuzzing (atheris / libFuzzer) of the byte-level decoders.

    .venv/bin/pip install atheris          # not a project dependency
    .venv/bin/python scripts/fuzz_atheris.py TARGET [libFuzzer options, e.g. -runs=100000]

Targets (each input is raw bytes, checked against the same properties as tests/fuzz/):

* ``codec``: one E2E codec per app (state kept across inputs, like a receiver on a long run);
  the input picks the app, an id (catalog or any, standard or extended), the flags, the data and
  whether byte 0 is made a valid CRC (cantools' own profile-2 CRC), so the range checks are
  reached. Properties: no exception; exactly one counter moves (or the frame is ignored); an
  accepted frame's signals are inside their DBC ranges.
* ``localbus``: ``parse_datagram`` on the raw input: no exception; accepted exactly when the
  header layout allows it (same oracle as tests/fuzz/test_fuzz_localbus.py).
* ``fsw_node``: bench-protocol frame sequences to one long-running fsw node per app (see
  :func:`fsw_node_target`; the oracle of tests/fuzz/test_fuzz_bench_protocol.py).
* ``mavlink``: the fsw's TelemetryLink serving an app's parameter table in flight, fed the input
  as one datagram over a socketpair: no exception; every parameter inside its ParamDef range;
  a datagram of well-formed packets only is never counted bad.

Instrumented for coverage: the decoder modules (interfaces.can.codec, interfaces.can.localbus,
interfaces.mavlink.*, fsw.params, fsw.node). libFuzzer prints ``cov:`` (edges) and ``exec/s``; a failing
property is a crash (the input is written as crash-*).
"""

from __future__ import annotations

import math
import os
import socket
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

try:
    import atheris
except ImportError:
    sys.exit("atheris is not installed: .venv/bin/pip install atheris")

import can  # noqa: E402
from cantools.autosar.end_to_end import compute_profile2_crc  # noqa: E402

with atheris.instrument_imports(include=["interfaces", "fsw.params", "fsw.node"]):
    from interfaces.can import localbus  # noqa: E402
    from interfaces.can.codec import DBC_DIR, E2ECodec  # noqa: E402
    from interfaces.mavlink import param_server, telemetry  # noqa: E402,F401
    from fsw import params as _params  # noqa: E402,F401
    from fsw import node as _node  # noqa: E402,F401

from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402

APPS = sorted(p.stem for p in DBC_DIR.glob("*.dbc"))


# -- codec --------------------------------------------------------------------------------------

CODECS = {app: E2ECodec(DBC_DIR / f"{app}.dbc") for app in APPS}


def _in_range(message, raw: dict) -> bool:
    return all(s.minimum is None or s.maximum is None or s.minimum <= raw[s.name] * s.scale + s.offset <= s.maximum
               for s in message.signals)


def codec_target(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    codec = CODECS[APPS[fdp.ConsumeIntInRange(0, len(APPS) - 1)]]
    messages = codec.db.messages
    pick = fdp.ConsumeIntInRange(0, len(messages) + 1)
    if pick < len(messages):
        message = messages[pick]
        arb_id, ext = message.frame_id, False
    else:
        message, arb_id, ext = None, fdp.ConsumeIntInRange(0, 0x1FFFFFFF), fdp.ConsumeBool()
    flags = fdp.ConsumeIntInRange(0, 7)
    payload = bytearray(fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 72)))
    if message is not None and fdp.ConsumeBool() and len(payload) == message.length:
        payload[0] = compute_profile2_crc(bytes(payload), int(message.dbc.attributes["E2EDataID"].value))
    msg = can.Message(arbitration_id=arb_id, is_extended_id=ext, is_remote_frame=bool(flags & 1),
                      is_error_frame=bool(flags & 2), is_fd=bool(flags & 4), data=payload)
    c0 = codec.counters()
    before = (c0.ok, c0.crc_errors, c0.malformed, c0.duplicates, c0.out_of_order)
    out = codec.decode(msg)
    c1 = codec.counters()
    moved = sum(b - a for a, b in zip(before, (c1.ok, c1.crc_errors, c1.malformed, c1.duplicates, c1.out_of_order)))
    assert moved == 1, (msg, codec.last_error)
    if out is not None:
        name, signals = out
        assert _in_range(codec.db.get_message_by_name(name), signals), signals


# -- localbus -----------------------------------------------------------------------------------

HEADER = struct.Struct("<dIBB")
FD_LENGTHS = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64}


def _well_formed(d: bytes) -> bool:
    if not HEADER.size <= len(d) <= HEADER.size + 64:
        return False
    stamp, arb_id, flags, dlc = HEADER.unpack_from(d)
    body = d[HEADER.size:]
    if flags & ~15 or not math.isfinite(stamp) or arb_id >= (1 << 29 if flags & 1 else 1 << 11):
        return False
    if flags & 2:
        return not flags & 8 and not body and dlc <= 8
    return dlc == len(body) and len(body) in (FD_LENGTHS if flags & 8 else range(9))


def localbus_target(data: bytes) -> None:
    msg = localbus.parse_datagram(data, "fuzz")
    assert (msg is not None) == _well_formed(data), data


# -- mavlink ------------------------------------------------------------------------------------

class _Vehicle:
    def __init__(self, app: str) -> None:
        import importlib
        self.module = importlib.import_module(f"fsw.apps.{app}.app")
        self.table = self.module.new_param_table()
        self.table.start_flight()
        a, self.ground = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.ground.setblocking(False)
        self.link = telemetry.TelemetryLink.from_socket_fd(a.detach(), modes=self.module.MODES, params=self.table)


VEHICLES = {}


def mavlink_target(data: bytes) -> None:
    if not data:
        return
    app = APPS[data[0] % len(APPS)]
    v = VEHICLES.get(app) or VEHICLES.setdefault(app, _Vehicle(app))
    datagram = data[1:]
    bad = v.link.rx_bad
    try:
        v.ground.send(datagram)
    except OSError:
        return  # larger than a datagram may be
    v.link.poll()
    while True:  # throw the answers away
        try:
            v.ground.recv(65535)
        except BlockingIOError:
            break
    for d in v.module.PARAMS:
        assert d.lo <= v.table.get(d.name) <= d.hi, d.name
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = True
    try:
        found = [m for m in parser.parse_buffer(datagram) or () if m.get_type() != "BAD_DATA"]
    except Exception:
        found = []
    if found and sum(len(m.get_msgbuf()) for m in found) == len(datagram):
        assert v.link.rx_bad == bad, [m.get_type() for m in found]


# -- fsw node (bench protocol) -----------------------------------------------------------------

FSW_RUNS: dict = {}
MAX_EVENTS = 25    # [C] chosen: as tests/fuzz/test_fuzz_bench_protocol.wire
KEEP_MADE = 64     # [C] chosen: frames kept for "repeat" events, so a long run stays small


def fsw_node_target(data: bytes) -> None:
    """The input as a sequence of bench-protocol events to one long-running fsw node per app
    (its first input finds the app in INIT): byte 0 picks the app, each further 8 bytes are
    the seed of one event of ``tests/fuzz/test_fuzz_bench_protocol.event_maker`` (TICK /
    FSW_ACK / STOP / sensor frames, repeated, damaged, of the other side). Properties: that
    test's oracle (:class:`FswRun`): only the accepted TICKs run the app, their frames then
    ACK(k), gaps counted, STOP latched; the only exception the documented ProtocolError, after
    which the node is made afresh (the process would have exited 4)."""
    from tests.fuzz import test_fuzz_bench_protocol as bp

    fdp = atheris.FuzzedDataProvider(data)
    app = bp.APPS[fdp.ConsumeIntInRange(0, len(bp.APPS) - 1)]
    run = FSW_RUNS.get(app)
    if run is None:
        run = FSW_RUNS[app] = bp.FswRun(app, bp.scenario.load(bp.SCENARIO[app]).fsw_params)
    make = bp.event_maker(app, "FSW", "PLANT", "TICK")
    for _ in range(MAX_EVENTS):
        if fdp.remaining_bytes() < 8:
            break
        if not run.feed(make(fdp.ConsumeIntInRange(0, 2**64 - 1))):
            run.close()
            del FSW_RUNS[app]
            return
    del run.line.made[:-KEEP_MADE]
    run.drain_telemetry()


TARGETS = {"codec": codec_target, "localbus": localbus_target, "mavlink": mavlink_target,
           "fsw_node": fsw_node_target}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} {{{','.join(TARGETS)}}} [libFuzzer options]")
    target = TARGETS[sys.argv.pop(1)]
    atheris.Setup(sys.argv, target)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
