"""``localbus``: a python-can interface plugin that emulates one CAN bus between processes of
this machine over Unix datagram sockets. No privileges, no kernel CAN, no network at all.

Why it exists (measured by ``bench/bench_bench.py``, figures in the README): the machines
here have no ``AF_CAN``, so no ``vcan0``; python-can-remote relays every frame through a
websocket server process (lossless and ordered, but a round trip costs about 0.3 ms), and
``udp_multicast`` must be confined to a private network namespace, echoes a sender its own
frames and drops frames in bursts under load. A lockstep tick is a round trip, so the bench's
speed is the transport's round-trip rate; this transport is lossless, ordered and several times
faster than the websocket relay.

How it works: a bus is a directory (``channel``: a name under ``$HIL_LOCALBUS_DIR`` or the
temp dir, or an absolute path). Each bus object binds one ``SOCK_DGRAM`` socket file in it and
sends every frame to every other socket file there (a broadcast medium, like CAN; it does not
receive its own frames unless ``receive_own_messages``), each through a socket of its own
connected to that peer when it was listed (a send resolves no path: one ``send`` per peer). The
directory is checked at most once a millisecond of sending (``_CHECK_NS``: one ``lstat``, where
it was one per frame: 1.3-2 us each on this machine, a fifth of a frame's send), and its peer
list re-read when it has changed and at those checks for 0.2 s after the change was seen, plus
the timestamps' grain where they are whole seconds (:func:`_timestamp_grain_ns`: a join within
the same grain leaves the mtime unchanged), so a peer that has joined hears the frames sent from
1 ms after it joined on (``tests/interfaces/can/test_review15d_localbus_join_coarse_mtime.py``). A datagram to a live peer is never dropped: when the peer's queue is full
the sender blocks (flow control) for at most ``send_timeout`` seconds, then raises
:class:`can.CanOperationError`; with ``send_timeout=0`` the frame to that peer is dropped and
counted in ``tx_overruns`` instead (a receive FIFO overrun, as on a real bus: used in realtime
runs, where no node may wait for another). Frames to a peer that has gone away are discarded and the peer
forgotten. Ordering is FIFO per sender, as on a CAN bus.

A datagram is a 14-byte header (timestamp s as a double, arbitration id, flags, dlc; little
endian) and the data bytes. :func:`parse_datagram` drops, and the bus counts in
``rx_malformed``, any datagram that is not one a LocalBus sends: shorter than the header,
longer than header plus 64 bytes, unknown flag bits, a non-finite timestamp, an id beyond 11
(29, extended) bits, a dlc that does not match the data (a remote frame: no data, dlc <= 8),
more than 8 data bytes in a classic frame or a length CAN FD does not have. The header carries
no version number: a datagram of another layout is refused by these checks only.

A closed bus: any process that can write to a socket file can put frames on the bus, and CRC
and alive counter do not tell a forged frame from a real one. So the directories are created
mode 0700 and the socket files set to 0600 (only this user can send), and opening a bus whose
directory (or, for a channel name, the base directory above it) is a symbolic link, is not a
directory, is owned by another user, or is writable by group or others is refused with a
one-line :class:`can.CanInitializationError` (:func:`check_private`, ``lstat``). At each check
(above) the bus compares the path with the directory it opened (device and inode), else
:class:`can.CanOperationError` on that send and every one after: a path re-pointed through a
link further up is not followed. Why a check a millisecond keeps what one per send gave: no
frame is ever sent by path; a peer's socket is connected right after a check found the directory
the one opened, and a connected socket reaches the socket it was connected to whatever the path
leads to later; and every name in the directory (bind, list, connect, the bus's own copy with
``receive_own_messages``, unlink) goes through an fd of the directory opened and checked at start
(``/proc/self/fd/FD/NAME``: Linux; the bus refuses to open without ``/proc``), never through the
path, so a path re-pointed while the peers are listed lists and connects nothing of another
directory either. So a path re-pointed between two checks gets no frame in the other directory
(``tests/interfaces/can/test_localbus_moved_directory.py``: a socket there with the peer's own
name gets nothing; it got the frame with sends by path;
``test_review15d_localbus_listing_race.py``, ``test_review15d_localbus_own_frames_by_path.py``:
re-pointed during the listing, and the own copy), and the next check stops the bus. (The
per-send check had the same gap in kind: ``lstat`` then ``sendto`` is not atomic.) An existing
directory that others may only read is accepted (they can see the socket names, not send to them).

Registered under the entry point group ``can.interface`` as ``localbus``:
``can.Bus(interface="localbus", channel="myrun")``.
"""

