"""``hil export RUN_DIR --mcap OUT.mcap``: one run in one MCAP file, for Foxglove and friends.

Three kinds of channel, all JSON messages with a JSON Schema (the encoding Foxglove Studio opens
without plugins), stamped in simulated time from the run's start (ns):

* ``/timeseries``: every row of ``timeseries.csv`` (the plant's truth log, its column names);
* ``/can/<FRAME>``: every frame of the run's CAN log (``can.log``, or where ``hil run --can-log``
  put it: the summary's ``can_log``) decoded with the app's DBC (raw integers and physical
  values, the frame's id, and who sent it); a run whose CAN log is missing is refused (exit 2);
* ``/mavlink/<MESSAGE>``: every packet of ``telemetry.tlog`` (pymavlink's fields), on the plant's
  clock: the tlog's stamps less the stamp of the fsw's cycle 0 (found from its ``time_boot_ms``),
  plus the simulated time of that cycle (:func:`fsw_start_s`: later than 0 in a realtime run).
  A run with a planned fsw restart (``fault.fsw_restart_s``, lockstep) has a tlog per fsw
  process: ``telemetry-restartN.tlog`` of the N-th restarted one (:func:`tlogs`), each exported
  on the same clock (its own cycle 0 found from its ``time_boot_ms``, which counts the plant's
  ticks), so the stream goes on past the restart.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
from pathlib import Path

from tools.errors import UsageError


def register(sub) -> None:
    p = sub.add_parser("export", help="export a run's timeseries, CAN frames and MAVLink stream to MCAP",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path, help="directory of a finished `hil run`")
    p.add_argument("--mcap", type=Path, required=True, metavar="OUT.mcap", help="MCAP file to write")
    p.set_defaults(func=run)


def _schema(title: str, properties: dict) -> bytes:
    return json.dumps({"title": title, "type": "object", "properties": properties}).encode()


def _num(v):
    """JSON has no NaN: non-finite floats become null."""
    return v if not isinstance(v, float) or math.isfinite(v) else None


class _Out:
    """Channels registered on first use, one JSON schema each."""

    def __init__(self, writer) -> None:
        self.w = writer
        self.channels: dict[str, int] = {}
        self.count = 0

    def put(self, topic: str, t_ns: int, message: dict, properties: dict) -> None:
        ch = self.channels.get(topic)
        if ch is None:
            sid = self.w.register_schema(name=topic.strip("/").replace("/", "."), encoding="jsonschema",
                                         data=_schema(topic, properties))
            ch = self.channels[topic] = self.w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        t_ns = max(0, int(t_ns))
        self.w.add_message(channel_id=ch, log_time=t_ns, publish_time=t_ns,
                           data=json.dumps(message, allow_nan=False).encode())
        self.count += 1


def _timeseries(out: _Out, path: Path) -> None:
    with open(path, newline="") as fh:
        rows = csv.reader(fh)
        header = next(rows)
        props = {h: {"type": ["number", "null"]} for h in header}
        for row in rows:
            values = {h: _num(float(v)) for h, v in zip(header, row)}
            out.put("/timeseries", values.get("t_s", 0.0) * 1e9, values, props)


def _can(out: _Out, path: Path, app: str) -> None:
    import can
    import cantools

    from interfaces.can.codec import dbc_path

    db = cantools.database.load_file(str(dbc_path(app)))
    for msg in can.LogReader(str(path)):
        try:
            m = db.get_message_by_frame_id(msg.arbitration_id)
            raw = m.decode(bytes(msg.data), decode_choices=False, scaling=False)
            phys = m.decode(bytes(msg.data), decode_choices=False)
        except (KeyError, ValueError, cantools.database.errors.DecodeError):
            out.put("/can/undecodable", msg.timestamp * 1e9, {"id": msg.arbitration_id, "data": bytes(msg.data).hex()},
                    {"id": {"type": "integer"}, "data": {"type": "string"}})
            continue
        message = {"id": msg.arbitration_id, "sender": m.senders[0] if m.senders else None,
                   "raw": raw, "value": {k: _num(float(v)) for k, v in phys.items()}}
        props = {"id": {"type": "integer"}, "sender": {"type": ["string", "null"]},
                 "raw": {"type": "object"}, "value": {"type": "object"}}
        out.put(f"/can/{m.name}", msg.timestamp * 1e9, message, props)


def _tlog_epoch(packets) -> float:
    """The tlog stamp (s) of the fsw's cycle 0: the least stamp less ``time_boot_ms`` (its cycle
    times the base period, fsw/apps/app_base.py) over the packets that carry it (a packet is
    stamped when sent, at or after its cycle: a realtime link sends one message a cycle, so the
    least is the closest); without such a packet, the first packet's stamp."""
    starts = [stamp - ms * 1e-3 for stamp, msg in packets
              if isinstance(ms := getattr(msg, "time_boot_ms", None), int)]
    return min(starts) if starts else packets[0][0]


