"""``hil monitor``: watch a vehicle's MAVLink 2 telemetry, list and set its parameters.

The live view refreshes about 4 times a second with: the last HEARTBEAT (age, mode, armed,
system status), roll, pitch, yaw and their rates, every NAMED_VALUE_FLOAT's latest value, SYS_STATUS,
recent STATUSTEXT lines (long ones reassembled from their chunks) and the receive rate of
each message type. On a terminal it redraws in place (ANSI); otherwise it prints one line per
refresh and each STATUSTEXT as it arrives, so it can be piped and tested.

Everything here works on any pymavlink connection and a caller-supplied clock, so the
functions (:class:`MonitorState`, :func:`wait_snapshot`, :func:`run_live`,
:func:`list_params`, :func:`set_param`) are testable without a terminal.

Mode names: the vehicle's HEARTBEAT carries a number (custom_mode); the flight software's
link announces ``mode NAME (custom_mode N)`` in a STATUSTEXT on every mode change, and again
when asked with MAV_CMD_REQUEST_MESSAGE(HEARTBEAT), which this monitor sends on the first
vehicle HEARTBEAT it hears. It also sends a GCS HEARTBEAT once a second (a vehicle listening
with ``udpin`` learns our address from it).

Signing: ``--key FILE`` (or ``$HIL_MAVLINK_KEY_FILE``; the vehicle's 32-byte MAVLink 2 key,
mode 0600) signs everything the monitor sends, as a vehicle run with ``hil run --mavlink-key``
requires for parameter writes and commands, and authenticates what it receives
(:class:`VerifiedConnection`, the fsw's own :class:`~interfaces.mavlink.signing.Verifier`
rules): only packets correctly signed with that key and fresh are shown or answered; the others
are counted by reason (the live view and ``--once`` show the counts), and a vehicle whose
HEARTBEATs keep being refused ends ``--once``, ``--list-params`` and ``--set-param`` with the
reason (no signature: the vehicle has no key; bad signature: not the vehicle's key). Without a
key the monitor takes everything, signed or not.
"""

from __future__ import annotations

import argparse
import math
import re
import struct
import sys
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TextIO

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.param_server import INTEGER_PARAM_TYPES, check_param_id
from interfaces.mavlink.signing import OK, REASONS, KeyFileError, Verifier, load_key_option
from interfaces.mavlink.telemetry import STATUSTEXT_CHUNK, bind_udpin, mavutil_v2, reset_parser
from tools.errors import UsageError

DEFAULT_URL = "udpin:127.0.0.1:14550"
REFRESH_S = 0.25
RATE_WINDOW_S = 2.0
GCS_HEARTBEAT_PERIOD_S = 1.0
MODE_TEXT = re.compile(r"^mode (\S+) \(custom_mode (\d+)\)$")
URL_SCHEMES = ("udpin:", "udpout:", "udp:", "tcp:", "tcpin:")
REFUSED_HEARTBEATS_TO_GIVE_UP = 3
"""[C] chosen: with --key, this many refused vehicle HEARTBEATs (3 s at the vehicle's 1 Hz) and
none accepted end a one-shot request with the reason instead of waiting for its timeout."""

Clock = Callable[[], float]


def _enum_name(enum: str, value: int, prefix: str) -> str:
    entry = mavlink2.enums[enum].get(int(value))
    return entry.name.removeprefix(prefix) if entry is not None else str(value)


FLOAT32_MAX = struct.unpack("<f", b"\xff\xff\x7f\x7f")[0]
"""The largest finite IEEE 754 binary32 (3.4028235e38): PARAM_SET's param_value is one."""


