"""Frame codec: one app's DBC, with AUTOSAR E2E profile 2 protection on every frame.

The DBC is the only place a frame id, signal, scale or range is written. Both processes load
the same file with cantools and exchange raw integer signal values (``scaling=False``), as a
real sensor or ECU would put them on the bus; scaling to physical units is the receiver's
business, done with the factors the DBC declares (see :meth:`E2ECodec.scale`).

Integrity: byte 0 is the profile-2 CRC-8 (polynomial 0x2F, computed by the ``autosar-e2e``
package's C implementation, ``e2e.p02``; it is bit-identical to cantools'
``autosar.end_to_end.compute_profile2_crc`` and 20 times faster, which the lockstep rate needs)
over bytes 1..7 and the message's data id (DBC attribute ``E2EDataID``; all 16 entries of the
profile's DataIDList are that one value); bits 8-11 are
the alive counter, incremented modulo 16 per transmission of that frame. On receipt a frame
with a bad CRC, a wrong length or an unknown id is counted and dropped; a counter jump is
counted as lost frames, less the frames of that id dropped as bad since the last good one (a
corrupt frame is counted once, as an integrity error, not again as lost), a repeated counter
as a duplicate (dropped).

Sequence window (AUTOSAR E2E profile 2's MaxDeltaCounter): a counter step of 1 is in sequence,
2..:data:`MAX_DELTA` is a new frame after step - 1 lost ones, and a step beyond :data:`MAX_DELTA`
(a counter 1..15 - :data:`MAX_DELTA` behind the last one taken) is out of sequence. An
out-of-sequence frame whose counter is one the receiver skipped (and counted lost) since it
last passed that counter is a late frame, overtaken on the wire: it is dropped and counted
``out_of_order``, its frame no longer counted lost, and the last counter is not moved (unless
it follows the late frame dropped just before it: then the stream has moved on, and it is
taken; :func:`late_frame`). Any
other out-of-sequence frame cannot be a late frame of this stream: it is a new frame after a
burst of MAX_DELTA or more lost ones, which the 4-bit counter cannot tell apart, and is taken
as before (AUTOSAR reports WRONGSEQUENCE there and resynchronises to it, losing that frame;
taking it loses none). Which frames are taken does not depend on the bad frames dropped in
between; a late frame whose gap also held a bad frame is not taken off the lost count (which
of the gap's frames were counted lost is not known).
A frame that passes the check but carries a signal outside the range
its DBC declares (a 2-bit field holding -2 where [-1|1] is declared, BASE_US = 0) is counted as
malformed and dropped too; a dropped frame's alive counter is not taken.
:meth:`E2ECodec.decode` never raises for anything that arrives on the wire.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import can
import cantools
from e2e.p02 import e2e_p02_check, e2e_p02_protect

DBC_DIR = Path(__file__).resolve().parent
#: largest alive-counter step taken as "in sequence, step - 1 frames lost" (AUTOSAR E2E P2's
#: MaxDeltaCounter): [C] chosen 8, half of the counter's 15 nonzero steps, so both a loss burst
#: of up to 7 frames and a frame overtaken by up to 7 later ones are told apart from the
#: counter; at one frame per tick that is 7 ms, beyond every 1 kHz input deadline of the apps
#: (rv_roll 5 ms, spin 3 ms), so a longer burst is an outage their monitors see anyway, and the
#: fault campaigns' 7-tick reordering is recognised
MAX_DELTA = 8


def dbc_path(app: str) -> Path:
    """Path of the frame catalog of ``app`` (e.g. ``"rv_roll"``)."""
    return DBC_DIR / f"{app}.dbc"


@dataclass
class RxCounters:
    """Receive counters of one frame id (or of all ids, summed)."""

    ok: int = 0
    crc_errors: int = 0
    lost: int = 0
    duplicates: int = 0
    malformed: int = 0
    out_of_order: int = 0   #: late frames (behind the last counter taken, one it had skipped): dropped

    def add(self, other: "RxCounters") -> None:
        self.ok += other.ok
        self.crc_errors += other.crc_errors
        self.lost += other.lost
        self.duplicates += other.duplicates
        self.malformed += other.malformed
        self.out_of_order += other.out_of_order

    @property
    def integrity_errors(self) -> int:
        """Frames dropped for a failed check: CRC, length or unknown id."""
        return self.crc_errors + self.malformed


@dataclass(slots=True)
class _FrameState:
    message: cantools.database.can.Message
    data_id: int
    data_ids: bytes = b""
    tx_alive: int = 0
    rx_alive: int = -1
    rx_bad_since_good: int = 0  # frames of this id dropped as bad since the last good one
    rx_skipped: int = 0  # bit c: counter c was skipped and not received since
    rx_counted: int = 0  # bit c: ... and counted lost (no bad frame dropped in its gap)
    rx_refused: int = -1  # counter of the late frame dropped last, -1 once a frame is taken
    rx: RxCounters = field(default_factory=RxCounters)
    #: (signal, raw lo, raw hi) of the signals whose DBC range is narrower than their bit field
    limits: tuple[tuple[str, int, int], ...] = ()


def skipped_after(skipped: int, last: int, step: int, bad: int) -> int:
    """A skipped-counter mask after a frame ``step`` (>= 2) counters after ``last`` was taken:
    the bits of the counters stepped over (last + 1 .. last + step) cleared, those of the
    step - 1 skipped ones set unless ``bad`` (for the counted-lost mask: a bad frame dropped in
    the gap, so which of them were counted lost is not known)."""
    r = ((1 << step) - 1) << ((last + 1) & 0xF)
    r = (r | r >> 16) & 0xFFFF
    skipped &= ~r
    if not bad:
        skipped |= r & ~(1 << ((last + step) & 0xF))
    return skipped


def late_frame(codec: "E2ECodec", state: "_FrameState", alive: int) -> bool:
    """An out-of-sequence frame whose counter ``alive`` was skipped: True when it is dropped as
    a late frame (counted out of order, no longer lost if it was counted lost; the last counter
    taken stays), False when it is 1..MAX_DELTA ahead of the frame dropped just before it (two
    in a row in sequence with each other: the stream has moved on past the last counter taken,
    after a loss burst of MAX_DELTA or more, or a frame overtaken by more than 15 - MAX_DELTA
    taken as new): this one is then taken with its counter step from the last one taken, the
    gap counted lost but for the frame dropped, which stays counted out of order (every frame
    in one bin)."""
    refused = state.rx_refused
    if refused >= 0 and (alive - refused) & 0xF <= MAX_DELTA:   # never 0: the refused bit is clear
        return False
    state.rx.lost -= state.rx_counted >> alive & 1
    state.rx_skipped &= ~(1 << alive)
    state.rx_counted &= ~(1 << alive)
    state.rx_refused = alive
    state.rx.out_of_order += 1
    codec.last_error = "out_of_order"
    return True


def _raw_limits(message) -> tuple[tuple[str, int, int], ...]:
    out = []
    for sig in message.signals:
        field_lo = -(1 << (sig.length - 1)) if sig.is_signed else 0
        field_hi = (1 << (sig.length - sig.is_signed)) - 1
        lo, hi = field_lo, field_hi
        if sig.minimum is not None:
            lo = max(lo, round((sig.minimum - sig.offset) / sig.scale))
        if sig.maximum is not None:
            hi = min(hi, round((sig.maximum - sig.offset) / sig.scale))
        if (lo, hi) != (field_lo, field_hi):
            out.append((sig.name, lo, hi))
    return tuple(out)


class E2ECodec:
    """Encoder and checking decoder for the frames of one DBC.

    ``rx_names`` restricts which frames this side expects to receive: frames of the catalog
    it does not listen to (its own transmissions echoed back by some transports) are ignored
    without being counted. Frames with ids outside the catalog count as malformed.
    """

    def __init__(self, path: Path | str, rx_names: tuple[str, ...] | None = None) -> None:
        self.db = cantools.database.load_file(str(path))
        self._by_name: dict[str, _FrameState] = {}
        self._by_id: dict[int, _FrameState] = {}
        for message in self.db.messages:
            attr = message.dbc.attributes.get("E2EDataID") if message.dbc else None
            if attr is None:
                raise ValueError(f"{path}: message {message.name} has no E2EDataID attribute")
            state = _FrameState(message, int(attr.value), bytes([int(attr.value)] * 16),
                                limits=_raw_limits(message))
            self._by_name[message.name] = state
            self._by_id[message.frame_id] = state
        names = tuple(self._by_name) if rx_names is None else rx_names
        unknown = set(names) - set(self._by_name)
        if unknown:
            raise ValueError(f"{path}: no such frames {sorted(unknown)}")
        self._rx_ids = frozenset(self._by_name[n].message.frame_id for n in names)
        self.unknown_ids = 0
        #: why the last :meth:`decode` returned None: "unknown", "ignored", "malformed", "crc",
        #: "duplicate", "out_of_order"; None after a good frame
        self.last_error: str | None = None

    def frame_id(self, name: str) -> int:
        return self._by_name[name].message.frame_id

    def scale(self, frame: str, signal: str) -> float:
        """The DBC factor of ``signal``: physical value = raw * scale (all offsets are 0)."""
        return float(self._by_name[frame].message.get_signal_by_name(signal).scale)

    def encode(self, name: str, signals: dict[str, int], timestamp: float = 0.0) -> can.Message:
        """Frame ``name`` with raw ``signals``; the alive counter and CRC are filled in here."""
        state = self._by_name[name]
        state.tx_alive = (state.tx_alive + 1) & 0xF
        signals["CRC"] = 0
        signals["ALIVE"] = state.tx_alive
        data = bytearray(state.message.encode(signals, scaling=False, strict=False))
        e2e_p02_protect(data, state.data_ids, increment_counter=False)
        return can.Message(arbitration_id=state.message.frame_id, data=data,
                           is_extended_id=False, timestamp=timestamp)

    def decode(self, msg: can.Message) -> tuple[str, dict[str, int]] | None:
        """Checked raw signals of ``msg``, or ``None`` when it is dropped (and counted)."""
        state = self._by_id.get(msg.arbitration_id)
        if state is None or msg.is_extended_id:
            self.unknown_ids += 1
            self.last_error = "unknown"
            return None
        if msg.arbitration_id not in self._rx_ids:
            self.last_error = "ignored"
            return None
        rx = state.rx
        data = msg.data
        if msg.is_remote_frame or msg.is_error_frame or len(data) != state.message.length:
            rx.malformed += 1
            state.rx_bad_since_good += 1
            self.last_error = "malformed"
            return None
        if not e2e_p02_check(data, state.data_ids):
            rx.crc_errors += 1
            state.rx_bad_since_good += 1
            self.last_error = "crc"
            return None
        alive = data[1] & 0xF
        step = 1
        if state.rx_alive >= 0:
            step = (alive - state.rx_alive) & 0xF
            if step == 0:
                rx.duplicates += 1
                self.last_error = "duplicate"
                return None
            if step > MAX_DELTA and state.rx_skipped >> alive & 1:
                if late_frame(self, state, alive):
                    return None
        try:
            signals = state.message.decode(bytes(data), scaling=False, decode_choices=False)
        except Exception:  # cantools raises several types for undecodable payloads
            signals = None
        if signals is None or (state.limits and any(not lo <= signals[sig] <= hi
                                                    for sig, lo, hi in state.limits)):
            rx.malformed += 1
            state.rx_bad_since_good += 1
            self.last_error = "malformed"
            return None
        rx.lost += max(0, step - 1 - state.rx_bad_since_good)
        if step > 1:
            state.rx_skipped = skipped_after(state.rx_skipped, state.rx_alive, step, 0)
            state.rx_counted = skipped_after(state.rx_counted, state.rx_alive, step, state.rx_bad_since_good)
        else:
            state.rx_skipped &= ~(1 << alive)
            state.rx_counted &= ~(1 << alive)
        state.rx_refused = -1
        state.rx_alive = alive
        state.rx_bad_since_good = 0
        rx.ok += 1
        self.last_error = None
        return state.message.name, signals

    def frame_encoder(self, name: str):
        """``encode`` of frame ``name`` alone: ``f(signals, timestamp)`` -> Message (for loops
        that send that frame every tick; :class:`~interfaces.can.precompiled.PrecompiledCodec`
        gives its generated function, with no name lookup per call)."""
        return lambda signals, timestamp=0.0: self.encode(name, signals, timestamp)

    def frame_decoder(self, frame_id: int):
        """``decode`` of the frames of id ``frame_id``: ``f(msg)``, as :meth:`decode`."""
        return self.decode

    def resync_rx(self) -> None:
        """Forget the alive counters received so far (a peer restarted: its counters start anew,
        no gap is counted against the first frame of each id after this). Counters are kept."""
        for state in self._by_name.values():
            state.rx_alive = -1
            state.rx_bad_since_good = 0
            state.rx_skipped = state.rx_counted = 0
            state.rx_refused = -1

    def name_of(self, frame_id: int) -> str | None:
        """Catalog name of ``frame_id``, or None."""
        state = self._by_id.get(frame_id)
        return None if state is None else state.message.name

    def cycle_time_s(self, name: str) -> float:
        """Nominal period of frame ``name`` from the DBC attribute GenMsgCycleTime (ms)."""
        return float(self._by_name[name].message.dbc.attributes["GenMsgCycleTime"].value) / 1000.0

    def counters(self, name: str | None = None) -> RxCounters:
        """Receive counters of one frame, or summed over all frames (unknown ids as malformed)."""
        if name is not None:
            return self._by_name[name].rx
        total = RxCounters(malformed=self.unknown_ids)
        for state in self._by_name.values():
            total.add(state.rx)
        return total
