"""Telemetry logs (.tlog): every MAVLink message a link sends or receives, time-stamped.

File format (the one MAVProxy, QGroundControl and pymavlink's ``mavlogfile`` read): a flat
sequence of records, each an 8-byte **big-endian uint64 timestamp in microseconds since the
Unix epoch** followed by the raw bytes of one MAVLink packet (header, payload, CRC, and
signature if any). There is no file header and no record length: the reader parses the packet
to know where the next record starts.

Timestamps: the two low bits of the timestamp are cleared (``& ~3``), as MAVProxy does, because
pymavlink's reader takes them as a link number (``msg._link``). The resolution is therefore
4 us. The clock is a function returning integer microseconds: :func:`wall_clock_us` by default,
or :func:`sim_clock_us` so a lockstep run stamps each record with simulation time.

pymavlink's own ``mavfile.setup_logfile`` only logs what its ``recv_msg`` parses (nothing on a
send-only UDP link), so :class:`TlogWriter` is fed by the link itself with the exact bytes that
went on, or came off, the wire.
"""

from __future__ import annotations

import os
import struct
import time
from collections.abc import Callable
from typing import Any, BinaryIO

ClockUs = Callable[[], int]
"""A clock for tlog stamps: returns integer microseconds since the Unix epoch."""

_STAMP = struct.Struct(">Q")
_LINK_BITS_MASK = ~3 & 0xFFFFFFFFFFFFFFFF


def wall_clock_us() -> int:
    """Wall-clock time in integer microseconds since the Unix epoch (the default stamp)."""
    return time.time_ns() // 1000


def sim_clock_us(sim_time_s: Callable[[], float], epoch_us: int | None = None) -> ClockUs:
    """A tlog clock that stamps with simulation time.

    ``sim_time_s()`` returns the current simulation time in seconds (e.g. the time carried by
    the last TICK frame). The stamp is ``epoch_us + round(sim_time_s() * 1e6)``: ``epoch_us``
    defaults to the wall clock when this function is called, so a log of a lockstep run starts
    at the run's real start date and advances with sim time, and every tool that shows dates
    still shows a sensible one.
    """
    base = wall_clock_us() if epoch_us is None else int(epoch_us)

    def clock() -> int:
        return base + int(round(sim_time_s() * 1e6))

    return clock


TLOG_MODE = 0o600
"""A .tlog holds every packet of the link, those an attacker sent included: readable by its
owner only (a world-readable log hands local users the signed packets to replay)."""


class TlogWriter:
    """Appends time-stamped MAVLink packets to a .tlog file.

    ``path`` is opened for writing (truncated) unless ``append`` is true, and is made mode 0600
    (:data:`TLOG_MODE`) whatever the umask, an existing file included. ``clock_us`` returns
    the stamp in microseconds since the epoch (default :func:`wall_clock_us`); it can be
    swapped at any time with :meth:`set_clock`. Writes go to a buffered file: call
    :meth:`flush` now and then (the telemetry link does it about once a second from ``poll``)
    and :meth:`close` at the end. I/O errors are counted in ``errors`` and never raised, so a
    full disk cannot stop the flight software.
    """

    __slots__ = ("path", "_file", "_clock", "records", "errors")

    def __init__(self, path: str, clock_us: ClockUs | None = None, append: bool = False) -> None:
        self.path = str(path)
        flags = os.O_WRONLY | os.O_CREAT | (os.O_APPEND if append else os.O_TRUNC)
        fd = os.open(self.path, flags, TLOG_MODE)
        try:
            os.fchmod(fd, TLOG_MODE)  # whatever the umask, and an existing file too
            self._file: BinaryIO | None = os.fdopen(fd, "ab" if append else "wb")
        except BaseException:
            os.close(fd)
            raise
        self._clock: ClockUs = clock_us or wall_clock_us
        self.records = 0
        self.errors = 0

    def set_clock(self, clock_us: ClockUs | None) -> None:
        """Use ``clock_us`` (integer us since the epoch) for the next stamps; None = wall clock."""
        self._clock = clock_us or wall_clock_us

    def write(self, packet: bytes | bytearray) -> None:
        """Append one record: the current stamp, then the raw packet bytes."""
        f = self._file
        if f is None:
            return
        try:
            stamp = int(self._clock())
            if stamp < 0:
                self.errors += 1
                return
            f.write(_STAMP.pack(stamp & _LINK_BITS_MASK))
            f.write(packet)
            self.records += 1
        except (OSError, ValueError, TypeError, OverflowError, struct.error):
            self.errors += 1

    def flush(self) -> None:
        """Push buffered records to the operating system."""
        if self._file is not None:
            try:
                self._file.flush()
            except OSError:
                self.errors += 1

    def close(self) -> None:
        """Flush and close the file; later writes are ignored."""
        f, self._file = self._file, None
        if f is not None:
            try:
                f.close()
            except OSError:
                self.errors += 1

    def __enter__(self) -> TlogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_tlog(path: str) -> list[tuple[float, Any]]:
    """Read a .tlog back with pymavlink: a list of ``(timestamp_s, message)`` in file order.

    ``timestamp_s`` is the record stamp in seconds since the epoch (pymavlink's
    ``msg._timestamp``). Corrupt stretches (``BAD_DATA``) are skipped. Used by tests, replay
    and analysis tools.
    """
    from interfaces.mavlink.mavutil2 import mavutil_v2

    mavutil = mavutil_v2()
    log = mavutil.mavlink_connection(str(path))
    out: list[tuple[float, Any]] = []
    try:
        while True:
            msg = log.recv_msg()
            if msg is None:
                break
            if msg.get_type() == "BAD_DATA":
                continue
            out.append((msg._timestamp, msg))
    finally:
        log.close()
    return out