def _float32(value: float) -> float:
    """``value`` rounded to float32 (as a PARAM_SET carries it); OverflowError beyond it."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def format_param_value(value: float, param_type: int) -> str:
    """A parameter value as the user reads and types it: integers without a point."""
    if param_type in INTEGER_PARAM_TYPES and math.isfinite(value):
        return str(int(value))
    return f"{value:.7g}"


class StatusTextAssembler:
    """Reassembles chunked STATUSTEXT (MAVLink 2 ``id``/``chunk_seq``) into whole texts."""

    def __init__(self, max_pending: int = 16) -> None:
        self._pending: dict[tuple[int, int, int], dict[int, str]] = {}
        self._max = max_pending

    def feed(self, msg: Any) -> str | None:
        """Return the complete text once its last chunk is in, else None."""
        text = msg.text
        msg_id = getattr(msg, "id", 0)
        if not msg_id:
            return text
        key = (msg.get_srcSystem(), msg.get_srcComponent(), msg_id)
        parts = self._pending.get(key)
        if parts is None:
            if len(self._pending) >= self._max:
                self._pending.pop(next(iter(self._pending)))
            parts = self._pending[key] = {}
        parts[msg.chunk_seq] = text
        if len(text.encode("ascii", "replace")) < STATUSTEXT_CHUNK:  # NUL-terminated: last
            del self._pending[key]
            return "".join(parts.get(i, "?") for i in range(max(parts) + 1))
        return None


def is_vehicle(msg: Any) -> bool:
    """True for a HEARTBEAT from a vehicle (not a ground station or another monitor)."""
    return msg.get_type() == "HEARTBEAT" and msg.type != mavlink2.MAV_TYPE_GCS \
        and msg.autopilot != mavlink2.MAV_AUTOPILOT_INVALID


@dataclass
class MonitorState:
    """What the monitor knows: the latest of each message and the receive rates.

    Times are seconds on the caller's clock (``now`` arguments); rates are in Hz over the last
    ``rate_window_s`` seconds.
    """

    rate_window_s: float = RATE_WINDOW_S
    max_texts: int = 8
    start: float | None = None
    heartbeat: Any = None
    heartbeat_time: float = 0.0
    attitude: Any = None
    sys_status: Any = None
    named: dict[str, float] = field(default_factory=dict)
    texts: deque = field(default_factory=deque)
    new_texts: list = field(default_factory=list)
    modes: dict[int, str] = field(default_factory=dict)
    arrivals: dict[str, deque] = field(default_factory=dict)
    vehicle: tuple[int, int] | None = None
    refused: dict[str, int] | None = None
    """With --key: packets not shown, by reason (:attr:`VerifiedConnection.refused`)."""
    _assembler: StatusTextAssembler = field(default_factory=StatusTextAssembler)

    def ingest(self, msg: Any, now: float) -> None:
        """Take one received message into account."""
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        if self.start is None:
            self.start = now
        times = self.arrivals.get(kind)
        if times is None:
            times = self.arrivals[kind] = deque()
        times.append(now)
        if kind == "HEARTBEAT":
            if not is_vehicle(msg):
                return
            self.heartbeat, self.heartbeat_time = msg, now
            if self.vehicle is None:
                self.vehicle = (msg.get_srcSystem(), msg.get_srcComponent())
        elif kind == "ATTITUDE":
            self.attitude = msg
        elif kind == "SYS_STATUS":
            self.sys_status = msg
        elif kind == "NAMED_VALUE_FLOAT":
            self.named[msg.name] = msg.value
        elif kind == "STATUSTEXT":
            text = self._assembler.feed(msg)
            if text is None:
                return
            found = MODE_TEXT.match(text)
            if found:
                self.modes[int(found.group(2))] = found.group(1)
            severity = _enum_name("MAV_SEVERITY", msg.severity, "MAV_SEVERITY_")
            self.texts.append((now, severity, text))
            self.new_texts.append((now, severity, text))
            while len(self.texts) > self.max_texts:
                self.texts.popleft()

    def mode_name(self) -> str | None:
        """The vehicle's current mode name, or ``custom_mode N`` if not yet announced."""
        hb = self.heartbeat
        if hb is None:
            return None
        return self.modes.get(hb.custom_mode, f"custom_mode {hb.custom_mode}")

    def rates(self, now: float) -> dict[str, float]:
        """Messages per second of each type seen, over the last ``rate_window_s``."""
        full = self.start is not None and now - self.start >= self.rate_window_s
        out = {}
        for kind, times in sorted(self.arrivals.items()):
            while times and times[0] < now - self.rate_window_s:
                times.popleft()
            if full:
                out[kind] = len(times) / self.rate_window_s
            elif len(times) >= 2 and times[-1] > times[0]:  # window not yet full: interval
                out[kind] = (len(times) - 1) / (times[-1] - times[0])
            else:
                out[kind] = 0.0
        return out

    def snapshot(self, now: float) -> dict[str, Any]:
        """A plain-data picture of the vehicle at ``now`` (angles in deg, rates in deg/s)."""
        snap: dict[str, Any] = {"heartbeat": None, "attitude": None, "sys_status": None}
        hb = self.heartbeat
        if hb is not None:
            snap["heartbeat"] = {
                "age_s": now - self.heartbeat_time,
                "mode": self.mode_name(),
                "custom_mode": hb.custom_mode,
                "armed": bool(hb.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED),
                "system_status": _enum_name("MAV_STATE", hb.system_status, "MAV_STATE_"),
                "type": _enum_name("MAV_TYPE", hb.type, "MAV_TYPE_"),
                "system_id": hb.get_srcSystem(),
            }
        att = self.attitude
        if att is not None:
            snap["attitude"] = {
                "time_boot_ms": att.time_boot_ms,
                "roll_deg": math.degrees(att.roll), "pitch_deg": math.degrees(att.pitch),
                "yaw_deg": math.degrees(att.yaw), "rollspeed_dps": math.degrees(att.rollspeed),
                "yawspeed_dps": math.degrees(att.yawspeed), "pitchspeed_dps": math.degrees(att.pitchspeed),
            }
        sys_ = self.sys_status
        if sys_ is not None:
            present = sys_.onboard_control_sensors_present
            snap["sys_status"] = {
                "health_ok": (sys_.onboard_control_sensors_health & present) == present,
                "load_pct": sys_.load / 10.0,
                "errors_comm": sys_.errors_comm,
                "drop_rate_pct": sys_.drop_rate_comm / 100.0,
            }
        snap["named"] = dict(sorted(self.named.items()))
        snap["refused"] = {k: v for k, v in (self.refused or {}).items() if v}
        snap["texts"] = [(now - t, sev, text) for t, sev, text in self.texts]
        snap["rates"] = self.rates(now)
        return snap


