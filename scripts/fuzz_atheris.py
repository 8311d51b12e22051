#!/usr/bin/env python
"""Coverage-guided fuzzing (atheris / libFuzzer) of the decoders and parsers of issue 14.

    scripts/setup.sh                       # installs the extra "fuzz" (atheris): pip install -e '.[fuzz]'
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

* ``plant_node``, ``scenario``, ``parse_sets``, ``fsw_param``, ``hil``, ``mavlink_signed``: the
  plant node's bench protocol, the scenario loader with ``--set``, ``parse_sets``,
  ``fsw.main --param``, ``hil`` argument lists and the keyed MAVLink receive path, each with
  its hypothesis test's oracle (see each target's docstring).

Instrumented for coverage: the decoder modules (interfaces.can.codec, interfaces.can.localbus,
interfaces.mavlink.*, fsw.params, fsw.node, fsw.main, plant_sim.node, tools.scenario, tools.cli,
tools.run_cmd). libFuzzer prints ``cov:`` (edges) and ``exec/s``; a failing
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

with atheris.instrument_imports(include=["interfaces", "fsw.params", "fsw.node", "fsw.main", "plant_sim.node",
                                         "tools.scenario", "tools.cli", "tools.run_cmd"]):
    from interfaces.can import localbus  # noqa: E402
    from interfaces.can.codec import DBC_DIR, E2ECodec  # noqa: E402
    from interfaces.mavlink import param_server, signing, telemetry  # noqa: E402,F401
    from fsw import params as _params  # noqa: E402,F401
    from fsw import node as _node  # noqa: E402,F401
    from fsw import main as _fsw_main  # noqa: E402,F401
    from plant_sim import node as _plant_node  # noqa: E402,F401
    from tools import cli as _hil_cli, run_cmd as _run_cmd, scenario as _scenario  # noqa: E402,F401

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


# -- plant node (bench protocol) ---------------------------------------------------------------

PLANT_MODELS: dict = {}


def plant_node_target(data: bytes) -> None:
    """The input as a sequence of up to 25 bench-protocol events to a fresh plant node (its
    model built once per app): byte 0 picks the app, each further 8 bytes seed one event of
    ``event_maker(app, "PLANT", "FSW", "FSW_ACK")``. Property: the hypothesis test's oracle
    (``check_plant``: an ACK taken only if newer and for a tick already sent, others counted
    stale, READY latched, nothing sent, no exception)."""
    from tests.fuzz import test_fuzz_bench_protocol as bp

    fdp = atheris.FuzzedDataProvider(data)
    app = bp.APPS[fdp.ConsumeIntInRange(0, len(bp.APPS) - 1)]
    model = PLANT_MODELS.get(app)
    if model is None:
        with bp.parsed_dbcs():
            model = PLANT_MODELS[app] = bp.plant_main.build(app, bp.scenario.load(bp.SCENARIO[app]).plant, None)[0]
        model.sensor_frames(0)
    make = bp.event_maker(app, "PLANT", "FSW", "FSW_ACK")
    events = []
    while len(events) < MAX_EVENTS and fdp.remaining_bytes() >= 8:
        events.append(make(fdp.ConsumeIntInRange(0, 2**64 - 1)))
    bp.check_plant(model, app, events)


# -- scenario loader, parse_sets, fsw.main --param, hil ------------------------------------------

def _cli():
    from tests.fuzz import test_fuzz_cli
    return test_fuzz_cli


SCENARIO_FILES: dict = {}


def scenario_target(data: bytes) -> None:
    """A scenario file of an app made from an 8-byte seed (``test_fuzz_cli.scenario_text``: real
    sections and keys with values of every TOML type at and beyond their limits, garbage) and up
    to 3 ``--set`` items (a real key or any text, = any text), loaded as ``scenario.load``
    does. Properties: a one-line UsageError, or a scenario whose every value is in range
    (``test_fuzz_cli.check_accepted``)."""
    import tempfile
    from tools import scenario
    from tools.errors import UsageError
    cli = _cli()
    fdp = atheris.FuzzedDataProvider(data)
    app = cli.APPS[fdp.ConsumeIntInRange(0, len(cli.APPS) - 1)]
    path = SCENARIO_FILES.get(app)
    if path is None:
        base = "/dev/shm" if os.access("/dev/shm", os.W_OK) else None
        path = SCENARIO_FILES[app] = os.path.join(tempfile.mkdtemp(prefix="hil-atheris-", dir=base), f"{app}.toml")
    text = cli.scenario_text(app, fdp.ConsumeIntInRange(0, 2**64 - 1))
    keys = cli.app_keys(app)
    sets = []
    for _ in range(fdp.ConsumeIntInRange(0, 3)):
        if fdp.ConsumeBool():
            sets.append(keys[fdp.ConsumeIntInRange(0, len(keys) - 1)] + "=" + fdp.ConsumeUnicodeNoSurrogates(10))
        else:
            sets.append(fdp.ConsumeUnicodeNoSurrogates(20))
    with open(path, "w") as f:
        f.write(text)
    scenario._paths = lambda: {"fuzzed": __import__("pathlib").Path(path)}
    try:
        sc = scenario.load("fuzzed", scenario.parse_sets(sets))
    except UsageError as exc:
        assert cli.one_line(str(exc)), str(exc)
        return
    cli.check_accepted(app, sc)


def parse_sets_target(data: bytes) -> None:
    """Up to 4 ``--set`` items of any text (half of them KEY = VALUE shaped) to
    ``scenario.parse_sets``. Property: ``test_fuzz_cli.check_parse_sets`` (split at the first
    '=', or a one-line UsageError exactly when an item has no '=', or an empty key or value)."""
    fdp = atheris.FuzzedDataProvider(data)
    items = []
    for _ in range(fdp.ConsumeIntInRange(0, 4)):
        if fdp.ConsumeBool():
            items.append(f"{fdp.ConsumeUnicodeNoSurrogates(8)}={fdp.ConsumeUnicodeNoSurrogates(8)}")
        else:
            items.append(fdp.ConsumeUnicodeNoSurrogates(20))
    _cli().check_parse_sets(items)


PARAM_VALUE_WORDS = ("nan", "inf", "-inf", "", "1e999", "0x10", " 5 ", "1_0", "-0", "1e-320")


def fsw_param_target(data: bytes) -> None:
    """Up to 3 ``python -m fsw.main --param`` items of an app (a parameter's name, lower-case,
    padded or misspelt, or any text; a value in its range, at its ends, a near integer, a word
    of :data:`PARAM_VALUE_WORDS` or any text). Property: exit 2 with one line (the bus given is
    refused after the parameters), and the parameters pass exactly when
    ``test_fuzz_cli.fsw_params_valid`` says (ParamDef range, integer, cross-check, design values)."""
    import contextlib
    import io
    from fsw import main as fsw_main
    cli = _cli()
    fsw_main.die_with_parent = lambda: None
    fsw_main._parser = cli._FSW_PARSER
    fsw_main.load_coefficients = cli._FSW_TABLES
    fdp = atheris.FuzzedDataProvider(data)
    app = cli.APPS[fdp.ConsumeIntInRange(0, len(cli.APPS) - 1)]
    defs = fsw_main.app_module(app).PARAMS
    items = []
    for _ in range(fdp.ConsumeIntInRange(0, 3)):
        if fdp.ConsumeIntInRange(0, 4) == 0:
            items.append(fdp.ConsumeUnicodeNoSurrogates(12))
            continue
        d = defs[fdp.ConsumeIntInRange(0, len(defs) - 1)]
        name = (d.name, d.name, d.name.lower(), f" {d.name} ", d.name + "X")[fdp.ConsumeIntInRange(0, 4)]
        pick = fdp.ConsumeIntInRange(0, 5)
        if pick == 0:
            value = repr(d.lo + (d.hi - d.lo) * fdp.ConsumeProbability())
        elif pick == 1:
            value = repr((d.lo, d.hi, d.default)[fdp.ConsumeIntInRange(0, 2)])
        elif pick == 2:
            value = str(fdp.ConsumeIntInRange(math.floor(d.lo) - 2, math.ceil(d.hi) + 2))
        elif pick == 3:
            value = PARAM_VALUE_WORDS[fdp.ConsumeIntInRange(0, len(PARAM_VALUE_WORDS) - 1)]
        elif pick == 4:
            value = repr(fdp.ConsumeRegularFloat())
        else:
            value = fdp.ConsumeUnicodeNoSurrogates(6)
        items.append(f"{name}={value}")
    err = io.StringIO()
    argv = ["--app", app, "--can", "nosuchbus:x", "--mavlink", "none"] + [f"--param={i}" for i in items]
    with contextlib.redirect_stderr(err):
        status = fsw_main.main(argv)
    text = err.getvalue()
    assert status == 2 and cli.one_line(text), text
    assert ("unknown CAN interface" in text) == cli.fsw_params_valid(app, items), (items, text)


HIL_WORDS = ("run", "design", "monitor", "analyze", "replay", "export", "scenarios", "filter", "roll",
             "spin", "rollout", "--set", "--param", "--can", "--mode", "--duration", "--out", "--timeout",
             "--set-param", "--url", "--json", "--check", "realtime", "=", "-", "--", "--duration=nan",
             "--can=localbus:a/b", "--mode=fast", "--duration=-1", "--set=control.pa=nan")
HIL_OUT = None


def _hil_setup() -> None:
    global HIL_OUT
    import tempfile
    from tools import design_cmd, monitor_cmd, run_cmd
    from tools.spin import analysis as spin_analysis
    cli = _cli()
    HIL_OUT = tempfile.mkdtemp(prefix="hil-atheris-")
    run_cmd.parse_spec = cli._after(run_cmd.parse_spec)
    design_cmd._design_values = cli._after(design_cmd._design_values)
    monitor_cmd.open_connection = cli._stop
    spin_analysis.analyze = cli._after(spin_analysis.analyze)


def hil_target(data: bytes) -> None:
    """A ``hil`` argument list: a command (run with a scenario name or any word, design, monitor
    --set-param, analyze roll / spin, replay / export of a path, or up to 5 words of
    :data:`HIL_WORDS` and any text) with up to 3 ``--set`` items (real keys, any values).
    Everything that would start work (a run, a design, a connection, an analysis) is stopped
    where it begins (``test_fuzz_cli.Accepted``). Property: never a traceback; exit 2 with one
    line ``hil: error: ...``, or 0 / 1; argparse's own exits only with status 0."""
    import contextlib
    import io
    from tools import cli as hil_cli, scenario
    cli = _cli()
    if HIL_OUT is None:
        _hil_setup()
    fdp = atheris.FuzzedDataProvider(data)

    def word() -> str:
        return fdp.ConsumeUnicodeNoSurrogates(12).replace("\0", "")

    keys = sorted({k for a in cli.APPS for k in cli.app_keys(a)})
    sets = [f"--set={keys[fdp.ConsumeIntInRange(0, len(keys) - 1)]}={word()}" if fdp.ConsumeBool()
            else f"--set={word()}" for _ in range(fdp.ConsumeIntInRange(0, 3))]
    names = sorted(scenario.available())
    pick = fdp.ConsumeIntInRange(0, 6)
    if pick == 0:
        argv = ["run", names[fdp.ConsumeIntInRange(0, len(names) - 1)] if fdp.ConsumeBool() else word(),
                *sets, f"--out={HIL_OUT}/run"]
    elif pick == 1:
        argv = ["design", cli.APPS[fdp.ConsumeIntInRange(0, len(cli.APPS) - 1)] if fdp.ConsumeBool() else word(),
                *sets, f"--out={HIL_OUT}/coeffs.py"]
    elif pick == 2:
        argv = ["monitor", "--set-param=" + word(), "--url=" + ("udpin:127.0.0.1:0" if fdp.ConsumeBool() else word())]
    elif pick == 3:
        argv = ["analyze", "roll" if fdp.ConsumeBool() else "spin", *sets]
    elif pick == 4:
        argv = ["replay" if fdp.ConsumeBool() else "export", f"{HIL_OUT}/{word()}"]
    else:
        argv = [HIL_WORDS[fdp.ConsumeIntInRange(0, len(HIL_WORDS) - 1)] if fdp.ConsumeBool() else word()
                for _ in range(fdp.ConsumeIntInRange(0, 5))]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = hil_cli.main(argv)
        except cli.Accepted:
            return
        except SystemExit as exc:
            assert exc.code == 0, (argv, err.getvalue())
            return
    text = err.getvalue()
    if status == 2:
        assert cli.one_line(text) and text.startswith("hil: error: "), (argv, text)
    else:
        assert status in (0, 1), (argv, status, text)