def fsw_start_s(run_dir: Path, mode: str | None) -> float:
    """Simulated time (s) of the fsw's cycle 0. Lockstep: 0 (the fsw cycles on the plant's TICKs
    from the first). Realtime: the fsw first times some TICKs on its own clock (fsw/node.py
    ``PHASE_PROBE_TICKS``), and its first ACK is for the newest TICK it has seen: plant tick
    ``ticks_before_first_ack`` - 1 (``plant_stats.json``; 0 when it is not there)."""
    from plant_sim.main import BASE_PERIOD_S

    if mode != "realtime" or not (run_dir / "plant_stats.json").is_file():
        return 0.0
    ticks = json.loads((run_dir / "plant_stats.json").read_text()).get("ticks_before_first_ack") or 1
    return (int(ticks) - 1) * BASE_PERIOD_S


def tlogs(run_dir: Path) -> list[Path]:
    """The run's telemetry logs, in the order of their fsw processes: ``telemetry.tlog``, then
    ``telemetry-restartN.tlog`` by N (tools/run_cmd.py ``_restarted_cmd``); those that exist."""
    restarts = []
    for path in run_dir.glob("telemetry-restart*.tlog"):
        n = path.name[len("telemetry-restart"):-len(".tlog")]
        if n.isdigit():
            restarts.append((int(n), path))
    first = run_dir / "telemetry.tlog"
    return ([first] if first.is_file() else []) + [path for _, path in sorted(restarts)]


def _mavlink(out: _Out, path: Path, start_s: float) -> None:
    from interfaces.mavlink.tlog import read_tlog

    packets = read_tlog(str(path))
    if not packets:
        return
    t0 = _tlog_epoch(packets)
    for stamp, msg in packets:
        fields = {}
        for k, v in msg.to_dict().items():
            if k == "mavpackettype":
                continue
            fields[k] = _num(v) if isinstance(v, (int, float)) else (v if isinstance(v, str) else str(v))
        props = {k: {} for k in fields}
        out.put(f"/mavlink/{msg.get_type()}", (stamp - t0 + start_s) * 1e9, fields, props)


def _refuse_run_file(target: Path, run_dir: Path, inputs) -> None:
    """A UsageError when ``target`` is one of the files the export reads (``inputs``) or a file
    ``hil run`` wrote into ``run_dir`` (its plots too): opened for writing it would be truncated."""
    from tools.run_cmd import run_files

    same = target.exists() and any(p.exists() and os.path.samefile(target, p) for p in inputs)
    if same or (target.resolve().parent == run_dir.resolve() and target.name in run_files(run_dir)):
        raise UsageError(f"--mcap {target}: a file of the run {run_dir} (writing would destroy it): "
                         f"write the MCAP file under another name")


def run(args) -> int:
    from mcap.writer import Writer

    from interfaces.can.canlog import run_can_log
    from tools import scenario

    run_dir = args.run_dir
    if not (run_dir / "summary.json").is_file():
        raise UsageError(f"{run_dir}: no summary.json: not the directory of a finished hil run")
    summary = json.loads((run_dir / "summary.json").read_text())
    app = scenario.load(summary["scenario"]).app
    try:
        can_log = run_can_log(run_dir, summary)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    telemetry = tlogs(run_dir)
    _refuse_run_file(args.mcap, run_dir, (run_dir / "summary.json", run_dir / "timeseries.csv", can_log,
                                          *telemetry))
    start = fsw_start_s(run_dir, summary.get("mode"))
    try:
        fh = open(args.mcap, "wb")
    except OSError as exc:
        raise UsageError(f"--mcap {args.mcap}: {exc.strerror}") from None
    with fh:
        writer = Writer(fh)
        writer.start(profile="", library="hilbench hil export")
        out = _Out(writer)
        parts = []
        for path, fn in ((run_dir / "timeseries.csv", lambda p: _timeseries(out, p)),
                         (can_log, lambda p: _can(out, p, app)),
                         *((t, lambda p: _mavlink(out, p, start)) for t in telemetry)):
            if path.is_file():
                before = out.count
                fn(path)
                parts.append(f"{path.name} {out.count - before}")
        writer.finish()
    print(f"wrote {args.mcap}: {out.count} messages on {len(out.channels)} channels ({', '.join(parts)})")
    return 0