def _hb_text(hb: dict | None) -> str:
    if hb is None:
        return "no heartbeat"
    return (f"{hb['mode']} {hb['system_status']} {'armed' if hb['armed'] else 'disarmed'} "
            f"hb {hb['age_s']:.1f}s ago")


def _sys_text(s: dict | None) -> str:
    if s is None:
        return "sys -"
    return (f"sensors {'ok' if s['health_ok'] else 'UNHEALTHY'} load {s['load_pct']:.1f}% "
            f"err {s['errors_comm']} drop {s['drop_rate_pct']:.2f}%")


def format_line(snap: dict[str, Any]) -> str:
    """One line per refresh (for pipes and logs)."""
    att = snap["attitude"]
    parts = [_hb_text(snap["heartbeat"])]
    if att is not None:
        parts.append(f"roll {att['roll_deg']:+.2f}deg p {att['rollspeed_dps']:+.2f}deg/s "
                     f"yaw {att['yaw_deg']:+.3f}deg r {att['yawspeed_dps']:+.3f}deg/s "
                     f"pitch {att['pitch_deg']:+.2f}deg q {att['pitchspeed_dps']:+.2f}deg/s")
    parts.append(_sys_text(snap["sys_status"]))
    if snap["named"]:
        parts.append(" ".join(f"{k}={v:.6g}" for k, v in snap["named"].items()))
    if snap.get("refused"):
        parts.append("refused " + " ".join(f"{k}={v}" for k, v in snap["refused"].items()))
    if snap["rates"]:
        parts.append("Hz " + " ".join(f"{k}={v:.1f}" for k, v in snap["rates"].items()))
    return " | ".join(parts)


def format_screen(snap: dict[str, Any]) -> str:
    """A multi-line view (the terminal screen, and ``--once`` output)."""
    hb = snap["heartbeat"]
    lines = []
    if hb is None:
        lines.append("HEARTBEAT   none yet")
    else:
        lines.append(f"HEARTBEAT   {hb['age_s']:.1f} s ago  sys {hb['system_id']} {hb['type']}  "
                     f"mode {hb['mode']}  {'ARMED' if hb['armed'] else 'disarmed'}  "
                     f"status {hb['system_status']}")
    att = snap["attitude"]
    if att is None:
        lines.append("ATTITUDE    none yet")
    else:
        lines.append(f"ATTITUDE    roll {att['roll_deg']:+8.3f} deg   rollspeed "
                     f"{att['rollspeed_dps']:+8.3f} deg/s   (t_boot {att['time_boot_ms']} ms)")
        lines.append(f"            pitch {att['pitch_deg']:+7.3f} deg   pitchspeed "
                     f"{att['pitchspeed_dps']:+7.3f} deg/s")
        lines.append(f"            yaw  {att['yaw_deg']:+8.3f} deg   yawspeed  "
                     f"{att['yawspeed_dps']:+8.3f} deg/s")
    lines.append(f"SYS_STATUS  {_sys_text(snap['sys_status'])}")
    for name, value in snap["named"].items():
        lines.append(f"  {name:<10} {value:.6g}")
    if snap["texts"]:
        lines.append("STATUSTEXT")
        for age, sev, text in snap["texts"]:
            lines.append(f"  {age:6.1f}s ago {sev:<9} {text}")
    if snap["rates"]:
        lines.append("RATES       " + "  ".join(f"{k} {v:.1f}/s" for k, v in snap["rates"].items()))
    if snap.get("refused"):
        lines.append("REFUSED     " + "  ".join(f"{k} {v}" for k, v in snap["refused"].items())
                     + "  (not signed with --key, or not fresh: not shown)")
    return "\n".join(lines)


class VehicleNotAuthentic(Exception):
    """With --key, the vehicle's HEARTBEATs are refused (the message says why, in one line)."""


VEHICLE_START_SLACK_S = 2.0
"""[C] chosen: a keyed monitor takes a vehicle stream whose first timestamp is up to 2 s
older than the monitor's start (the vehicle's signing clock runs a few ms behind the wall clock
between its polls, and its datagrams may wait in our socket); older ones are refused as stale,
as the fsw refuses any new stream older than its own start (a replay from an earlier run)."""


