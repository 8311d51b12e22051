"""``hil replay RUN_DIR``: the regression check of a flight build against a recorded run.

A lockstep run's CAN log holds every frame both sides sent, in order. This feeds the plant's
recorded frames (sensors and TICK, the exact bytes) to a fresh fsw process, open loop, tick by
tick, and compares every frame it answers with the recording: identical for the same build
(the bench is bit-exact), and for a changed law the first differing tick, frame and signals.
Compared: every byte of every actuator frame; of FSW_ACK its TICK and HEALTH bits 0-2 (its
EXEC_US and HEALTH bit 3, the deadline overrun, are wall-clock facts, not outputs of the law).
The fsw gets the run's parameters (``fsw_stats.json``) and, where the run had them, its
coefficient tables; ``--param ID=VALUE`` overrides one (to see what a change does).

A recording without its STOP tick (a run ended by SIGTERM or Ctrl-C) is replayed as far as it
goes, and the result says where it ends. Exit status: 0 identical, 1 different (or the fsw
failed), 2 usage error.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from interfaces.lifecycle import parent_env
from tools.errors import UsageError

ACK_IGNORED_HEALTH = 0x8   #: deadline overrun: wall clock, not law output
READY_TICK = 0xFFFFFFFF


@dataclass
class TickRecord:
    """The plant's frames of one tick (ending with its TICK) and the fsw's answer (ending with ACK)."""

    tick: int
    plant: list = field(default_factory=list)
    fsw: list = field(default_factory=list)


def register(sub) -> None:
    p = sub.add_parser("replay", help="replay a recorded run's sensor frames to a fresh fsw and compare",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path, help="directory of a finished lockstep `hil run` (its CAN log: can.log, or where --can-log put it)")
    p.add_argument("--param", action="append", default=[], metavar="ID=VALUE",
                   help="fly this fsw parameter instead of the recorded one (repeatable)")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S", help="fsw liveness watchdog (default 5 s)")
    p.set_defaults(func=run)


def _load(run_dir: Path):
    """(app, params, coefficients path or None, ticks, codec) of a recorded run."""
    import can

    from interfaces.can.canlog import run_can_log
    from interfaces.can.codec import E2ECodec, dbc_path
    from tools import scenario

    if not run_dir.is_dir():
        raise UsageError(f"{run_dir}: no such directory")
    for name in ("summary.json", "fsw_stats.json"):
        if not (run_dir / name).is_file():
            raise UsageError(f"{run_dir}: no {name}: not the directory of a finished hil run")
    summary = json.loads((run_dir / "summary.json").read_text())
    try:
        log = run_can_log(run_dir, summary)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if summary.get("mode") != "lockstep":
        raise UsageError(f"{run_dir}: a {summary.get('mode')} run cannot be replayed (lockstep only)")
    app = scenario.load(summary["scenario"]).app
    params = json.loads((run_dir / "fsw_stats.json").read_text()).get("app", {}).get("params")
    if not params:
        raise UsageError(f"{run_dir}/fsw_stats.json has no parameters of the run")
    coeffs = run_dir / "coefficients.py"
    codec = E2ECodec(dbc_path(app))
    senders = {m.frame_id: m.senders[0] for m in codec.db.messages}
    tick_id, ack_id = codec.frame_id("TICK"), codec.frame_id("FSW_ACK")
    ticks: list[TickRecord] = []
    current = TickRecord(-1)
    for msg in can.LogReader(str(log)):
        side = senders.get(msg.arbitration_id)
        if side == "PLANT":
            current.plant.append(msg)
            if msg.arbitration_id == tick_id:
                current.tick = int.from_bytes(msg.data[2:6], "little")
        elif side == "FSW" and current.tick >= 0:
            if msg.arbitration_id == ack_id and int.from_bytes(msg.data[2:6], "little") == READY_TICK:
                continue  # a start-up announce the fsw sent before it read the first TICK
            current.fsw.append(msg)
            if msg.arbitration_id == ack_id:
                ticks.append(current)
                current = TickRecord(-1)
    if not ticks:
        raise UsageError(f"{log} holds no complete tick")
    return app, params, (coeffs if coeffs.is_file() else None), ticks, codec


def _ends_with_stop(codec, rec: TickRecord) -> bool:
    """True when the tick ``rec`` is the run's STOP tick (TICK.FLAGS bit 0, fsw/node.py FLAG_STOP)."""
    from fsw.node import FLAG_STOP

    tick = codec.db.get_message_by_name("TICK")
    frame = next(m for m in reversed(rec.plant) if m.arbitration_id == tick.frame_id)
    return bool(tick.decode(bytes(frame.data), decode_choices=False, scaling=False)["FLAGS"] & FLAG_STOP)