from __future__ import annotations

import math
import os
import re
import select
import socket
import stat
import struct
import tempfile
import time
from pathlib import Path

import can

_HEADER = struct.Struct("<dIBB")  # timestamp s, arbitration id, flags, dlc
_FLAG_EXT, _FLAG_RTR, _FLAG_ERR, _FLAG_FD = 1, 2, 4, 8
_MAX_DATAGRAM = _HEADER.size + 64
_CLASSIC_LENGTHS = range(9)
_FD_LENGTHS = frozenset((*_CLASSIC_LENGTHS, 12, 16, 20, 24, 32, 48, 64))
_SETTLE_NS = 200_000_000  # re-list the directory for this long after it changed
_CHECK_NS = 1_000_000  # the directory is checked (one lstat) at most this often, ns of sending
_NAME_RE = re.compile(r"^[A-Za-z0-9_.-]{1,64}$")
_new_message = object.__new__  # a can.Message with its slots unset (parse_datagram sets them all)


def bus_directory(channel: str) -> Path:
    """Directory that holds the sockets of bus ``channel``."""
    if os.path.isabs(channel):
        return Path(channel)
    if not _NAME_RE.match(channel):
        raise ValueError(f"localbus channel {channel!r}: use letters, digits, '_', '.', '-' "
                         "(at most 64) or an absolute directory path")
    base = os.environ.get("HIL_LOCALBUS_DIR") or os.path.join(
        tempfile.gettempdir(), f"hil-localbus-{os.getuid()}")
    return Path(base) / channel


def parse_datagram(datagram: bytes, channel: str | None = None) -> can.Message | None:
    """The frame in one received datagram, or None when it is malformed (module docstring)."""
    if not _HEADER.size <= len(datagram) <= _MAX_DATAGRAM:
        return None
    stamp, arb_id, flags, dlc = _HEADER.unpack_from(datagram)
    data = datagram[_HEADER.size:]
    if not flags:  # the common frame (classic, 11-bit, data): the same checks, fewer steps
        if arb_id >> 11 or dlc != len(data) or dlc > 8 or not math.isfinite(stamp):
            return None
        # the Message can.Message(timestamp=stamp, arbitration_id=arb_id, is_extended_id=False,
        # dlc=dlc, data=data, channel=channel) makes, every slot set here without its keyword
        # handling and checks (done above): half the cost per frame received
        msg = _new_message(can.Message)
        msg.timestamp = stamp
        msg.arbitration_id = arb_id
        msg.is_extended_id = msg.is_remote_frame = msg.is_error_frame = msg.is_fd = False
        msg.bitrate_switch = msg.error_state_indicator = False
        msg.is_rx = True
        msg.channel = channel
        msg.dlc = dlc
        msg.data = bytearray(data)
        return msg
    ext, rtr, fd = bool(flags & _FLAG_EXT), bool(flags & _FLAG_RTR), bool(flags & _FLAG_FD)
    if flags > 15 or not math.isfinite(stamp) or arb_id >> (29 if ext else 11):
        return None
    if rtr:  # a remote frame asks for dlc bytes and carries none
        if dlc > 8 or data or fd:
            return None
    elif dlc != len(data) or len(data) not in (_FD_LENGTHS if fd else _CLASSIC_LENGTHS):
        return None
    return can.Message(timestamp=stamp, arbitration_id=arb_id, is_extended_id=ext, is_remote_frame=rtr,
                       is_error_frame=bool(flags & _FLAG_ERR), is_fd=fd, dlc=dlc, data=data, channel=channel)