class VerifiedConnection:
    """A ground station's pymavlink connection (``conn``) that hands on only packets correctly
    signed with ``key`` and fresh, by the flight software's own rules
    (:class:`~interfaces.mavlink.signing.Verifier`: signature first, then the timestamp of its
    link id / system / component stream); the others are counted in :attr:`refused` by reason
    and dropped. A udpin connection is read as the fsw reads its link: one datagram at a
    time, parsed whole by a parser that starts afresh on each, and its sender becomes a client
    (whom pymavlink's ``write`` sends to) only if that datagram held an accepted packet
    (pymavlink's own reading learns every sender, and may return a packet of an earlier
    datagram than the one it has just read). Every other attribute is ``conn``'s.
    ``clock_s``: Unix seconds (the wall clock, as the signer's)."""

    def __init__(self, conn: Any, key: bytes, clock_s: Clock = time.time) -> None:
        self.conn = conn
        self.verifier = Verifier(key, clock_s, start_slack_s=VEHICLE_START_SLACK_S)
        self.refused = dict.fromkeys(REASONS[1:], 0)
        self.refused_vehicle_heartbeats = 0
        self.last_vehicle_refusal: str | None = None
        self._pending: deque = deque()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.conn, name)

    def recv_msg(self) -> Any:
        """The next authentic message (or BAD_DATA), or None when nothing more has arrived."""
        conn = self.conn
        # our own signing timestamps follow the wall clock (pymavlink adds only 1 per packet):
        # a vehicle started after us takes no stream older than its start
        self.verifier.sync_clock(conn.mav.signing)
        if getattr(conn, "udp_server", False):
            return self._recv_udpin()
        while True:
            msg = conn.recv_msg()
            if msg is None or msg.get_type() == "BAD_DATA" or self._accepted(msg):
                return msg

    def _accepted(self, msg: Any) -> bool:
        """The verifier's verdict on a decoded packet; a refusal is counted."""
        verdict = self.verifier.check(msg.get_msgbuf())
        if verdict == OK:
            return True
        self.refused[REASONS[verdict]] += 1
        if is_vehicle(msg):
            self.refused_vehicle_heartbeats += 1
            self.last_vehicle_refusal = REASONS[verdict]
        return False

    def _recv_udpin(self) -> Any:
        conn = self.conn
        while not self._pending:
            try:
                data, addr = conn.port.recvfrom(65535)
            except (BlockingIOError, InterruptedError, ConnectionRefusedError):
                return None
            if conn.first_byte:
                conn.auto_mavlink_version(data)
            msg = conn.mav.parse_char(data)
            while msg is not None:
                if msg.get_type() == "BAD_DATA":
                    self._pending.append(msg)
                elif self._accepted(msg):
                    self._pending.append(msg)
                    conn.clients.add(addr)
                    conn.clients_last_alive[addr] = time.time()
                msg = conn.mav.parse_char(b"")
            reset_parser(conn.mav)
        msg = self._pending.popleft()
        conn.post_message(msg)
        return msg


def _not_authentic_hint(reason: str) -> str:
    if reason == "unsigned":
        return ("the vehicle's packets are not signed (it runs without --mavlink-key): "
                "drop --key, or give the vehicle this key")
    if reason == "bad_signature":
        return "the vehicle's packets are not signed with --key FILE: not the vehicle's key"
    return f"the vehicle's packets are refused ({reason.replace('_', ' ')}): check both clocks"


class _Link:
    """A pymavlink connection plus the GCS heartbeat that makes us known to the vehicle.

    ``strict``: raise :class:`VehicleNotAuthentic` once a :class:`VerifiedConnection` has
    refused :data:`REFUSED_HEARTBEATS_TO_GIVE_UP` vehicle HEARTBEATs and accepted none."""

    def __init__(self, conn: Any, clock: Clock, strict: bool = False) -> None:
        self.conn = conn
        self.clock = clock
        self.strict = strict
        self.heard_vehicle = False
        self._next_hb = 0.0

    def gcs_heartbeat(self, force: bool = False) -> None:
        now = self.clock()
        if force or now >= self._next_hb:
            self._next_hb = now + GCS_HEARTBEAT_PERIOD_S
            self.conn.mav.heartbeat_send(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID,
                                         0, 0, mavlink2.MAV_STATE_ACTIVE)

    def pump(self, state: MonitorState | None, until: float,
             stop: Callable[[Any], bool] | None = None) -> Any:
        """Read messages until the clock reaches ``until`` or ``stop(msg)`` is true (then
        return that message); feeds ``state``; returns None on timeout."""
        conn = self.conn
        while True:
            msg = conn.recv_msg()
            if msg is None:
                # we speak first (as a ground station does): a udpin vehicle sends only to
                # peers it has heard, so a monitor waiting for it would wait for ever
                self.gcs_heartbeat()
                if self.strict and not self.heard_vehicle and getattr(
                        conn, "refused_vehicle_heartbeats", 0) >= REFUSED_HEARTBEATS_TO_GIVE_UP:
                    raise VehicleNotAuthentic(_not_authentic_hint(conn.last_vehicle_refusal))
                remaining = until - self.clock()
                if remaining <= 0:
                    return None
                conn.select(min(remaining, 0.05))
                continue
            if msg.get_type() == "BAD_DATA":
                continue
            first = state is not None and state.heartbeat is None and is_vehicle(msg)
            self.heard_vehicle = self.heard_vehicle or is_vehicle(msg)
            if state is not None:
                state.ingest(msg, self.clock())
            if first:
                self.gcs_heartbeat(force=True)
                self.conn.mav.command_long_send(
                    msg.get_srcSystem(), msg.get_srcComponent(),
                    mavlink2.MAV_CMD_REQUEST_MESSAGE, 0,
                    mavlink2.MAVLINK_MSG_ID_HEARTBEAT, 0, 0, 0, 0, 0, 0)
            else:
                self.gcs_heartbeat()
            if stop is not None and stop(msg):
                return msg
            if self.clock() >= until:
                return None


