"""Flight-software process: ``python -m fsw.main --app rv_roll --can SPEC [...]``.

Runs one app against whatever plant (simulated or real) speaks its DBC on the bus. Exit
status: 0 after the plant's STOP, 2 for bad arguments, parameters or telemetry URL, 3 when the
plant falls silent (liveness watchdog), 4 on a protocol mismatch, 143 on SIGTERM. However it
ends once running (SIGTERM included) it writes ``--stats`` (JSON), and one stderr line when a
telemetry or bus counter shows errors.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import pkgutil
import json
import signal
import sys
import time

from interfaces.can.bus import BusSpecError, open_bus, parse_spec, realtime_bus_options
from interfaces.can.codec import dbc_path
from interfaces.can.precompiled import PrecompiledCodec
from interfaces.lifecycle import Terminated, die_with_parent, peak_rss_kib, stopping, write_atomically

from fsw import param_schedule
from fsw.param_journal import ParamJournal
from fsw.node import FswNode, PeerLost, ProtocolError


def app_names() -> tuple[str, ...]:
    """The apps this process can run: every package ``fsw.apps.<name>`` with a module ``app``
    (APP, MODES, RX_NAMES, new_param_table(), build(params, telemetry, codec))."""
    import fsw.apps
    return tuple(sorted(m.name for m in pkgutil.iter_modules(fsw.apps.__path__)
                        if m.ispkg and importlib.util.find_spec(f"fsw.apps.{m.name}.app") is not None))


def app_module(app_name: str):
    return importlib.import_module(f"fsw.apps.{app_name}.app")


def load_coefficients(app_name: str, path: str | None = None):
    """The app's coefficient tables: its generated module ``fsw.apps.<app>.coefficients``, or
    the module at ``path`` (made for one run by ``hil design``/``hil run``); None for an app
    without designed tables."""
    if path is None:
        name = f"fsw.apps.{app_name}.coefficients"
        return importlib.import_module(name) if importlib.util.find_spec(name) is not None else None
    spec = importlib.util.spec_from_file_location(f"fsw_coefficients_{app_name}", path)
    if spec is None or spec.loader is None:
        raise ValueError(f"--coefficients {path}: not a Python file")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build(app_name: str, params, telemetry, tables=None):
    """The app object and its codec, with the DBC's scales checked against the app's;
    ``tables`` default to the app's generated coefficient module."""
    module = app_module(app_name)
    codec = PrecompiledCodec(dbc_path(module.APP), rx_names=module.RX_NAMES)
    if tables is None:
        tables = load_coefficients(app_name)
    return module.build(params, telemetry, codec, tables), codec


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m fsw.main", description=__doc__.splitlines()[0])
    ap.add_argument("--app", choices=app_names(), default="rv_roll")
    ap.add_argument("--can", default=None, help="bus spec (default: CAN_* environment, else localbus:hil)")
    ap.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    ap.add_argument("--param", action="append", default=[], metavar="ID=VALUE",
                    help="parameter override, e.g. CTRL_PA=8 (repeatable)")
    ap.add_argument("--param-at", action="append", default=[], metavar="TICK:ID=VALUE",
                    help="apply this parameter change between ticks after TICK, as an in-flight "
                         "PARAM_SET would be (hil replay re-flies a run's changes so; repeatable)")
    ap.add_argument("--mavlink", default="udpout:127.0.0.1:14550",
                    help="MAVLink 2 telemetry URL, or 'none'")
    ap.add_argument("--mavlink-fd", type=int, default=None,
                    help="use this inherited, connected UDP socket for MAVLink instead of --mavlink")
    ap.add_argument("--mavlink-key", default=None, metavar="FILE",
                    help="MAVLink 2 signing key file (32 bytes, mode 0600; default "
                         "$HIL_MAVLINK_KEY_FILE): sign all sent, handle only signed packets")
    ap.add_argument("--mavlink-unsigned-reads", action="store_true",
                    help="with a key, still answer unsigned parameter reads")
    ap.add_argument("--coefficients", default=None, metavar="FILE",
                    help="coefficient tables made for this run (hil design APP --out FILE); "
                         "default: the app's generated fsw/apps/APP/coefficients.py")
    ap.add_argument("--tlog", default=None, help="write every MAVLink packet to this .tlog")
    ap.add_argument("--stats", default=None, help="write counters and timing to this JSON file")
    ap.add_argument("--param-journal", default=None, metavar="FILE",
                    help="append this process's start parameters and every in-flight change to FILE as "
                         "they happen, one JSON line each (hil replay reads it; fsw/param_journal.py)")
    ap.add_argument("--max-ticks", type=int, default=10**9, help="realtime: stop after this many cycles")
    ap.add_argument("--tick-timeout", type=float, default=5.0, help="liveness watchdog, s")
    ap.add_argument("--cpu", type=int, default=None, help="realtime: pin to this CPU")
    ap.add_argument("--rt-priority", type=int, default=None, help="realtime: SCHED_FIFO priority 1-99 if permitted")
    return ap