def check_private(path: Path) -> os.stat_result:
    """Refuse (:class:`can.CanInitializationError`, one line) a bus directory another user
    could use to put frames on the bus: a symbolic link (its owner could re-point it), not a
    directory, owned by someone else, or writable by group or others. Returns its ``lstat``
    (the bus keeps the device and inode to notice the path being moved later)."""
    st = os.lstat(path)
    if stat.S_ISLNK(st.st_mode):
        raise can.CanInitializationError(
            f"localbus directory {path}: is a symbolic link (uid {st.st_uid} could re-point it): "
            "use the directory itself or another channel")
    if not stat.S_ISDIR(st.st_mode):
        raise can.CanInitializationError(f"localbus directory {path}: not a directory")
    if st.st_uid != os.getuid():
        raise can.CanInitializationError(
            f"localbus directory {path}: owned by uid {st.st_uid}, not by you (uid {os.getuid()}); "
            "its owner could forge frames on the bus: remove it or use another channel")
    if st.st_mode & 0o022:
        raise can.CanInitializationError(
            f"localbus directory {path}: mode {stat.S_IMODE(st.st_mode):04o} lets other users add "
            f"sockets to the bus; run: chmod 700 {path}")
    return st


def open_private_directory(path: Path, channel: str) -> tuple[int, int]:
    """Create the bus directory ``path`` (mode 0700; for a channel name also the base above
    it) if missing, and check both with :func:`check_private`; returns the (device, inode) of
    ``path``."""
    levels = (path,) if os.path.isabs(channel) else (path.parent, path)
    for level in levels:
        try:
            level.mkdir(mode=0o700, parents=level is levels[0], exist_ok=True)
        except FileExistsError:
            pass  # not a directory (or a link): check_private says so
        st = check_private(level)
    return st.st_dev, st.st_ino


#: the process's open files by number (Linux): a directory fd's entries are reached through it
_FD_DIR = "/proc/self/fd"


def _open_directory(path: Path, dir_id: tuple[int, int]) -> int:
    """An fd of the bus directory ``path``, checked to be the one :func:`open_private_directory`
    checked (device, inode: else CanInitializationError); every later name in it (bind, connect,
    list, unlink) goes through this fd, so a path re-pointed later reaches nothing."""
    if not os.path.isdir(_FD_DIR):
        raise can.CanInitializationError(f"localbus needs {_FD_DIR} (Linux): not here")
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC)
    st = os.fstat(fd)
    if (st.st_dev, st.st_ino) != dir_id:
        os.close(fd)
        raise can.CanInitializationError(f"localbus directory {path}: changed while it was opened")
    return fd


def _timestamp_grain_ns(mtime_ns: int) -> int:
    """How coarse a directory's timestamps may be, from one of them: whole seconds (ext3, ext4
    with 128-byte inodes, HFS+, some NFS servers) or FAT's two; else the kernel's coarse clock
    (a few ms, covered by _SETTLE_NS). A change within the same grain leaves the mtime as it
    was, so the listing is read again for that long after each change seen."""
    if mtime_ns % 2_000_000_000 == 0:
        return 2_000_000_000
    return 1_000_000_000 if mtime_ns % 1_000_000_000 == 0 else 0