def _differences(codec, want, got) -> list[str]:
    """What differs between two frames of the fsw (empty when they agree)."""
    if want.arbitration_id != got.arbitration_id:
        return [f"frame {codec.name_of(want.arbitration_id)} recorded, {codec.name_of(got.arbitration_id)} replayed"]
    name = codec.name_of(want.arbitration_id)
    msg = codec.db.get_message_by_frame_id(want.arbitration_id)
    a = msg.decode(bytes(want.data), decode_choices=False, scaling=False)
    b = msg.decode(bytes(got.data), decode_choices=False, scaling=False)
    if name == "FSW_ACK":
        a = {"TICK": a["TICK"], "HEALTH": a["HEALTH"] & ~ACK_IGNORED_HEALTH}
        b = {"TICK": b["TICK"], "HEALTH": b["HEALTH"] & ~ACK_IGNORED_HEALTH}
    elif bytes(want.data) == bytes(got.data):
        return []
    return [f"{name}.{k}: recorded {a[k]}, replayed {b.get(k)}" for k in a if a[k] != b.get(k)]


def run(args) -> int:
    import can

    app, params, coeffs, ticks, codec = _load(args.run_dir)
    for item in args.param:
        pid, sep, value = item.partition("=")
        if not sep or pid not in params:
            raise UsageError(f"--param {item!r}: expected ID=VALUE with a parameter of {app}")
        params[pid] = value
    if args.param:
        from fsw.main import app_module

        reason = app_module(app).new_param_table().update({k: str(v) for k, v in params.items()})
        if reason:
            raise UsageError(f"--param: {reason}")
    stopped = _ends_with_stop(codec, ticks[-1])
    channel = f"replay-{os.getpid()}-{int(time.time() * 1000) % 10**8}"
    cmd = [sys.executable, "-m", "fsw.main", "--app", app, "--can", f"localbus:{channel}", "--mavlink", "none",
           "--tick-timeout", str(args.timeout), *[f"--param={k}={v!r}" if isinstance(v, float) else f"--param={k}={v}"
                                                   for k, v in params.items()]]
    if coeffs is not None:
        cmd += ["--coefficients", str(coeffs)]
    bus = can.Bus(interface="localbus", channel=channel)
    fsw = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           env={**os.environ, **parent_env()})
    first, n_diff, n_frames = None, 0, 0
    try:
        _wait_ready(bus, codec, args.timeout, fsw)
        for rec in ticks:
            for msg in rec.plant:
                bus.send(can.Message(arbitration_id=msg.arbitration_id, data=bytes(msg.data),
                                     is_extended_id=False))
            got = _answer(bus, codec, rec.tick, args.timeout, fsw)
            n_frames += len(rec.fsw)
            diffs = [d for w, g in zip(rec.fsw, got) for d in _differences(codec, w, g)]
            if len(got) != len(rec.fsw):
                diffs.append(f"{len(rec.fsw)} fsw frames recorded, {len(got)} replayed")
            if diffs:
                n_diff += 1
                if first is None:
                    first = (rec.tick, diffs)
        if stopped:  # the fsw ends at STOP; a recording cut short (no STOP) leaves it to be killed
            fsw.wait(args.timeout)
    except (RuntimeError, subprocess.TimeoutExpired) as exc:
        fsw.kill()
        err = fsw.communicate()[1].strip().splitlines()
        print(f"hil replay {args.run_dir}: FAILED: {exc}" + (f" ({err[-1]})" if err else ""))
        return 1
    finally:
        if fsw.poll() is None:
            fsw.kill()
            fsw.wait()
        bus.shutdown()
    head = f"hil replay {args.run_dir} ({app}, {len(ticks)} ticks, {n_frames} fsw frames)"
    if not stopped:
        head += f" [recording ends without STOP at tick {ticks[-1].tick}: the ticks recorded replayed]"
    if first is None:
        print(f"{head}: identical to the recording")
        return 0
    tick, diffs = first
    print(f"{head}: DIFFERENT in {n_diff} ticks; first at tick {tick} ({tick * 1e-3:.3f} s):")
    for d in diffs[:10]:
        print(f"  {d}")
    return 1


def _recv(bus, timeout: float, fsw):
    msg = bus.recv(timeout)
    if msg is None:
        raise RuntimeError("the fsw fell silent" if fsw.poll() is None else f"the fsw exited ({fsw.returncode})")
    return msg


def _wait_ready(bus, codec, timeout: float, fsw) -> None:
    ack = codec.frame_id("FSW_ACK")
    deadline = time.monotonic() + max(timeout, 10.0)
    while time.monotonic() < deadline:
        msg = _recv(bus, timeout, fsw)
        if msg.arbitration_id == ack and int.from_bytes(msg.data[2:6], "little") == READY_TICK:
            return
    raise RuntimeError("the fsw never announced itself")


def _answer(bus, codec, tick: int, timeout: float, fsw) -> list:
    """The fsw's frames for ``tick``, up to and with its ACK (late announces skipped)."""
    ack = codec.frame_id("FSW_ACK")
    out = []
    while True:
        msg = _recv(bus, timeout, fsw)
        if msg.arbitration_id == ack:
            k = int.from_bytes(msg.data[2:6], "little")
            if k == READY_TICK:
                continue
            out.append(msg)
            if k == tick:
                return out
        else:
            out.append(msg)
