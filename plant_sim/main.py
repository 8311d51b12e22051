"""Plant-simulator process: ``python -m plant_sim.main --model rv_roll --can SPEC [...]``.

Owns simulated time: runs the model for ``run.duration_s`` against whatever flight software
(this project's, or a board) answers on the bus, and writes the truth log. Exit status: 0 when
the run completed, 2 for bad arguments or settings, 3 when the flight software stops answering,
143 on SIGTERM, 1 (a traceback) when the model raises. However it ends once running (SIGTERM or
an exception included) it writes ``--stats`` (``error``: why it ended, None for a clean end); the truth
log and the CAN log are flushed every 100 ms of simulated time, so a killed run keeps its data
up to then.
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
from pathlib import Path


from interfaces.can.bus import BusSpecError, open_bus, parse_spec, realtime_bus_options
from interfaces.can.canlog import DEFAULT_NAME as DEFAULT_CAN_LOG, open_can_log
from interfaces.can.codec import dbc_path
from interfaces.can.precompiled import PrecompiledCodec
from interfaces.lifecycle import Terminated, die_with_parent, peak_rss_kib, stopping, write_atomically

from plant_sim.node import PeerLost, PlantNode
from plant_sim.settings import SettingError, resolve

BASE_PERIOD_S = 1e-3


def model_names() -> tuple[str, ...]:
    """The models this process can run: every package ``plant_sim.<name>`` with a module ``io``
    (APP, SETTINGS, RX_NAMES, build(values, period_s, csv_file, codec))."""
    import plant_sim
    return tuple(sorted(m.name for m in pkgutil.iter_modules(plant_sim.__path__)
                        if m.ispkg and importlib.util.find_spec(f"plant_sim.{m.name}.io") is not None))


def model_module(model_name: str):
    return importlib.import_module(f"plant_sim.{model_name}.io")


def build(model_name: str, values: dict, csv_file):
    """The model IO object and its codec for ``values`` (already resolved)."""
    module = model_module(model_name)
    codec = PrecompiledCodec(dbc_path(module.APP), rx_names=module.RX_NAMES)
    return module.build(values, BASE_PERIOD_S, csv_file, codec), codec


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m plant_sim.main", description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=model_names(), default="rv_roll")
    ap.add_argument("--can", default=None)
    ap.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    ap.add_argument("--config", type=Path, help="JSON object of settings (key: value)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", type=Path, required=True, help="directory for timeseries.csv and can.log")
    ap.add_argument("--stats", type=Path, default=None)
    ap.add_argument("--can-log", type=Path, default=None, help="CAN log file (format by extension; default OUT/can.log)")
    ap.add_argument("--ack-timeout", type=float, default=5.0)
    ap.add_argument("--progress", action="store_true", help="print 'tick N' lines on stdout")
    ap.add_argument("--cpu", type=int, default=None, help="realtime: pin to this CPU")
    ap.add_argument("--rt-priority", type=int, default=None, help="realtime: SCHED_FIFO priority 1-99 if permitted")
    return ap


def main(argv: list[str] | None = None) -> int:
    die_with_parent()
    args = _parser().parse_args(argv)
    module = model_module(args.model)
    overrides = json.loads(args.config.read_text()) if args.config else {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            print(f"plant: --set {item!r}: expected KEY=VALUE", file=sys.stderr)
            return 2
        overrides[key.strip()] = value
    try:
        values = resolve(module.SETTINGS, overrides)
        check = getattr(module, "check_settings", None)
        why = check(values) if check is not None else None
        if why:
            raise SettingError(why)
        bus = open_bus(parse_spec(args.can), **realtime_bus_options(parse_spec(args.can), args.mode))
    except (SettingError, BusSpecError) as exc:
        print(f"plant: {exc}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    status, error = 0, None
    t0 = time.monotonic()
    with open(args.out / "timeseries.csv", "w") as csv_file:
        model, codec = build(args.model, values, csv_file)
        can_log = open_can_log(args.can_log or args.out / DEFAULT_CAN_LOG)
        node = PlantNode(model, codec, bus, BASE_PERIOD_S, can_log, args.ack_timeout,
                         flush=logs_flusher(csv_file, can_log),
                         on_restart=lambda k: print(f"restart {k}", flush=True))  # to hil run's supervisor
        progress = (lambda k: print(f"tick {k} {model.n_ticks}", flush=True)) if args.progress else None
        try:
            if args.mode == "lockstep":
                node.run_lockstep(progress)
            else:
                node.run_realtime(progress, args.cpu, args.rt_priority)
                for notice in node.realtime_notices:
                    print(f"plant: {notice}", file=sys.stderr)
        except PeerLost as exc:
            status, error = 3, str(exc)
        except Terminated as exc:
            status, error = int(exc.code), f"terminated by {signal.Signals(int(exc.code) - 128).name}"
        except Exception as exc:  # a bug of the model or the node: named in the stats, then raised (traceback, status 1)
            error = f"{type(exc).__name__}: {exc}"
            raise
        finally:
            stopping()
            wall = time.monotonic() - t0
            overruns = getattr(bus, "tx_overruns", None)
            can_log.stop()
            bus.shutdown()
            if args.stats:
                write_atomically(args.stats, json.dumps(stats(node, model, codec, wall, error, values, overruns),
                                                        indent=1))
    if overruns:
        print(f"plant: bus tx overruns {overruns}", file=sys.stderr)
    if error:  # last: the supervisor reports a failed process by its last stderr line
        print(f"plant: {error}", file=sys.stderr)
    return status


def logs_flusher(csv_file, can_log):
    """``flush()`` for the plant node: the truth log and the CAN log to the operating system."""
    can_file = getattr(can_log, "file", None)

    def flush() -> None:
        csv_file.flush()
        if can_file is not None:
            can_file.flush()

    return flush


def stats(node, model, codec, wall, error, values, bus_tx_overruns=None) -> dict:
    """Counters of a finished run (written as ``plant_stats.json``); ``bus_tx_overruns`` None
    for a bus that does not count them."""
    rx = codec.counters()
    return {
            "ticks": node.ticks, "n_ticks": model.n_ticks, "completed": node.completed,
            "error": error, "wall_time_s": round(wall, 3), "loop_wall_s": round(node.loop_s, 4),
            "ticks_per_s": round(node.ticks / node.loop_s, 1) if node.loop_s > 0 else None, "rx_ok": rx.ok, "crc_errors": rx.crc_errors,
            "malformed": rx.malformed, "frames_lost": rx.lost, "duplicates": rx.duplicates,
            "out_of_order": rx.out_of_order,
            "stale_acks": node.stale_acks, "ack_misses": node.ack_misses,
            "ack_late": node.ack_late, "ack_skipped": node.ack_skipped,
            "ticks_before_first_ack": node.ticks_before_first_ack, "stop_repeats": node.stop_repeats,
            "stop_repeat_overruns": node.stop_repeat_overruns,
            "ack_corrupt": node.ack_corrupt, "tick_resends": node.tick_resends,
            "digest": node.digest.summary(), "bus_tx_overruns": bus_tx_overruns,
            "fsw_exec_us_max": node.fsw_exec_us_max, "fsw_health_ticks": node.fsw_health_ticks,
            "faults_injected": node.faults_injected, "fsw_rejoins": node.fsw_rejoins,
            "peak_rss_kib": peak_rss_kib(), "gc_cycle_garbage": node.gc_cycle_garbage,
            "settings": values}


if __name__ == "__main__":
    sys.exit(main())