def _telemetry(args, module, params, app_tick):
    if args.mavlink == "none" and args.mavlink_fd is None:
        return None
    from interfaces.mavlink.signing import UNSIGNED_READS_WITHOUT_KEY, load_key_option
    from interfaces.mavlink.telemetry import REALTIME_SENDS_PER_CYCLE, TelemetryLink
    start_us = int(time.time() * 1e6)
    clock = (lambda: start_us + app_tick() * 1000) if args.mode == "lockstep" else None
    kwargs = dict(tlog_path=args.tlog, modes=module.MODES, params=params, tlog_clock_us=clock,
                  sends_per_cycle=REALTIME_SENDS_PER_CYCLE if args.mode == "realtime" else 0)
    key = load_key_option(getattr(args, "mavlink_key", None), "--mavlink-key")  # a ValueError
    unsigned_reads = bool(getattr(args, "mavlink_unsigned_reads", False))
    if unsigned_reads and key is None:
        raise ValueError(UNSIGNED_READS_WITHOUT_KEY)  # one line, exit 2
    if key is not None:
        kwargs.update(signing_key=key, unsigned_reads=unsigned_reads)
    if args.mavlink_fd is not None:
        return TelemetryLink.from_socket_fd(args.mavlink_fd, **kwargs)
    return TelemetryLink(args.mavlink, **kwargs)


def main(argv: list[str] | None = None) -> int:
    die_with_parent()
    argv = sys.argv[1:] if argv is None else list(argv)
    bad = next((a for a in argv if a.startswith("--") and a.partition("=")[2] == "--"), None)
    if bad is not None:  # argparse (3.11) turns --OPT=-- into an empty list
        print(f"fsw: {bad}: '--' is not accepted as a value", file=sys.stderr)
        return 2
    args = _parser().parse_args(argv)
    module = app_module(args.app)
    params = module.new_param_table()
    changes = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep:
            print(f"fsw: --param {item!r}: expected ID=VALUE", file=sys.stderr)
            return 2
        changes[name.strip()] = value
    reason = params.update(changes) if changes else None
    try:
        schedule = param_schedule.parse(args.param_at)
    except ValueError as exc:
        print(f"fsw: {exc}", file=sys.stderr)
        return 2
    if reason:
        print("fsw: parameter refused: " + reason.replace("\r", "\\r").replace("\n", "\\n"), file=sys.stderr)
        return 2
    try:
        tables = load_coefficients(args.app, args.coefficients)
    except (OSError, SyntaxError, ValueError, ImportError) as exc:
        print(f"fsw: coefficient tables: {exc}", file=sys.stderr)
        return 2
    reason = params.design_mismatch(tables.DESIGN) if tables is not None else None
    if reason:
        print("fsw: parameter refused: " + reason.replace("\r", "\\r").replace("\n", "\\n"), file=sys.stderr)
        return 2
    try:
        bus = open_bus(parse_spec(args.can), **realtime_bus_options(parse_spec(args.can), args.mode))
    except BusSpecError as exc:
        print(f"fsw: {exc}", file=sys.stderr)
        return 2
    holder = {}
    try:
        tlm = _telemetry(args, module, params, lambda: max(0, holder["app"].tick))
    except (ValueError, OSError) as exc:
        bus.shutdown()
        print(f"fsw: telemetry {args.mavlink}: {exc}", file=sys.stderr)
        return 2
    app, codec = build(args.app, params, tlm, tables)
    holder["app"] = app
    if args.param_journal:
        try:
            app.param_journal = ParamJournal(args.param_journal)
            app.param_journal.start(app.params_start)
            if app.param_journal.errors:
                raise OSError(0, app.param_journal.last_error)
        except OSError as exc:
            bus.shutdown()
            if tlm is not None:
                tlm.close()
            print(f"fsw: --param-journal {args.param_journal}: {exc.strerror or exc}", file=sys.stderr)
            return 2
    if schedule:
        param_schedule.install(app, schedule)
    node = FswNode(app, codec, bus, tick_timeout_s=args.tick_timeout,
                   flush=tlm.flush if tlm is not None else None, service=tlm.service if tlm is not None else None)
    status, error = 0, None
    t0 = time.monotonic()
    try:
        if args.mode == "lockstep":
            node.run_lockstep()
        else:
            node.run_realtime(args.max_ticks, args.cpu, args.rt_priority)
            for notice in node.realtime_notices:
                print(f"fsw: {notice}", file=sys.stderr)
    except PeerLost as exc:
        status, error = 3, str(exc)
    except ProtocolError as exc:
        status, error = 4, str(exc)
    except Terminated as exc:
        status, error = int(exc.code), f"terminated by {signal.Signals(int(exc.code) - 128).name}"
    except Exception as exc:  # a bug of the law or the node: named in the stats, then raised (traceback, status 1)
        error = f"{type(exc).__name__}: {exc}"
        raise
    finally:
        stopping()
        wall = time.monotonic() - t0
        overruns = getattr(bus, "tx_overruns", None)
        bus.shutdown()
        if app.param_journal is not None:
            app.param_journal.close()
        if tlm is not None:
            app.log.flush()   # the STATUSTEXT of the last events (fsw.events: sent by telemetry)
            tlm.close()
        result = stats(node, app, codec, wall, error, tlm, overruns)
        if args.stats:
            write_atomically(args.stats, json.dumps(result, indent=1))
    line = error_counters_line(result)
    if line:
        print(f"fsw: {line}", file=sys.stderr)
    if error:  # last: the supervisor reports a failed process by its last stderr line
        print(f"fsw: {error}", file=sys.stderr)
    return status


