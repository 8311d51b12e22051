"""The flight software's MAVLink 2 telemetry link.

:class:`TelemetryLink` sends the telemetry stream of DESIGN.md (HEARTBEAT, ATTITUDE,
SYS_STATUS, NAMED_VALUE_FLOAT, STATUSTEXT, SERVO_OUTPUT_RAW / ACTUATOR_OUTPUT_STATUS) over UDP,
serves the parameter protocol (:mod:`interfaces.mavlink.param_server`), answers COMMAND_LONG
and COMMAND_INT alike (the link's own requests, then a callback), and records everything sent
and received to a .tlog (:mod:`interfaces.mavlink.tlog`).

Authentication (MAVLink 2 signing, :mod:`interfaces.mavlink.signing`): without a key the link
is **unauthenticated**: anyone who can send it a datagram can set parameters and send commands.
With ``signing_key`` every packet sent is signed, and a received packet is handled only when
it is correctly signed with a fresh timestamp; unsigned ones are accepted only for the kinds in
:data:`UNSIGNED_READ_KINDS` and only when ``unsigned_reads`` is set. Every other packet is
dropped before any handler sees it, counted by reason (``refused`` in :meth:`counters`, total
``rx_refused``) and by sender address (``refused_by_source``, the 8 most recent senders),
and reported at most once per
second by one STATUSTEXT (WARNING) per sender, ``dropped N: REASON KIND SYS/COMP from
IP:PORT`` (its last drop; no ``from`` on a socket without sender addresses): ground stations
that share system/component ids (255/190 is MAVProxy's, QGroundControl's and ``hil
monitor``'s) can each tell their own drops from the others'. A udpin link learns a peer only from a decoded,
accepted packet (never from an undecodable datagram, nor from a refused packet), and keeps
unsigned readers (``unsigned_reads``) apart from the signed peers: an unsigned sender cannot
push the ground station out of the peer list. A packet carrying the vehicle's own system id is
dropped before anything else. The line: with a key, one correctly signed with our key is our
own packet reflected back (on a stream we never receive, it would otherwise authenticate; only
the key's holder can make it) and is counted in ``rx_own_system_id`` only; any other (unsigned,
wrongly signed: anyone can write a system id) is refused, counted and reported like any other
refusal. Without a key every such packet is counted in ``rx_own_system_id`` (nothing is
refused there). Neither is a ground station.

Work per :meth:`TelemetryLink.poll` is bounded by packets (:data:`MAX_PACKETS_PER_POLL`) and
bytes (:data:`MAX_BYTES_PER_POLL`) as well as datagrams, so a flood cannot stall the rate group
that polls; what is cut off unread is counted (``rx_unread_bytes``).

The .tlog is created mode 0600 (:mod:`interfaces.mavlink.tlog`) and records refused packets too
(the record of an attack), but a received SETUP_SIGNING is logged with its ``secret_key``
zeroed: it carries a key in clear.

Why not ``mavutil.mavlink_connection``: mavutil chooses MAVLink 1 or 2 from the process-wide
``MAVLINK20`` environment variable *when it is first imported* and switches dialect modules
globally when it meets a v2 packet. The flight side must not depend on import order, so the
link encodes with the generated MAVLink 2 dialect module ``pymavlink.dialects.v20.common``
directly (every packet starts with 0xFD) and owns its UDP socket: a few lines that also make
:meth:`TelemetryLink.from_socket_fd` trivial. Ground-side code that wants mavutil's
conveniences calls :func:`mavutil_v2` first.

Transports (URLs as in mavutil):

- ``udpout:HOST:PORT`` (default ``udpout:127.0.0.1:14550``): send to HOST:PORT from an
  ephemeral port; replies come back to that port.
- ``udpin:HOST:PORT``: bind HOST:PORT (without SO_REUSEADDR: no other socket, of any user, can
  bind it beside us, :func:`bind_udpin`) and send to every peer learned (up to 8; see above).
- :meth:`TelemetryLink.from_socket_fd`: an already-open datagram socket (UDP, or a Unix
  datagram socketpair), e.g. created outside a private network namespace and inherited.

Hot-path cost: every send method builds and packs one pymavlink message and does one
non-blocking ``sendto`` (tens of microseconds); none blocks, and none raises on a network
error (no listener, ICMP port unreachable, buffer full): errors are counted in ``tx_errors``.

Paced sends (realtime: ``sends_per_cycle`` > 0, which ``fsw.main`` sets in realtime mode): a
send method then only builds its message (a few microseconds) and queues it; :meth:`service`,
called once per fsw cycle after the cycle's CAN frames are out, packs and sends the oldest
``sends_per_cycle`` of them (more when more than :data:`MAX_BACKLOG` wait). So a telemetry
group's seven messages at 50 Hz (250 us in one cycle, measured in the cycle traces of
``bench/cycle_explain.py``) go out over the next seven cycles instead, after each cycle's ACK.
The messages are the same, field for field, in the same order with the same sequence numbers
(``tests/interfaces/realtime/test_paced_telemetry.py``); only the moment they leave changes (by at
most the backlog, a few ms), and with it the tlog's wall-clock stamps. Lockstep (0, the
default) sends at once: its tlog stamps are the simulated clock.

Mode encoding in HEARTBEAT (documented contract for ground tools):

- ``base_mode`` = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, plus MAV_MODE_FLAG_SAFETY_ARMED when armed.
- ``custom_mode`` = index of the app's mode name in the ``modes`` sequence given at
  construction; a name not in it is appended on first use (so the number is stable for a run).
- ``system_status`` = MAV_STATE_CRITICAL in failsafe, else MAV_STATE_ACTIVE when armed, else
  MAV_STATE_STANDBY (the PX4 convention).
- On every mode change the link sends STATUSTEXT (INFO) ``mode NAME (custom_mode N)`` so a
  ground station can name the number; a ground station that came up later sends COMMAND_LONG
  MAV_CMD_REQUEST_MESSAGE(param1=0, HEARTBEAT) and gets the HEARTBEAT and that STATUSTEXT
  again (``hil monitor`` does); entering and leaving failsafe sends STATUSTEXT
  ``failsafe`` (CRITICAL) / ``failsafe cleared`` (NOTICE).
"""