def open_connection(url: str, key: bytes | None = None) -> Any:
    """Open a pymavlink MAVLink 2 connection as a ground station (system 255, component 190);
    with ``key`` (32 bytes) every packet it sends is signed (link id 0, wall-clock timestamp)
    and only received packets signed with it are taken (a :class:`VerifiedConnection`)."""
    if not url.startswith(URL_SCHEMES):
        raise UsageError(f"--url {url!r}: expected one of {', '.join(URL_SCHEMES)} "
                         "followed by HOST:PORT")
    mavutil = mavutil_v2()
    kind, _, address = url.partition(":")
    private = kind in ("udpin", "udp")
    try:
        if private:
            sock = bind_udpin(address)
        conn = mavutil.mavlink_connection(f"udpout:{address}" if private else url, source_system=255,
                                          source_component=mavlink2.MAV_COMP_ID_MISSIONPLANNER)
    except (OSError, ValueError) as exc:
        raise UsageError(f"cannot open {url}: {exc.strerror if isinstance(exc, OSError) and exc.strerror else exc}") from None
    if private:
        # pymavlink binds a udpin socket with SO_REUSEADDR, which lets any local user bind the
        # same port afterwards and take the vehicle's datagrams: it gets our socket instead
        conn.port.close()
        conn.port, conn.fd, conn.udp_server = sock, sock.fileno(), True
    if key is None:
        return conn
    # pymavlink's own check records a stream's timestamp before checking the signature (see
    # interfaces.mavlink.signing): it is told to pass everything on, and VerifiedConnection decides.
    conn.setup_signing(key, sign_outgoing=True, link_id=0,
                       allow_unsigned_callback=lambda mav, msg_id: True)
    return VerifiedConnection(conn, key)


def load_monitor_key(option: str | None) -> bytes | None:
    """The signing key of ``--key`` (else $HIL_MAVLINK_KEY_FILE), or None; UsageError for a
    key file that cannot be used."""
    try:
        return load_key_option(option, "--key")
    except KeyFileError as exc:
        raise UsageError(str(exc)) from None


def wait_snapshot(conn: Any, timeout: float, clock: Clock = time.monotonic,
                  mode_grace_s: float = 0.5) -> MonitorState | None:
    """Read until a vehicle HEARTBEAT and an ATTITUDE have arrived; None after ``timeout`` s.

    Then waits up to ``mode_grace_s`` more for the mode-name STATUSTEXT the vehicle sends to a
    new ground station, so the snapshot can name the mode. On a :class:`VerifiedConnection`,
    :class:`VehicleNotAuthentic` when the vehicle's HEARTBEATs are refused (as in
    :func:`list_params` and :func:`set_param`).
    """
    link = _Link(conn, clock, strict=True)
    state = MonitorState(refused=getattr(conn, "refused", None))
    deadline = clock() + timeout
    got = link.pump(state, deadline,
                    stop=lambda m: state.heartbeat is not None and state.attitude is not None)
    if got is None:
        return None
    if state.heartbeat.custom_mode not in state.modes:
        link.pump(state, min(deadline, clock() + mode_grace_s),
                  stop=lambda m: state.heartbeat.custom_mode in state.modes)
    return state


def run_live(conn: Any, out: TextIO, tty: bool, duration: float = 0.0,
             refresh_s: float = REFRESH_S, clock: Clock = time.monotonic) -> int:
    """The live view: redraw (``tty``) or print a line every ``refresh_s`` until ``duration``
    seconds have passed (0 = until Ctrl-C). Returns the exit status (0)."""
    link = _Link(conn, clock)
    state = MonitorState(refused=getattr(conn, "refused", None))
    start = clock()
    end = start + duration if duration > 0 else math.inf
    if tty:
        out.write("\x1b[2J")
    try:
        while True:
            now = clock()
            link.pump(state, min(now + refresh_s, end))
            now = clock()
            snap = state.snapshot(now)
            if tty:
                screen = format_screen(snap).replace("\n", "\x1b[K\n")
                out.write(f"\x1b[H{screen}\x1b[K\n\x1b[J")
            else:
                for _, sev, text in state.new_texts:
                    out.write(f"STATUSTEXT {sev} {text}\n")
                out.write(f"[{now - start:7.2f}s] {format_line(snap)}\n")
            state.new_texts.clear()
            out.flush()
            if now >= end:
                return 0
    except KeyboardInterrupt:
        return 0