def error_counters_line(result: dict) -> str | None:
    """One line naming every non-zero error counter of the telemetry link and the bus, or None."""
    tlm = result.get("telemetry") or {}
    parts = [f"{key.replace('_', ' ')} {tlm[key]}" for key in ("tx_errors", "rx_bad", "rx_errors", "rx_refused",
                                                               "handler_errors", "tlog_errors")
             if tlm.get(key)]
    if tlm.get("last_handler_error"):
        parts.append(f"last handler error: {tlm['last_handler_error']}")
    if result.get("param_journal_errors"):
        parts.append(f"parameter journal writes failed {result['param_journal_errors']}")
    if result.get("bus_tx_overruns"):
        parts.append(f"bus tx overruns {result['bus_tx_overruns']}")
    return ("telemetry/bus errors: " + ", ".join(parts)) if parts else None


def stats(node, app, codec, wall, error, tlm=None, bus_tx_overruns=None) -> dict:
    """Counters and timing of a finished run (written as ``fsw_stats.json``). ``telemetry`` is
    None without a MAVLink link; ``bus_tx_overruns`` None for a bus that does not count them."""
    rx = codec.counters()
    lat = sorted(node.realtime_lateness_us)
    return {
        "ticks": node.ticks, "last_tick": node.last_tick, "tick_gaps": node.tick_gaps, "error": error, "wall_time_s": round(wall, 3),
        "rx_ok": rx.ok, "crc_errors": rx.crc_errors, "malformed": rx.malformed,
        "frames_lost": rx.lost, "duplicates": rx.duplicates, "out_of_order": rx.out_of_order,
        "tick_corrupt": node.tick_corrupt, "tick_repeats": node.tick_repeats,
        "digest": node.digest.summary(),
        "telemetry": tlm.counters() if tlm is not None else None,
        "bus_tx_overruns": bus_tx_overruns,
        "deadline_misses": app.executive.deadline_misses, "rate_groups": app.executive.stats(),
        "realtime_overruns": app.executive.cycle_overruns,
        "realtime_notices": node.realtime_notices,
        "jitter_us": ({"p50": lat[len(lat) // 2], "p99": lat[min(len(lat) - 1, len(lat) * 99 // 100)],
                       "p99.9": lat[min(len(lat) - 1, len(lat) * 999 // 1000)],
                       "max": lat[-1], "cycles": len(lat)} if lat else None),
        "peak_rss_kib": peak_rss_kib(), "gc_cycle_garbage": node.gc_cycle_garbage,
        # the flight image must not carry a design toolbox (tests/test_flight_image.py)
        "design_toolbox_loaded": sorted(m for m in ("numpy", "scipy", "matplotlib", "control") if m in sys.modules),
        "app": app.stats(),
        # what hil replay flies: the values from the first tick, each in-flight change at its tick
        "params_start": app.params_start,
        "param_changes": [{"tick": tick, "values": values} for tick, values in app.param_changes],
        "param_journal_errors": app.param_journal.errors if app.param_journal is not None else None,
    }


if __name__ == "__main__":
    sys.exit(main())