from __future__ import annotations

import errno
import math
import socket
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.mavutil2 import mavutil_v2  # noqa: F401  (ground-side helper, re-exported)
from interfaces.mavlink import signing as sig
from interfaces.mavlink.param_server import ParamServer, ParamTable, mavlink_name
from interfaces.mavlink.tlog import ClockUs, TlogWriter

DEFAULT_URL = "udpout:127.0.0.1:14550"
NAMED_VALUE_MAX_LEN = 10
"""NAMED_VALUE_FLOAT.name is char[10]."""
STATUSTEXT_CHUNK = 50
"""STATUSTEXT.text is char[50]: longer texts are split into chunks of 50 bytes."""
STATUSTEXT_MAX_CHUNKS = 8
"""Texts longer than 8 chunks (400 bytes) are truncated."""
MAX_UDP_PEERS = 8
MAX_DATAGRAMS_PER_POLL = 256
"""[C] chosen: one :meth:`TelemetryLink.poll` reads at most 256 datagrams. A datagram without a
MAVLink marker byte (0xFD, 0xFE) anywhere is junk dropped whole (``rx_bad``) for the cost of
its ``recvfrom`` and a ``bytes.find``: it takes no packet slot and none of the byte bound, so a
trickle of tiny junk datagrams no longer uses up a poll (review 14c: 65 one-byte datagrams a
second did, at the 1 Hz poll). 256 junk datagrams cost ~0.5 ms (``TelemetryLink.poll`` timed in
``tests/interfaces/test_mavlink_junk_drain.py``); the fsw polls every telemetry cycle, so a
ground station is locked out only by more than 256 x TLM_HZ (2,560 at 10 Hz) datagrams a
second, which fill the socket's receive queue (~270 small datagrams in Linux's default 208 kB)
anyway: that is a flood, and a flood still delays or drops the station's packets."""
MAX_PACKETS_PER_POLL = 64
"""[C] chosen: one :meth:`TelemetryLink.poll` parses at most 64 packets (BAD_DATA fragments
not counted: junk is bounded by bytes); what is left of a datagram then is not parsed, and
counted (``rx_unread_bytes``).
Ground stations send a few packets a second; a flood packed in 65 kB datagrams (3,095
HEARTBEATs each) would otherwise be parsed whole in the heartbeat group (135 ms measured,
``tests/interfaces/test_review14b_flood_poll.py``)."""
MAX_BYTES_PER_POLL = 8192
"""[C] chosen: one poll hands at most 8 kB to the parser (64 packets of 128 bytes; a signed
PARAM_SET is 48); the rest of a bigger datagram is counted in ``rx_unread_bytes``, not parsed.
pymavlink skips garbage byte by byte in Python (~0.14 us a byte measured here): 8 kB of it cost
1-3 ms."""
DROP_REPORT_PERIOD_S = 1.0
"""At most one STATUSTEXT about dropped (unauthenticated) packets per sender per second."""
REALTIME_SENDS_PER_CYCLE = 1
"""[C] chosen: a realtime fsw's link sends one message per 1 kHz cycle (~30 us): 1,000 a second,
three times rv_roll's stream at its highest rate (7 messages at TLM_HZ 100 = 700/s, plus 1 Hz)."""
MAX_BACKLOG = 32
"""[C] chosen: a paced link (``sends_per_cycle``) never holds more than this many messages after
:meth:`TelemetryLink.service`: beyond it the oldest go out at once (none is dropped). 32 is
four cycles of an app's telemetry group (7-8 messages) with room for a parameter-list burst;
at one message a cycle the backlog is sent within 32 ms."""
MAX_DROP_SOURCES = 8
"""[C] chosen: drops are counted and reported by address for the 8 senders refused most
recently (as many as :data:`MAX_UDP_PEERS`; least recently refused evicted, its count moved to
``other``, reported with no address), so a flood from many ports cannot grow the tables or the
reports, and a new sender is still named (review 14c)."""
OTHER_SOURCE = "other"
UNSIGNED_READ_KINDS = frozenset({"PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "HEARTBEAT"})
"""With a key and ``unsigned_reads``, the only messages accepted unsigned: parameter reads and
a ground station's HEARTBEAT. Everything else (PARAM_SET, COMMAND_LONG, COMMAND_INT, any
message a later handler may act on) must be signed: an allow-list, so a new handler is
protected by default."""

SETUP_SIGNING_REFUSAL = "SETUP_SIGNING ignored: key comes from key file"
"""The WARNING STATUSTEXT answering a SETUP_SIGNING that reached the link (with a key: signed
with it; without a key: any): the key is provisioned out of band (``hil keygen``,
``--mavlink-key``), never over the link, which would carry it in plain text; with a key an
unsigned or wrongly signed SETUP_SIGNING is dropped like any other packet."""

DEFAULT_SENSORS_PRESENT = (
    mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink2.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mavlink2.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mavlink2.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
)
"""SYS_STATUS bits by default: the rate gyro, the rate and attitude loops, the actuators."""
DEFAULT_SENSORS_MONITORED = mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO
"""SYS_STATUS bits cleared from ``health`` when ``sensors_health_ok`` is False."""

CommandResult = int | tuple[int, str] | None
CommandHandler = Callable[[int, tuple[float, ...]], CommandResult]
"""``on_command(command, (param1..param7)) -> MAV_RESULT`` (or ``(MAV_RESULT, reason)``, or
None for "not mine": answered MAV_RESULT_UNSUPPORTED)."""

_ACCEPTING = (mavlink2.MAV_RESULT_ACCEPTED, mavlink2.MAV_RESULT_IN_PROGRESS)


def _clamp(value: int, lo: int, hi: int) -> int:
    value = int(value)
    return lo if value < lo else hi if value > hi else value


def _ascii(text: str) -> bytes:
    return str(text).encode("ascii", errors="replace")


def check_named_value_name(name: str) -> bytes:
    """Return ``name`` as NAMED_VALUE_FLOAT name bytes; ValueError if > 10 chars, empty or not
    ASCII (names are refused, never truncated: two truncated names could collide)."""
    return mavlink_name(name, NAMED_VALUE_MAX_LEN, "NAMED_VALUE_FLOAT name")


def statustext_chunks(text: str) -> list[bytes]:
    """Split ``text`` (ASCII, others replaced by '?') into the STATUSTEXT text fields to send.

    One field when it fits in 50 bytes; otherwise 50-byte chunks, plus an empty chunk when the
    length is an exact multiple of 50, because the MAVLink spec marks the last chunk by a NUL
    in its text. At most :data:`STATUSTEXT_MAX_CHUNKS` chunks (longer text is truncated).
    """
    raw = _ascii(text)[: STATUSTEXT_CHUNK * STATUSTEXT_MAX_CHUNKS]
    if len(raw) <= STATUSTEXT_CHUNK:
        return [raw]
    chunks = [raw[i:i + STATUSTEXT_CHUNK] for i in range(0, len(raw), STATUSTEXT_CHUNK)]
    if len(chunks[-1]) == STATUSTEXT_CHUNK and len(chunks) < STATUSTEXT_MAX_CHUNKS:
        chunks.append(b"")
    return chunks


_SETUP_SIGNING_KEY_AT = 10
"""SETUP_SIGNING's payload: initial_timestamp (8 bytes), target system and component, then
``secret_key[32]`` from byte 10 (the dialect's wire order)."""


def _loggable(msg: Any) -> bytes:
    """The bytes of a received ``msg`` to write to the tlog: the packet as it came, except a
    SETUP_SIGNING's ``secret_key``, zeroed (its CRC made again; a signature then no longer
    verifies): a key in clear is kept out of every file."""
    buf = msg.get_msgbuf()
    if msg.get_type() != "SETUP_SIGNING":
        return buf
    header = mavlink2.HEADER_LEN_V2 if buf[0] == mavlink2.PROTOCOL_MARKER_V2 else mavlink2.HEADER_LEN_V1
    end = header + buf[1]
    out = bytearray(buf)
    start = header + _SETUP_SIGNING_KEY_AT
    if end > start:
        out[start:end] = bytes(end - start)
    crc = mavlink2.x25crc(out[1:end])
    crc.accumulate(bytes((msg.crc_extra,)))
    out[end:end + 2] = crc.crc.to_bytes(2, "little")
    return bytes(out)


def reset_parser(mav: Any) -> None:
    """Forget what a pymavlink parser ``mav`` holds of a packet not yet complete. Datagrams
    carry whole packets: called after each one, so a truncated packet never swallows the next
    datagram (perhaps from another sender)."""
    mav.buf = bytearray()
    mav.buf_index = 0
    mav.expected_length = mavlink2.HEADER_LEN_V1 + 2


def _first_marker(data: bytes) -> int:
    """Index of the first MAVLink start byte (0xFD for v2, 0xFE for v1) in ``data``, -1 if none."""
    v2 = data.find(0xFD)
    v1 = data.find(0xFE)
    if v2 < 0 or 0 <= v1 < v2:
        return v1
    return v2


def _source_name(addr: Any) -> str:
    """A datagram sender's address as named in drop reports: ``IP:PORT`` for UDP, the path
    of a named Unix socket, "" when the socket gives none (a socketpair)."""
    if isinstance(addr, tuple) and len(addr) >= 2:
        return f"{addr[0]}:{addr[1]}"
    if isinstance(addr, bytes):
        addr = addr.decode("utf-8", "replace")
    return str(addr) if addr else ""


def _parse_udp_url(url: str) -> tuple[str, str, int]:
    kind, sep, rest = str(url).partition(":")
    host, sep2, port_s = rest.rpartition(":")
    if not sep or not sep2 or kind not in ("udpout", "udpin", "udp") or not host:
        raise ValueError(f"telemetry URL {url!r}: expected udpout:HOST:PORT or udpin:HOST:PORT")
    try:
        port = int(port_s)
    except ValueError:
        raise ValueError(f"telemetry URL {url!r}: port {port_s!r} is not a number") from None
    if not 0 <= port <= 65535:
        raise ValueError(f"telemetry URL {url!r}: port {port} out of range")
    return ("udpin" if kind == "udp" else kind), host, port


def check_url(url: str) -> str | None:
    """Why ``url`` cannot be a telemetry destination, in one line, or None when it can.

    Accepted: ``none``, or ``udpout:HOST:PORT``, ``udpin:HOST:PORT``, ``udp:HOST:PORT`` (as
    udpin, mavutil's meaning) with HOST a numeric IPv4 address or ``localhost`` (no name is
    looked up: the bench makes no DNS traffic) and PORT 1-65535 (0 for udpin: any port).
    mavutil's other forms (``tcp:``, ``tcpin:``, serial devices) are not served by this link.
    """
    if url == "none":
        return None
    try:
        kind, host, port = _parse_udp_url(url)
    except ValueError as exc:
        return str(exc) + " (or none)"
    if host != "localhost":
        try:
            socket.inet_pton(socket.AF_INET, host)
        except OSError:
            return f"telemetry URL {url!r}: host {host!r} is not a numeric IPv4 address or localhost"
    if port == 0 and kind == "udpout":
        return f"telemetry URL {url!r}: udpout needs a destination port 1-65535"
    return None


def connected_udpout_socket(url: str) -> socket.socket:
    """A UDP socket connected to the ``udpout:HOST:PORT`` destination of ``url`` (for handing
    to a process that cannot reach that address itself, e.g. inside a private network
    namespace: see ``TelemetryLink.from_socket_fd``). ValueError for any other URL."""
    kind, host, port = _parse_udp_url(url)
    if kind != "udpout":
        raise ValueError(f"telemetry URL {url!r}: only udpout:HOST:PORT can be handed over")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.connect((host, port))
    except OSError as exc:
        sock.close()
        raise ValueError(f"telemetry URL {url!r}: {exc}") from None
    return sock


def bind_udpin(address: str) -> socket.socket:
    """A non-blocking UDP socket bound to ``HOST:PORT`` *without* SO_REUSEADDR (OSError, e.g.
    EADDRINUSE, when the port is taken). With SO_REUSEADDR on both sockets, Linux lets any
    local user bind the same address later, and unicast datagrams then go to the socket bound
    last: the other user would take every packet meant for us. UDP has no TIME_WAIT, so a
    restarted process still binds its port at once without it."""
    host, _, port = address.rpartition(":")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, int(port)))
    except (OSError, ValueError):
        sock.close()
        raise
    sock.setblocking(False)
    return sock


