"""Run digests: a running SHA-256 over everything a side of the bench computed, at full precision.

Two lockstep runs are the same run when each side saw and produced the same integers and (the
plant) the same float64 state, tick for tick. Comparing logs printed with 6-9 digits cannot show
that; these digests do: one differing bit anywhere changes them.

What goes in, in order (both sides, two processes or one, and :mod:`tools.inprocess` feed the
same sequence, so their digests agree):

* every data frame a side sends or receives, as ``(arbitration id, payload bytes)``: the exact
  raw integers of every signal, with the E2E CRC and alive counter. Protocol frames (``TICK``,
  ``FSW_ACK``) are left out: they carry wall-clock timing (``EXEC_US``) and the transport's
  resynchronisation (a re-sent TICK), neither of which is part of what the run computed;
* the fsw: the number of each tick it runs, before that tick's actuator frames;
* the plant: after integrating each tick, the model's state as IEEE-754 float64 bytes
  (``model.digest_state()``), in the machine's byte order (little-endian on x86-64 and ARM64).

Frames dropped by a receiver's E2E check are not fed (a dropped frame was never used).
"""

from __future__ import annotations

import hashlib
import struct
from array import array

_FRAME = struct.Struct("<IB")   # arbitration id, payload length
_FRAME8 = struct.Struct("<IB8s")  # the same bytes, then an 8-byte payload: one update per frame
_TICK = struct.Struct("<BQ")    # marker 0xFF, tick number
_TICK_MARK = 0xFF


def frame_header(arbitration_id: int, length: int) -> bytes:
    """What :meth:`RunDigest.frame` hashes before a payload of ``length`` bytes of that id."""
    return _FRAME.pack(arbitration_id, length)


def tick_bytes(tick: int) -> bytes:
    """What :meth:`RunDigest.tick` hashes for ``tick``."""
    return _TICK.pack(_TICK_MARK, tick)


class RunDigest:
    """A running SHA-256 of one side's frames and state; :attr:`hexdigest` at any time."""

    __slots__ = ("_h", "frames", "ticks", "states")

    def __init__(self) -> None:
        self._h = hashlib.sha256()
        self.frames = 0
        self.ticks = 0
        self.states = 0

    def frame(self, arbitration_id: int, data) -> None:
        """A data frame sent or received (raw payload bytes)."""
        if len(data) == 8:  # every frame of the catalogs: header and payload hashed in one call
            self._h.update(_FRAME8.pack(arbitration_id, 8, data))
        else:
            self._h.update(_FRAME.pack(arbitration_id, len(data)))
            self._h.update(data)
        self.frames += 1

    def tick(self, tick: int) -> None:
        """The fsw ran ``tick``."""
        self._h.update(_TICK.pack(_TICK_MARK, tick))
        self.ticks += 1

    def state(self, values) -> None:
        """The plant's state after a tick: a sequence of floats, hashed as float64 bytes."""
        self._h.update(array("d", values))  # its buffer: the float64 bytes, native order
        self.states += 1

    def feed(self, data, frames: int = 0, ticks: int = 0, states: int = 0) -> None:
        """Bytes laid out as :meth:`frame`, :meth:`tick` and :meth:`state` would hash them
        (:func:`frame_bytes`, :func:`tick_bytes`, float64 state bytes), in one update; the counts
        say how many of each they hold. SHA-256 is a stream: the digest is the same as theirs."""
        self._h.update(data)
        self.frames += frames
        self.ticks += ticks
        self.states += states

    @property
    def hexdigest(self) -> str:
        return self._h.hexdigest()

    def summary(self) -> dict:
        """What goes into a stats file: the digest and how much went into it."""
        return {"sha256": self.hexdigest, "frames": self.frames, "ticks": self.ticks,
                "states": self.states}