def _wait_vehicle(link: _Link, timeout: float) -> Any:
    state = MonitorState()
    hb = link.pump(state, link.clock() + timeout, stop=is_vehicle)
    if hb is None:
        raise TimeoutError(f"no vehicle HEARTBEAT within {timeout:g} s")
    return hb


def list_params(conn: Any, timeout: float,
                clock: Clock = time.monotonic) -> list[tuple[str, float, int]]:
    """Fetch the vehicle's whole parameter list: ``[(id, value, MAV_PARAM_TYPE), ...]`` in
    index order. Re-requests missing indices when the stream pauses; TimeoutError after
    ``timeout`` s without the complete list (or without a vehicle)."""
    link = _Link(conn, clock, strict=True)
    deadline = clock() + timeout
    hb = _wait_vehicle(link, timeout)
    ts, tc = hb.get_srcSystem(), hb.get_srcComponent()
    conn.mav.param_request_list_send(ts, tc)
    values: dict[int, tuple[str, float, int]] = {}
    count: int | None = None

    def is_value(m: Any) -> bool:
        return m.get_type() == "PARAM_VALUE" and m.get_srcSystem() == ts \
            and m.get_srcComponent() == tc

    while count is None or len(values) < count:
        if clock() >= deadline:
            raise TimeoutError(f"got {len(values)} of {count if count is not None else '?'} "
                               f"parameters within {timeout:g} s")
        msg = link.pump(None, min(deadline, clock() + 0.3), stop=is_value)
        if msg is None:  # the stream paused: ask again for what is missing
            if count is None:
                conn.mav.param_request_list_send(ts, tc)
            else:
                for index in [i for i in range(count) if i not in values][:16]:
                    conn.mav.param_request_read_send(ts, tc, b"", index)
            continue
        count = msg.param_count
        if 0 <= msg.param_index < count:
            values[msg.param_index] = (msg.param_id, msg.param_value, msg.param_type)
    return [values[i] for i in range(count)]


@dataclass
class SetResult:
    """Outcome of :func:`set_param`: ``value`` is what the vehicle holds afterwards (None if
    unknown), ``message`` the vehicle's refusal text or our own diagnostic."""

    accepted: bool
    name: str
    value: float | None
    param_type: int
    message: str


SET_RETRY_S = 1.0
"""PARAM_SET is re-sent when no answer came within this time (the protocol's GCS retry)."""
SILENT_REFUSAL_TRIES = 3
READ_KINDS = ("PARAM_REQUEST_READ", "HEARTBEAT")
"""A keyed vehicle takes these unsigned only together (``--mavlink-unsigned-reads``): one of them
dropped unsigned means our read is dropped too."""
"""[C] chosen: after this many PARAM_SET each followed by PARAM_VALUE of the id holding another
value (and no refusal text), the vehicle is taken to have refused silently. One such
PARAM_VALUE proves nothing: it may answer a read (ours, repeated, or another ground station's)."""


def _local_address(conn: Any) -> tuple[str, int] | None:
    """Our UDP socket's (IP, port), as the vehicle names its sender in drop reports (IP
    0.0.0.0 when bound to any address), or None when the connection has no UDP socket."""
    sock = getattr(getattr(conn, "conn", conn), "port", None)
    try:
        ip, port = sock.getsockname()[:2]
    except (AttributeError, OSError, TypeError, ValueError):
        return None
    return str(ip), int(port)


def _is_sender(named: str, mine: tuple[str, int] | None) -> bool:
    """Whether the ``IP:PORT`` of a drop report is our socket ``mine`` (any IP matches a socket
    bound to 0.0.0.0); True when we cannot tell (no address of ours)."""
    if mine is None:
        return True
    ip, _, port = named.rpartition(":")
    return port == str(mine[1]) and mine[0] in (ip, "0.0.0.0")