# -- MAVLink receive path with a signing key -------------------------------------------------

SIGNED = {}
SIGNED_KINDS = ("signed", "signed", "signed", "replay", "wrong_key", "unsigned", "stale", "future",
                "flip", "before_start")


def _f32(x: float) -> float:
    """``x`` as a MAVLink float field can carry it (beyond float32's range: an infinity)."""
    try:
        return struct.unpack("<f", struct.pack("<f", x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


def _signed_vehicle():
    from tests.fuzz import test_fuzz_mavlink_signed as ms
    v, ground_sock = ms.signed_vehicle()
    return ms, v, ground_sock, ms.Ground()


def mavlink_signed_target(data: bytes) -> None:
    """Up to 3 packets to a keyed link (rv_roll's table in flight, fixed wall clock) in one
    datagram, each: PARAM_SET (a real id, any float), PARAM_REQUEST_READ or COMMAND_LONG, made
    as the hypothesis target's ``Ground`` makes them: right key (fresh), replayed, wrong key,
    unsigned, 61 s old, 3600 s ahead, a bit flipped, or 30 s old on a new stream (inside the
    spec's minute but before the link started: the start rule); the datagram cut or padded.
    One link and one ground for the whole run (streams move on across inputs), afresh every
    5,000 inputs. Properties: that target's oracle (``Ground.accepts``: authentic, fresh by
    the spec's rules and the start rule): every other decodable packet counted once in
    ``rx_refused``; the table = the values of the authentic, fresh, acceptable PARAM_SETs."""
    from pymavlink.dialects.v20 import common as mav2
    if not SIGNED or SIGNED["n"] >= 5000:
        if SIGNED:
            SIGNED["v"].close()
        ms, v, ground_sock, ground = _signed_vehicle()
        SIGNED.update(ms=ms, v=v, sock=ground_sock, ground=ground, n=0, values=v.table.values(),
                      names=sorted(d.name for d in v.module.PARAMS))
    SIGNED["n"] += 1
    ms, v, ground = SIGNED["ms"], SIGNED["v"], SIGNED["ground"]
    names = SIGNED["names"]
    fdp = atheris.FuzzedDataProvider(data)
    packets = []
    for _ in range(fdp.ConsumeIntInRange(1, 3)):
        kind = SIGNED_KINDS[fdp.ConsumeIntInRange(0, len(SIGNED_KINDS) - 1)]
        tsys, tcomp = (0, 1, 2)[fdp.ConsumeIntInRange(0, 2)], (0, 1, 2)[fdp.ConsumeIntInRange(0, 2)]
        what = fdp.ConsumeIntInRange(0, 3)
        name = names[fdp.ConsumeIntInRange(0, len(names) - 1)].encode()
        if what <= 1:
            msg = mav2.MAVLink_param_set_message(tsys, tcomp, name, _f32(fdp.ConsumeFloat()), 9)
        elif what == 2:
            msg = mav2.MAVLink_param_request_read_message(tsys, tcomp, name, fdp.ConsumeIntInRange(-1, 40))
        else:
            msg = mav2.MAVLink_command_long_message(tsys, tcomp, fdp.ConsumeIntInRange(0, 65535), 0,
                                                    *(_f32(fdp.ConsumeFloat()) for _ in range(7)))
        packets.append(ground.make(msg, kind, fdp.ConsumeIntInRange(0, 2), fdp.ConsumeIntInRange(0, 10**6)))
    datagram = b"".join(packets)
    shape = fdp.ConsumeIntInRange(0, 3)
    if shape == 1:
        datagram = datagram[:fdp.ConsumeIntInRange(0, len(datagram))]
    elif shape == 2:
        datagram += fdp.ConsumeBytes(16)
    refused = v.link.rx_refused
    v.answers()
    SIGNED["sock"].send(datagram)
    v.link.poll()
    expected = SIGNED["values"]
    n_refused = 0
    for msg in ms.contents(datagram):
        if not ground.accepts(msg.get_msgbuf()):
            n_refused += 1
        elif msg.get_type() == "PARAM_SET" and ms.for_me(msg) and \
                v.accepts(msg.param_id, msg.param_value, expected):
            expected[msg.param_id] = msg.param_value
    assert v.link.rx_refused - refused == n_refused, (datagram.hex(), n_refused)
    assert v.table.values() == expected
    del ground.made[:-KEEP_MADE]


TARGETS = {"codec": codec_target, "localbus": localbus_target, "mavlink": mavlink_target,
           "fsw_node": fsw_node_target, "plant_node": plant_node_target, "scenario": scenario_target,
           "parse_sets": parse_sets_target, "fsw_param": fsw_param_target, "hil": hil_target,
           "mavlink_signed": mavlink_signed_target}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} {{{','.join(TARGETS)}}} [libFuzzer options]")
    target = TARGETS[sys.argv.pop(1)]
    atheris.Setup(sys.argv, target)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