class LocalBus(can.BusABC):
    """One node on a local datagram bus. See the module docstring."""

    def __init__(self, channel: str = "default", receive_own_messages: bool = False,
                 send_timeout: float = 5.0, **kwargs) -> None:
        self._dir = bus_directory(str(channel))
        self._dir_id = open_private_directory(self._dir, str(channel))
        self._dir_fd = _open_directory(self._dir, self._dir_id)
        self._path = self._dir / f"{os.getpid()}-{id(self):x}.sock"
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.bind(self._in_dir(self._path.name))
        os.chmod(self._path.name, 0o600, dir_fd=self._dir_fd)  # only this user may send to it (dir 0700)
        self._own_out = None  # receive_own_messages: a socket connected to this bus's own
        self._lossy = send_timeout <= 0
        self._send_timeout = send_timeout
        # non-blocking always: a socket timeout would make CPython poll() before every sendto and
        # recv (two syscalls more per frame); the waits are done here (_wait_send, _recv_internal)
        self._sock.setblocking(False)
        self.tx_overruns = 0
        self.rx_malformed = 0  # datagrams dropped by parse_datagram
        self._rlist = (self._sock,)
        self._own = receive_own_messages
        if receive_own_messages:
            self._own_out = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
            self._own_out.connect(self._in_dir(self._path.name))
        self._channel_name = str(channel)
        self._peers: list[str] = []  # socket paths of the other nodes, as listed
        self._out: dict[str, socket.socket] = {}  # each peer's own socket, connected to its path
        self._targets: tuple[tuple[str, socket.socket], ...] = ()  # (path, socket) per peer
        self._dir_mtime = -1
        self._settle_until_ns = 0  # monotonic ns: the listing is read at every check until then
        self._next_check_ns = 0  # monotonic ns: the directory is checked again at the first send after it
        self.channel_info = f"localbus {self._dir}"
        super().__init__(channel=channel, **kwargs)

    def _refresh_peers(self) -> None:
        # At most every _CHECK_NS of sends (one lstat, not one per frame): the directory checked
        # against the one opened (lstat: a path re-pointed since, a link anywhere on it or a
        # directory moved in its place, is refused, never listed), and the listing read again
        # when it changed and for _SETTLE_NS after (directory timestamps come from the kernel's
        # coarse clock: a peer that joins within the same clock tick as the last change leaves
        # the mtime unchanged). Frames go out through sockets connected to each peer when it
        # was listed, right after a check: no send resolves a path, so no frame ever reaches a
        # socket of another directory, also in the time before the next check notices a move.
        now = time.monotonic_ns()
        if now < self._next_check_ns:
            return
        self._next_check_ns = now + _CHECK_NS
        st = os.lstat(self._dir)
        if (st.st_dev, st.st_ino) != self._dir_id:
            self._next_check_ns = 0  # and every send after it, until the bus is shut down
            raise can.CanOperationError(
                f"localbus directory {self._dir}: no longer the directory the bus opened "
                "(moved or re-pointed): frames are not sent there")
        mtime = st.st_mtime_ns
        if mtime != self._dir_mtime:  # listed again for the clock's grain and _SETTLE_NS after
            self._dir_mtime = mtime
            self._settle_until_ns = now + _SETTLE_NS + _timestamp_grain_ns(mtime)
        elif now > self._settle_until_ns:
            return
        own = self._path.name
        # the names and the sockets through the directory the bus opened (its fd), never the path:
        # a path re-pointed after the check above lists and connects nothing of another directory
        names = [n for n in os.listdir(self._dir_fd) if n.endswith(".sock") and n != own]
        listed = [str(self._dir / n) for n in names]
        out = self._out
        for name, path in zip(names, listed):
            if path not in out:
                sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
                try:
                    sock.connect(self._in_dir(name))
                except (FileNotFoundError, ConnectionRefusedError):
                    sock.close()
                    self._forget(path)  # a socket file its process left behind (killed)
                    continue
                sock.setblocking(False)
                out[path] = sock
        for path in [p for p in out if p not in listed]:
            out.pop(path).close()
        self._peers = [p for p in listed if p in out]
        self._targets = tuple((p, out[p]) for p in self._peers)

    def _forget(self, path: str) -> None:
        """A peer gone (its process ended): its socket closed, its stale socket file removed."""
        sock = self._out.pop(path, None)
        if sock is not None:
            sock.close()
        if path in self._peers:
            self._peers.remove(path)
            self._targets = tuple((p, self._out[p]) for p in self._peers)
        try:
            os.unlink(os.path.basename(path), dir_fd=self._dir_fd)
        except OSError:
            pass

    def _in_dir(self, name: str) -> str:
        """The address of socket file ``name`` in the directory the bus opened, through its fd
        (``/proc/self/fd/FD/NAME``: resolves to that directory whatever its path leads to now)."""
        return f"{_FD_DIR}/{self._dir_fd}/{name}"

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        flags = ((_FLAG_EXT if msg.is_extended_id else 0) | (_FLAG_RTR if msg.is_remote_frame else 0)
                 | (_FLAG_ERR if msg.is_error_frame else 0) | (_FLAG_FD if msg.is_fd else 0))
        datagram = _HEADER.pack(msg.timestamp, msg.arbitration_id, flags, msg.dlc) + bytes(msg.data)
        self._refresh_peers()
        gone = None
        for peer, sock in self._targets:
            try:
                try:
                    sock.send(datagram)
                except BlockingIOError:
                    if self._lossy:
                        self.tx_overruns += 1
                        continue
                    self._wait_send(datagram, peer, sock)
            except (FileNotFoundError, ConnectionRefusedError):
                gone = peer  # the peer process has ended: forget it
        if gone is not None:
            self._forget(gone)
        if self._own_out is not None:
            self._own_out.send(datagram)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """:meth:`can.BusABC.recv` (the same timeout and filters) without its debug-log call per
        frame: the next frame, or None after ``timeout`` s."""
        if self._filters:
            return super().recv(timeout)
        start = time.monotonic()
        left = timeout
        while True:
            bad = self.rx_malformed
            msg = self._recv_internal(left)[0]
            if msg is not None or (timeout is not None and self.rx_malformed == bad):
                return msg  # a frame, or the wait timed out
            if timeout is not None:  # a malformed datagram was dropped: wait on for the rest
                left = timeout - (time.monotonic() - start)
                if left <= 0:
                    return None

    def _wait_send(self, datagram: bytes, peer: str, sock: socket.socket) -> None:
        """Flow control: retry a datagram to a full peer queue until it is taken, for at most
        ``send_timeout`` s (then :class:`can.CanOperationError`). Retried at once for the first
        millisecond (a lockstep peer drains its queue within microseconds), then every 0.1 ms: a
        queue being drained does not wake select() on an unconnected datagram socket."""
        start = time.monotonic()
        spin_until, deadline = start + 1e-3, start + self._send_timeout
        while True:
            now = time.monotonic()
            if now > deadline:
                raise can.CanOperationError(f"localbus: peer {peer} not reading (queue full)")
            if now > spin_until:
                time.sleep(1e-4)
            try:
                sock.send(datagram)
                return
            except BlockingIOError:
                pass

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        try:  # a frame already queued: one syscall
            datagram = self._sock.recv(_MAX_DATAGRAM + 1)  # one byte more shows an oversized one
        except BlockingIOError:
            if timeout == 0.0:  # a poll (recv(0), the lockstep wait's): nothing queued, no select
                return None, False
            # select(): microsecond timeouts (epoll and poll round up to whole milliseconds)
            ready, _, _ = select.select(self._rlist, (), (), None if timeout is None else max(0.0, timeout))
            if not ready:
                return None, False
            try:
                datagram = self._sock.recv(_MAX_DATAGRAM + 1)
            except BlockingIOError:
                return None, False
        msg = parse_datagram(datagram, self._channel_name)
        if msg is None:
            self.rx_malformed += 1
        return msg, False

    def fileno(self) -> int:
        return self._sock.fileno()

    def shutdown(self) -> None:
        for sock in self._out.values():
            sock.close()
        self._out.clear()
        self._targets = ()
        if self._own_out is not None:
            self._own_out.close()
        try:
            self._sock.close()
        finally:
            try:
                os.unlink(self._path.name, dir_fd=self._dir_fd)
            except OSError:
                pass
            os.close(self._dir_fd)
            super().shutdown()