def _dropped_ours(texts: list, conn: Any, kinds: tuple[str, ...]) -> str | None:
    """The reason in a vehicle's "dropped N: REASON KIND SYS/COMP [from IP:PORT]" text about a
    packet of ours which means that our ``kinds`` are dropped too: a packet of ``kinds``; or
    any of ours with a bad signature (one key signs all we send); or, for ``kinds`` that include
    PARAM_SET (never taken unsigned), any of ours dropped unsigned.

    Ours: naming our system/component and, when the report names the sender's address, our
    socket's (other ground stations share 255/190); never an unsigned drop when we sign
    everything we send (a :class:`VerifiedConnection`)."""
    me = f"{conn.mav.srcSystem}/{conn.mav.srcComponent}"
    mine = _local_address(conn)
    signing = isinstance(conn, VerifiedConnection)
    for _, _, text in texts:
        words = text.split()
        if len(words) >= 6 and words[-2] == "from":
            if not _is_sender(words[-1], mine):
                continue
            words = words[:-2]
        if len(words) >= 4 and words[0] == "dropped" and words[-1] == me:
            reason = " ".join(words[2:-2])
            if reason == "unsigned" and signing:
                continue
            if words[-2] in kinds or reason == "bad signature" or (
                    reason == "unsigned" and "PARAM_SET" in kinds):
                return reason
    return None


def _signing_hint(reason: str) -> str:
    if reason == "unsigned":
        return "the vehicle handles only signed packets: give its key with --key FILE"
    if reason == "bad signature":
        return "the vehicle refused our signature: --key FILE is not the vehicle's key"
    return f"the vehicle refused our packet ({reason}): check both clocks"


def set_param(conn: Any, name: str, value: float, timeout: float,
              clock: Clock = time.monotonic) -> SetResult:
    """Send PARAM_SET and wait for the vehicle's answer to it.

    The parameter is first read (to learn its type and old value). The MAVLink parameter
    protocol answers a PARAM_SET, accepted or not, with a PARAM_VALUE of the value now held,
    and that PARAM_VALUE looks exactly like the answer to a read. So:

    - a PARAM_VALUE of this id holding the value sent (as float32) means accepted;
    - the STATUSTEXT ``refused NAME=VALUE: reason`` for the value sent (this flight software
      sends it before the PARAM_VALUE of a refusal) means refused, with that reason;
    - the STATUSTEXT ``dropped N: REASON PARAM_SET SYS/COMP`` naming us means a keyed vehicle
      dropped our packet (no key, or the wrong one);
    - a PARAM_VALUE with another value is no answer by itself: PARAM_SET is re-sent every
      :data:`SET_RETRY_S`, and only after :data:`SILENT_REFUSAL_TRIES` sends met by nothing
      but other values is the set reported as refused ("vehicle kept ...").
    """
    link = _Link(conn, clock, strict=True)
    deadline = clock() + timeout
    hb = _wait_vehicle(link, timeout)
    ts, tc = hb.get_srcSystem(), hb.get_srcComponent()
    raw = check_param_id(name)
    state = MonitorState()

    def is_mine(m: Any) -> bool:
        return m.get_type() == "PARAM_VALUE" and m.param_id == name \
            and m.get_srcSystem() == ts

    def read_dropped(m: Any) -> bool:
        return m.get_type() == "STATUSTEXT" and \
            _dropped_ours(state.new_texts, conn, READ_KINDS) is not None

    old = None
    while old is None and clock() < deadline:
        conn.mav.param_request_read_send(ts, tc, raw, -1)
        old = link.pump(state, min(deadline, clock() + 0.5),
                        stop=lambda m: is_mine(m) or read_dropped(m))
        if old is not None and old.get_type() != "PARAM_VALUE":
            why = _dropped_ours(state.new_texts, conn, READ_KINDS)
            return SetResult(False, name, None, 0, f"cannot read {name}: {_signing_hint(why)}")
    if old is None:
        return SetResult(False, name, None, 0,
                         f"no parameter {name} on the vehicle "
                         f"(no PARAM_VALUE within {timeout:g} s)")
    wanted = _float32(float(value))
    refusal_prefix = f"refused {name}={wanted:.7g}:"
    state.new_texts.clear()
    others: list[Any] = []

    def refusal() -> str | None:
        return next((t for _, _, t in state.new_texts if t.startswith(refusal_prefix)), None)

    def answered(m: Any) -> bool:
        if is_mine(m):
            if m.param_value == wanted:
                return True
            others.append(m)
            return refusal() is not None
        return m.get_type() == "STATUSTEXT" and \
            _dropped_ours(state.new_texts, conn, ("PARAM_SET",)) is not None

    tries_answered_otherwise = 0
    while clock() < deadline:
        sent_others = len(others)
        conn.mav.param_set_send(ts, tc, raw, float(value), old.param_type)
        answer = link.pump(state, min(deadline, clock() + SET_RETRY_S), stop=answered)
        if answer is not None and is_mine(answer) and answer.param_value == wanted:
            return SetResult(True, name, answer.param_value, answer.param_type, "")
        text = refusal()
        if text is not None:
            held = others[-1] if others else None
            return SetResult(False, name, held.param_value if held else None,
                             held.param_type if held else old.param_type, text)
        why = _dropped_ours(state.new_texts, conn, ("PARAM_SET",))
        if why is not None:
            return SetResult(False, name, None, old.param_type, _signing_hint(why))
        if len(others) > sent_others:
            tries_answered_otherwise += 1
            if tries_answered_otherwise >= SILENT_REFUSAL_TRIES:
                held = others[-1]
                return SetResult(False, name, held.param_value, held.param_type,
                                 f"vehicle kept {name}="
                                 f"{format_param_value(held.param_value, held.param_type)}")
    return SetResult(False, name, None, old.param_type,
                     f"no answer to PARAM_SET {name} within {timeout:g} s")