class TelemetryLink:
    """One MAVLink 2 endpoint of the flight software (see the module docstring).

    Parameters:

    - ``url``: ``udpout:HOST:PORT`` or ``udpin:HOST:PORT`` (ignored when ``sock`` is given).
    - ``tlog_path``: when set, every packet sent and received is appended to this .tlog.
    - ``system_id``, ``component_id``: this vehicle's MAVLink ids.
    - ``mav_type``: HEARTBEAT.type (MAV_TYPE_GENERIC by default).
    - ``modes``: the app's mode names, in custom_mode order.
    - ``params``: a :class:`ParamTable` to serve, or None (PARAM_* requests are then ignored).
    - ``on_command``: a :data:`CommandHandler` for COMMAND_LONG and COMMAND_INT (whose int32
      x, y come as param5, param6), or None (all unsupported).
    - ``tlog_clock_us``: stamp clock for the tlog (integer us since the epoch; default wall
      clock); change it later with :meth:`set_tlog_clock`.
    - ``sensors_present``, ``sensors_monitored``: SYS_STATUS bitmasks (MAV_SYS_STATUS_SENSOR_*).
    - ``sock``, ``remote``: an open datagram socket to use instead of ``url`` (the link owns
      and closes it) and, if that socket is not connected, the ``(host, port)`` to send to.
    - ``signing_key``: a 32-byte MAVLink 2 secret key, or None (unauthenticated link); see the
      module docstring. ``signing_link_id``: the link id in our signatures (0-255).
      ``unsigned_reads``: with a key, still accept :data:`UNSIGNED_READ_KINDS` unsigned.
      ``signing_clock_s``: Unix-seconds clock of the signing timestamps (wall clock).
    - ``sends_per_cycle``: 0 (send at once), or the messages :meth:`service` sends per call
      (paced sends, see the module docstring).

    Counters (ints, e.g. for SYS_STATUS.errors_comm): ``tx_packets``, ``tx_errors``,
    ``rx_packets``, ``rx_bad`` (undecodable input), ``rx_errors`` (socket errors),
    ``rx_refused`` (with a key: decoded but not authentic or not fresh; by reason in
    ``refused_by_reason``), ``rx_own_system_id`` (decoded packets carrying our own system id,
    dropped), ``rx_unread_bytes`` (bytes of datagrams left unparsed by the per-poll bounds),
    ``handler_errors`` (an exception raised while handling a good message, its text in
    ``last_handler_error``); all of them, with the tlog's, in :meth:`counters`.
    """

    def __init__(self, url: str | None = DEFAULT_URL, tlog_path: str | None = None,
                 system_id: int = 1, component_id: int = 1, *,
                 mav_type: int = mavlink2.MAV_TYPE_GENERIC,
                 modes: Sequence[str] = (),
                 params: ParamTable | None = None,
                 on_command: CommandHandler | None = None,
                 tlog_clock_us: ClockUs | None = None,
                 sensors_present: int = DEFAULT_SENSORS_PRESENT,
                 sensors_monitored: int = DEFAULT_SENSORS_MONITORED,
                 sock: socket.socket | None = None,
                 remote: tuple[str, int] | None = None,
                 signing_key: bytes | None = None,
                 signing_link_id: int = 0,
                 unsigned_reads: bool = False,
                 signing_clock_s: Callable[[], float] = time.time,
                 sends_per_cycle: int = 0) -> None:
        if not (1 <= system_id <= 255 and 0 <= component_id <= 255):
            raise ValueError(f"bad MAVLink ids system={system_id} component={component_id}")
        if not 0 <= signing_link_id <= 255:
            raise ValueError(f"bad MAVLink signing link id {signing_link_id}")
        self.verifier = sig.Verifier(signing_key, signing_clock_s) if signing_key is not None else None
        self.system_id = int(system_id)
        self.component_id = int(component_id)
        self.mav_type = int(mav_type)
        self._dest: tuple[str, int] | None = None
        self._connected = False
        self._server = False
        self._peers: list[Any] = []
        self._signed_peers: set[Any] = set()
        if sock is None:
            kind, host, port = _parse_udp_url(url or DEFAULT_URL)
            if kind == "udpin":
                sock = bind_udpin(f"{host}:{port}")
                self._server = True
            else:
                sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                try:
                    self._dest = (socket.gethostbyname(host), port)
                except OSError:
                    sock.close()
                    raise
            self.url = url or DEFAULT_URL
        else:
            if sock.type != socket.SOCK_DGRAM:
                sock.close()
                raise ValueError("TelemetryLink needs a datagram (SOCK_DGRAM) socket")
            self.url = f"fd:{sock.fileno()}"
            if remote is not None:
                self._dest = (str(remote[0]), int(remote[1]))
            else:
                try:
                    peer = sock.getpeername()
                    self._connected = peer not in (None, "", b"")
                    if not self._connected and sock.family == socket.AF_UNIX:
                        self._connected = True  # socketpair ends have an unnamed peer
                except OSError:
                    self._server = True  # unconnected, no remote: answer whoever writes
        sock.setblocking(False)
        self._sock = sock

        self.tx_packets = 0
        self.tx_errors = 0
        self.rx_packets = 0
        self.rx_bad = 0
        self.rx_errors = 0
        self.rx_own_system_id = 0
        self.rx_unread_bytes = 0
        self.unsigned_list_restarts_ignored = 0
        self.handler_errors = 0
        self.last_handler_error: str | None = None
        self.last_tx_error = 0

        self.tlog: TlogWriter | None = (
            TlogWriter(tlog_path, tlog_clock_us) if tlog_path is not None else None)

        # The encoder/decoder: the generated MAVLink 2 dialect, writing through self.write.
        self.mav = mavlink2.MAVLink(self, srcSystem=self.system_id, srcComponent=self.component_id)
        if sends_per_cycle < 0:
            raise ValueError(f"sends_per_cycle {sends_per_cycle}: must be >= 0")
        self.sends_per_cycle = int(sends_per_cycle)
        self._pending: deque = deque()
        self._wire_send = self.mav.send  # packs (sequence number, signature) and writes
        if self.sends_per_cycle:
            self.mav.send = self._queue  # every *_send of the dialect only queues its message
        # The receive parser holds no key: pymavlink's own check would record a forged packet's
        # timestamp before checking its signature (see interfaces.mavlink.signing).
        self._rx = mavlink2.MAVLink(None, srcSystem=self.system_id, srcComponent=self.component_id)
        self._rx.robust_parsing = True
        self.unsigned_reads = bool(unsigned_reads)
        self.rx_refused = 0
        self.refused_by_reason = dict.fromkeys(sig.REASONS[1:], 0)
        self.refused_by_source: dict[str, int] = {}
        self._drops_unreported: dict[str, list] = {}  # source -> [count, last drop's text]
        self._last_drop_report = -math.inf
        if self.verifier is not None:
            signer = self.mav.signing
            signer.secret_key = self.verifier.key
            signer.link_id = int(signing_link_id)
            signer.sign_outgoing = True
            self.verifier.sync_clock(signer)

        self._modes: dict[str, int] = {}
        for name in modes:
            self._mode_number(name)
        self._last_mode: str | None = None
        self._last_mode_sent: str | None = None
        self._last_failsafe = False
        self._last_armed = False
        self._named: dict[str, bytes] = {}
        self._statustext_id = 0
        self._sensors_present = int(sensors_present)
        self._sensors_monitored = int(sensors_monitored)
        self._servo = [0] * 16
        self.on_command = on_command
        self.params: ParamServer | None = ParamServer(params, self) if params is not None else None

    # -- construction ---------------------------------------------------------------------

    @classmethod
    def from_socket_fd(cls, fd: int, remote: tuple[str, int] | None = None,
                       **kwargs: Any) -> TelemetryLink:
        """A link over an already-open datagram socket given by its file descriptor.

        The link takes ownership of ``fd`` (it is closed by :meth:`close`). If the socket is
        connected (``connect()`` called, or one end of a ``socketpair``), packets go to its peer;
        otherwise to ``remote`` if given, else back to every peer heard from. Other keyword
        arguments are those of :class:`TelemetryLink`.
        """
        return cls(url=None, sock=socket.socket(fileno=fd), remote=remote, **kwargs)

    def fileno(self) -> int:
        """The socket's file descriptor (for ``select``)."""
        return self._sock.fileno()

    @property
    def local_address(self) -> Any:
        """The socket's own address (e.g. ``('127.0.0.1', port)``)."""
        return self._sock.getsockname()

    @property
    def peers(self) -> tuple:
        """The addresses a udpin link sends to, oldest learned first (a copy)."""
        return tuple(self._peers)

    def set_tlog_clock(self, clock_us: ClockUs | None) -> None:
        """Stamp tlog records with ``clock_us()`` (integer us since the epoch); None = wall."""
        if self.tlog is not None:
            self.tlog.set_clock(clock_us)

    def flush(self) -> None:
        """Push the tlog's buffered records to the operating system (the flight software's
        node calls this every 100 ms of simulated time)."""
        if self.tlog is not None:
            self.tlog.flush()

    def counters(self) -> dict:
        """Every counter of the link and its tlog (for the run's ``fsw_stats.json``)."""
        return {"tx_packets": self.tx_packets, "tx_errors": self.tx_errors,
                "last_tx_errno": self.last_tx_error, "rx_packets": self.rx_packets,
                "rx_bad": self.rx_bad, "rx_errors": self.rx_errors,
                "rx_own_system_id": self.rx_own_system_id, "rx_unread_bytes": self.rx_unread_bytes,
                "unsigned_list_restarts_ignored": self.unsigned_list_restarts_ignored,
                "signed": self.verifier is not None, "rx_refused": self.rx_refused,
                "refused": dict(self.refused_by_reason),
                "refused_by_source": dict(self.refused_by_source),
                "handler_errors": self.handler_errors, "last_handler_error": self.last_handler_error,
                "tlog_records": self.tlog.records if self.tlog is not None else None,
                "tlog_errors": self.tlog.errors if self.tlog is not None else None}

    def _handler_failed(self, exc: BaseException) -> None:
        self.handler_errors += 1
        self.last_handler_error = f"{type(exc).__name__}: {exc}"[:200]

    def _queue(self, mavmsg: Any, force_mavlink1: bool = False) -> None:
        self._pending.append(mavmsg)

    @property
    def pending(self) -> int:
        """Messages queued by a paced link, not sent yet."""
        return len(self._pending)

    def service(self) -> int:
        """Paced link, once per fsw cycle: pack and send the oldest ``sends_per_cycle`` queued
        messages, or as many as leave :data:`MAX_BACKLOG`; returns how many were sent."""
        pending = self._pending
        n = len(pending) - MAX_BACKLOG
        if n < self.sends_per_cycle:
            n = self.sends_per_cycle
        sent = 0
        while pending and sent < n:
            self._wire_send(pending.popleft())
            sent += 1
        return sent

    def close(self) -> None:
        """Send what a paced link still holds, then close the socket and the tlog."""
        while self._pending:
            self._wire_send(self._pending.popleft())
        try:
            self._sock.close()
        finally:
            if self.tlog is not None:
                self.tlog.close()

    def __enter__(self) -> TelemetryLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the wire -------------------------------------------------------------------------

    def write(self, buf: bytes) -> None:
        """Send one packed MAVLink packet (called by pymavlink's ``MAVLink.send``); log it.

        Never raises on a network error: counts it in ``tx_errors`` (``last_tx_error`` holds
        the errno), e.g. ECONNREFUSED when nobody listens on a connected socket.
        """
        if self.tlog is not None:
            self.tlog.write(buf)
        self.tx_packets += 1
        sock = self._sock
        try:
            if self._dest is not None:
                sock.sendto(buf, self._dest)
            elif self._connected:
                sock.send(buf)
            else:
                for peer in self._peers:
                    sock.sendto(buf, peer)
        except OSError as exc:
            self.tx_errors += 1
            self.last_tx_error = exc.errno or 0

    def poll(self, max_datagrams: int = MAX_DATAGRAMS_PER_POLL,
             max_packets: int = MAX_PACKETS_PER_POLL, max_bytes: int = MAX_BYTES_PER_POLL) -> int:
        """Read what has arrived, without blocking, and answer it; return messages handled.

        PARAM_* go to the parameter server, COMMAND_LONG and COMMAND_INT to ``on_command``
        (answered with COMMAND_ACK), SETUP_SIGNING gets :data:`SETUP_SIGNING_REFUSAL`; other
        messages are only logged and counted. Also streams pending
        PARAM_VALUE of a list request. Malformed input, socket errors and exceptions of a
        handler are counted (the last handler exception kept as text), never raised. At most
        ``max_datagrams`` datagrams, ``max_packets`` parsed packets and ``max_bytes`` bytes
        parsed per call; the unparsed rest of a datagram cut by those bounds is counted in
        ``rx_unread_bytes``, datagrams not yet read wait in the socket for the next call.
        """
        handled = 0
        packets = max_packets
        room = max_bytes
        sock = self._sock
        mav = self._rx
        for _ in range(max_datagrams):
            if packets <= 0 or room <= 0:
                break
            try:
                data, addr = sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK):
                    break
                self.rx_errors += 1  # e.g. ECONNREFUSED reported by ICMP
                continue
            start = _first_marker(data)
            if start < 0:  # junk: nothing in it could start a packet
                self.rx_bad += 1
                continue
            if start:  # skip the junk before the first marker at C speed (one BAD_DATA run)
                self.rx_bad += 1
                data = data[start:]
            cut = len(data) > room
            if cut:
                self.rx_unread_bytes += len(data) - room
                data = data[:room]
            room -= len(data)
            try:
                msg = mav.parse_char(data)
                while msg is not None:
                    if msg.get_type() == "BAD_DATA":
                        self.rx_bad += 1  # bounded by the bytes, takes no packet slot
                    else:
                        packets -= 1
                        handled += self._receive(msg, addr)
                    if packets <= 0:
                        break
                    msg = mav.parse_char(b"")
            except Exception:  # pymavlink raising on garbage must not reach the rate group
                self.rx_bad += 1
            left = mav.buf_len()
            if left:
                if packets <= 0 or cut:  # cut off by a bound, not malformed
                    self.rx_unread_bytes += left
                else:
                    self.rx_bad += 1
                reset_parser(mav)
        if self.verifier is not None:
            self._report_drops()
            self.verifier.sync_clock(self.mav.signing)
        if self.params is not None and self.params.pending:
            self.params.service()
        return handled

    def _receive(self, msg: Any, addr: Any) -> int:
        """Count, log, check and handle one decoded message from ``addr``; 1 if handled."""
        self.rx_packets += 1
        if self.tlog is not None:
            self.tlog.write(_loggable(msg))
        if msg.get_srcSystem() == self.system_id:
            if self.verifier is not None and not self.verifier.signature_ok(msg.get_msgbuf()):
                # not signed with our key: no reflection of ours, a refusal like any other
                self._refuse(msg, addr, self.verifier.check(msg.get_msgbuf()))
            else:
                self.rx_own_system_id += 1  # our own packet reflected, or a keyless vehicle with our id
            return 0
        verdict = sig.OK
        if self.verifier is not None:
            verdict = self._authentic(msg, addr)
            if verdict is None:
                return 0
        self._learn_peer(addr, signed=verdict == sig.OK)
        if verdict == sig.UNSIGNED and msg.get_type() == "PARAM_REQUEST_LIST" \
                and self.params is not None and self.params.pending:
            # an unsigned reader must not restart (and so starve) a list being streamed
            self.unsigned_list_restarts_ignored += 1
            return 0
        try:
            self._dispatch(msg)
        except Exception as exc:
            self._handler_failed(exc)
        return 1

    def _learn_peer(self, addr: Any, signed: bool = True) -> None:
        """A udpin link sends to the peers it heard from: up to :data:`MAX_UDP_PEERS` signed
        ones (correctly signed packets) and, with ``unsigned_reads``, as many unsigned readers
        besides, kept apart: an unsigned sender never evicts a signed ground station."""
        if not (self._server and addr) or addr in self._peers:
            return
        group = [p for p in self._peers if (p in self._signed_peers) == signed]
        if len(group) >= MAX_UDP_PEERS:
            self._peers.remove(group[0])
            self._signed_peers.discard(group[0])
        self._peers.append(addr)
        if signed:
            self._signed_peers.add(addr)

    def _authentic(self, msg: Any, addr: Any) -> int | None:
        """With a key: the verdict (``sig.OK``, or ``sig.UNSIGNED`` for an unsigned read that
        ``unsigned_reads`` lets through) when ``msg`` (from ``addr``) may be handled, else None
        after counting and remembering the drop."""
        verdict = self.verifier.check(msg.get_msgbuf())
        if verdict == sig.OK:
            return verdict
        kind = msg.get_type()
        if verdict == sig.UNSIGNED and self.unsigned_reads and kind in UNSIGNED_READ_KINDS:
            return verdict
        self._refuse(msg, addr, verdict)
        return None

    def _refuse(self, msg: Any, addr: Any, verdict: int) -> None:
        """Count the drop of ``msg`` from ``addr`` (``verdict``: why) and queue its report.

        ``refused_by_source`` names the :data:`MAX_DROP_SOURCES` senders refused most recently
        (least recently refused evicted, its count and unreported drops moved to ``other``), so
        a new sender is always named however many came before."""
        reason = sig.REASONS[verdict]
        self.rx_refused += 1
        self.refused_by_reason[reason] += 1
        source = _source_name(addr)
        by_source = self.refused_by_source
        count = by_source.pop(source, 0) + 1
        if source not in ("", OTHER_SOURCE) and sum(
                s not in ("", OTHER_SOURCE) for s in by_source) >= MAX_DROP_SOURCES:
            self._evict_drop_source()
        by_source[source] = count  # the most recent last
        text = f"{reason.replace('_', ' ')} {msg.get_type()} {msg.get_srcSystem()}/{msg.get_srcComponent()}"
        pending = self._drops_unreported.get(source)
        if pending is None:
            self._drops_unreported[source] = [1, text]
        else:
            pending[0] += 1
            pending[1] = text

    def _evict_drop_source(self) -> None:
        by_source = self.refused_by_source
        oldest = next(s for s in by_source if s not in ("", OTHER_SOURCE))
        by_source[OTHER_SOURCE] = by_source.get(OTHER_SOURCE, 0) + by_source.pop(oldest)
        pending = self._drops_unreported.pop(oldest, None)
        if pending is not None:
            other = self._drops_unreported.setdefault(OTHER_SOURCE, [0, pending[1]])
            other[0] += pending[0]

    def _report_drops(self) -> None:
        if not self._drops_unreported:
            return
        now = self.verifier.clock_s()
        if 0.0 <= now - self._last_drop_report < DROP_REPORT_PERIOD_S:
            return  # (a clock stepped backwards reports at once)
        self._last_drop_report = now
        pending, self._drops_unreported = self._drops_unreported, {}
        for source, (n, text) in pending.items():
            sender = f" from {source}" if source not in ("", OTHER_SOURCE) else ""
            self.statustext(mavlink2.MAV_SEVERITY_WARNING, f"dropped {n}: {text}{sender}")

    def _for_me(self, target_system: int, target_component: int) -> bool:
        return (target_system in (0, self.system_id)
                and target_component in (0, self.component_id))

    def _dispatch(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind in ("PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET"):
            if self.params is not None and self._for_me(msg.target_system, msg.target_component):
                self.params.handle(msg)
        elif kind == "COMMAND_LONG":
            if self._for_me(msg.target_system, msg.target_component):
                self._handle_command(msg, (msg.param1, msg.param2, msg.param3, msg.param4,
                                           msg.param5, msg.param6, msg.param7))
        elif kind == "COMMAND_INT":
            if self._for_me(msg.target_system, msg.target_component):
                # param5/param6 travel as int32 x/y (the spec's scaled positions); no command
                # served here reads them, and on_command gets them as they came, as floats
                self._handle_command(msg, (msg.param1, msg.param2, msg.param3, msg.param4,
                                           float(msg.x), float(msg.y), msg.z))
        elif kind == "SETUP_SIGNING":
            if self._for_me(msg.target_system, msg.target_component):
                self.statustext(mavlink2.MAV_SEVERITY_WARNING, SETUP_SIGNING_REFUSAL)

    def _handle_command(self, msg: Any, args: tuple[float, ...]) -> None:
        """Serve COMMAND_LONG or COMMAND_INT ``msg`` (``args``: its param1..param7); answer
        COMMAND_ACK, and a WARNING STATUSTEXT when the command is not accepted."""
        cmd = int(msg.command)
        reason = ""
        if cmd == mavlink2.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or (
                cmd == mavlink2.MAV_CMD_REQUEST_MESSAGE
                and args[0] == mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION):  # a float: NaN is no id
            self._ack(msg, cmd, mavlink2.MAV_RESULT_ACCEPTED)
            self.autopilot_version()
            return
        if cmd == mavlink2.MAV_CMD_REQUEST_MESSAGE and args[0] == \
                mavlink2.MAVLINK_MSG_ID_HEARTBEAT and self._last_mode is not None:
            # A ground station that came up late asks for the mode name of the custom_mode.
            self._ack(msg, cmd, mavlink2.MAV_RESULT_ACCEPTED)
            self._last_mode_sent = None
            self.heartbeat(self._last_mode, self._last_armed, self._last_failsafe)
            return
        result: CommandResult = None
        if self.on_command is not None:
            try:
                result = self.on_command(cmd, args)
            except Exception as exc:
                self._handler_failed(exc)
                result, reason = mavlink2.MAV_RESULT_FAILED, str(exc) or type(exc).__name__
        if isinstance(result, tuple):
            result, reason = int(result[0]), str(result[1])
        if result is None:
            result = mavlink2.MAV_RESULT_UNSUPPORTED
        self._ack(msg, cmd, int(result))
        if result not in _ACCEPTING:
            entry = mavlink2.enums["MAV_CMD"].get(cmd)
            name = entry.name.removeprefix("MAV_CMD_") if entry is not None else str(cmd)
            res = mavlink2.enums["MAV_RESULT"].get(int(result))
            why = reason or (res.name.removeprefix("MAV_RESULT_").lower() if res else str(result))
            self.statustext(mavlink2.MAV_SEVERITY_WARNING, f"refused {name}: {why}")

    def _ack(self, msg: Any, cmd: int, result: int) -> None:
        self.mav.command_ack_send(cmd, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    # -- telemetry ------------------------------------------------------------------------

    def _mode_number(self, name: str) -> int:
        number = self._modes.get(name)
        if number is None:
            number = len(self._modes)
            self._modes[name] = number
        return number

    @property
    def modes(self) -> dict[str, int]:
        """Mode name -> custom_mode number, as sent so far (a copy)."""
        return dict(self._modes)

    def heartbeat(self, mode_name: str, armed: bool, failsafe: bool) -> None:
        """Send HEARTBEAT (call at 1 Hz); see the module docstring for the mode encoding.

        A change of mode or of failsafe also sends a STATUSTEXT.
        """
        custom = self._modes.get(mode_name)
        if custom is None:
            custom = self._mode_number(mode_name)
        base = mavlink2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if armed:
            base |= mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
        if failsafe:
            status = mavlink2.MAV_STATE_CRITICAL
        elif armed:
            status = mavlink2.MAV_STATE_ACTIVE
        else:
            status = mavlink2.MAV_STATE_STANDBY
        self.mav.heartbeat_send(self.mav_type, mavlink2.MAV_AUTOPILOT_GENERIC, base, custom,
                                status)
        self._last_mode = mode_name
        self._last_armed = bool(armed)
        if mode_name != self._last_mode_sent:
            self._last_mode_sent = mode_name
            self._send_mode_text(mode_name)
        if bool(failsafe) != self._last_failsafe:
            self._last_failsafe = bool(failsafe)
            if failsafe:
                self.statustext(mavlink2.MAV_SEVERITY_CRITICAL, "failsafe")
            else:
                self.statustext(mavlink2.MAV_SEVERITY_NOTICE, "failsafe cleared")

    def _send_mode_text(self, mode_name: str) -> None:
        self.statustext(mavlink2.MAV_SEVERITY_INFO,
                        f"mode {mode_name} (custom_mode {self._modes[mode_name]})")

    def attitude(self, time_boot_ms: int, roll: float, pitch: float, yaw: float,
                 rollspeed: float, pitchspeed: float, yawspeed: float) -> None:
        """Send ATTITUDE: angles in rad, rates in rad/s, ``time_boot_ms`` in ms since boot."""
        self.mav.attitude_send(int(time_boot_ms) & 0xFFFFFFFF, roll, pitch, yaw,
                               rollspeed, pitchspeed, yawspeed)

    def sys_status(self, sensors_health_ok: bool, load_permille: int, errors_comm: int,
                   drop_rate_comm_permille: int) -> None:
        """Send SYS_STATUS.

        ``sensors_present`` bits are reported present and enabled; ``health`` clears the
        ``sensors_monitored`` bits (the rate gyro by default) when ``sensors_health_ok`` is
        False. ``load_permille``: main-loop load in 0.1 % (SYS_STATUS.load is in d%, 0..1000).
        ``errors_comm``: a count (saturated to 65535). ``drop_rate_comm_permille`` in 0.1 %,
        sent as SYS_STATUS.drop_rate_comm in c% (x10, saturated to 10000). No battery: voltage
        UINT16_MAX, current -1, remaining -1 ("unknown" per the spec).
        """
        present = self._sensors_present
        health = present if sensors_health_ok else present & ~self._sensors_monitored
        self.mav.sys_status_send(
            present, present, health, _clamp(load_permille, 0, 65535), 0xFFFF, -1, -1,
            _clamp(int(drop_rate_comm_permille) * 10, 0, 10000), _clamp(errors_comm, 0, 65535),
            0, 0, 0, 0)

    def register_named_value(self, name: str) -> None:
        """Check a NAMED_VALUE_FLOAT name once at init: ValueError if it is longer than 10
        characters, empty or not ASCII. Unregistered names are checked on first use."""
        if name not in self._named:
            self._named[name] = check_named_value_name(name)

    def named_value_float(self, time_boot_ms: int, name: str, value: float) -> None:
        """Send NAMED_VALUE_FLOAT ``name`` = ``value`` (a law internal, in its own unit).

        Raises ValueError for a name that is not a valid MAVLink name (see
        :meth:`register_named_value`); register names at init so this can only happen there.
        """
        raw = self._named.get(name)
        if raw is None:
            self.register_named_value(name)
            raw = self._named[name]
        self.mav.named_value_float_send(int(time_boot_ms) & 0xFFFFFFFF, raw, float(value))

    def statustext(self, severity: int, text: str) -> None:
        """Send STATUSTEXT (MAV_SEVERITY_*). Text over 50 bytes goes as chunks sharing a
        non-zero ``id`` with ``chunk_seq`` 0, 1, ... (see :func:`statustext_chunks`)."""
        chunks = statustext_chunks(text)
        severity = _clamp(severity, 0, 7)
        if len(chunks) == 1:
            self.mav.statustext_send(severity, chunks[0], 0, 0)
            return
        self._statustext_id = self._statustext_id % 0xFFFF + 1
        for seq, chunk in enumerate(chunks):
            self.mav.statustext_send(severity, chunk, self._statustext_id, seq)

    def servo_output_raw(self, time_usec: int, outputs_us: Iterable[int], port: int = 0) -> None:
        """Send SERVO_OUTPUT_RAW: up to 16 actuator commands in us of PWM-equivalent pulse
        width (0 = unused), ``time_usec`` in us since boot (wraps at 2**32)."""
        servo = self._servo
        i = 0
        for value in outputs_us:
            if i >= 16:
                break
            servo[i] = _clamp(value, 0, 65535)
            i += 1
        while i < 16:
            servo[i] = 0
            i += 1
        self.mav.servo_output_raw_send(int(time_usec) & 0xFFFFFFFF, _clamp(port, 0, 255), *servo)

    def actuator_output_status(self, time_usec: int, actuators: Sequence[float]) -> None:
        """Send ACTUATOR_OUTPUT_STATUS: up to 32 actuator outputs in their own units
        (e.g. -1..1), ``time_usec`` in us since boot; the ``active`` bitmask marks those given.
        Non-finite values are sent as 0 and left out of ``active``."""
        values = [0.0] * 32
        active = 0
        for i, value in enumerate(actuators[:32]):
            value = float(value)
            if math.isfinite(value):
                values[i] = value
                active |= 1 << i
        self.mav.actuator_output_status_send(int(time_usec) & 0xFFFFFFFFFFFFFFFF, active, values)

    def autopilot_version(self) -> None:
        """Send AUTOPILOT_VERSION with the capabilities this link implements (MAVLink 2,
        C-cast parameter encoding); sent on MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or
        MAV_CMD_REQUEST_MESSAGE(148)."""
        caps = (mavlink2.MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | mavlink2.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST)
        self.mav.autopilot_version_send(caps, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0)