def parse_assignment(text: str) -> tuple[str, float]:
    """``ID=VALUE`` -> (id, value); UsageError for a malformed one."""
    name, sep, value_s = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UsageError(f"--set-param {text!r}: expected ID=VALUE")
    try:
        check_param_id(name)
    except ValueError as exc:
        raise UsageError(f"--set-param: {exc}") from None
    try:
        value = float(value_s)
    except ValueError:
        raise UsageError(f"--set-param {text!r}: {value_s!r} is not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"--set-param {text!r}: value must be finite")
    try:
        _float32(value)
    except OverflowError:  # PARAM_SET carries a float32 (IEEE 754 binary32)
        raise UsageError(f"--set-param {text!r}: beyond the float32 a PARAM_SET carries "
                         f"(|value| <= {FLOAT32_MAX:.8g})") from None
    return name, value


def _run(args: argparse.Namespace) -> int:
    if not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise UsageError("--timeout must be > 0 (a finite number of seconds)")
    if not (args.duration >= 0 and math.isfinite(args.duration)):
        raise UsageError("--duration must be >= 0 (a finite number of seconds)")
    assignment = parse_assignment(args.set_param) if args.set_param else None
    conn = open_connection(args.url, load_monitor_key(args.key))
    try:
        return _serve(args, conn, assignment)
    except VehicleNotAuthentic as exc:
        print(f"hil monitor: {exc}", file=sys.stderr)
        return 1
    finally:
        conn.close()


def _serve(args: argparse.Namespace, conn: Any, assignment: tuple[str, float] | None) -> int:
    """The requested action on an open connection; its exit status."""
    if args.list_params:
        try:
            params = list_params(conn, args.timeout)
        except TimeoutError as exc:
            print(f"hil monitor: {exc} on {args.url}", file=sys.stderr)
            return 1
        for name, value, ptype in params:
            print(f"{name}={format_param_value(value, ptype)}")
        return 0
    if assignment is not None:
        try:
            result = set_param(conn, assignment[0], assignment[1], args.timeout)
        except TimeoutError as exc:
            print(f"hil monitor: {exc} on {args.url}", file=sys.stderr)
            return 1
        if not result.accepted:
            print(f"hil monitor: {result.message}", file=sys.stderr)
            return 1
        print(f"{result.name}={format_param_value(result.value, result.param_type)}")
        return 0
    if args.once:
        state = wait_snapshot(conn, args.timeout)
        if state is None:
            print(f"hil monitor: no HEARTBEAT and ATTITUDE on {args.url} within "
                  f"{args.timeout:g} s", file=sys.stderr)
            return 1
        print(format_screen(state.snapshot(time.monotonic())))
        return 0
    return run_live(conn, sys.stdout, sys.stdout.isatty(), args.duration)


def register(subparsers: Any) -> None:
    """Add ``hil monitor`` to the ``hil`` command line."""
    p = subparsers.add_parser(
        "monitor", help="watch MAVLink telemetry live; list or set parameters",
        description=("Watch a vehicle's MAVLink 2 telemetry (HEARTBEAT, ATTITUDE, SYS_STATUS, "
                     "NAMED_VALUE_FLOAT, STATUSTEXT, rates), or list / set its parameters."))
    p.add_argument("--url", default=DEFAULT_URL,
                   help=f"pymavlink connection string (default {DEFAULT_URL})")
    p.add_argument("--key", default=None, metavar="FILE",
                   help="sign what the monitor sends with this MAVLink 2 key (the vehicle's "
                        "--mavlink-key; default $HIL_MAVLINK_KEY_FILE), and show only what is "
                        "correctly signed with it (the rest is counted): needed to set "
                        "parameters on a vehicle that has a key")
    p.add_argument("--duration", type=float, default=0.0, metavar="S",
                   help="stop the live view after S seconds (0 = until Ctrl-C)")
    p.add_argument("--timeout", type=float, default=10.0, metavar="S",
                   help="give up after S seconds without an answer (--once, params); default 10")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--once", action="store_true",
                      help="print one snapshot after the first HEARTBEAT and ATTITUDE, then exit")
    what.add_argument("--list-params", action="store_true",
                      help="request the parameter list and print id=value lines")
    what.add_argument("--set-param", metavar="ID=VALUE",
                      help="set one parameter; print the value the vehicle holds, "
                           "exit 1 if refused")
    p.set_defaults(func=_run)
