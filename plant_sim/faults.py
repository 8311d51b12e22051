"""Wire and actuator faults injected on the plant side of the bench, the same for every app.

One :class:`FrameFaults` per run, made from the run's ``fault.*`` settings
(:func:`frame_fault_settings`, the one definition every ``plant_sim/<app>/io.py`` lists) and
the app's codec. Both the two-process plant node (:class:`plant_sim.node.PlantNode`) and the
in-process loop (:class:`tools.inprocess.InProcessRun`) put every sensor frame through
:meth:`FrameFaults.sensor_frames`, every tick's extra frames through :meth:`FrameFaults.tick_frames`
and every received command through :meth:`FrameFaults.command`, so a faulted run is the same
run (same digests) in process and over a bus.

Legacy frame faults on ``fault.sensor_frame`` (unchanged, and combinable with the others):
``fault.silence_from_s`` / ``fault.silence_for_s`` (no frame over that window),
``fault.corrupt_every`` (every Nth frame's CRC byte XOR 0x5A), ``fault.drop_every`` (every Nth
frame lost; its alive counter still advances, so the receiver sees the gap); N counts the
frames outside the silence.

One fault of ``fault.kind`` over the window [``fault.from_s``, ``fault.from_s + fault.for_s``)
(ticks ``round(t / period)``; ``fault.from_s = -1``: none), on the frame of ``fault.signal``
(``FRAME.SIGNAL`` of the app's DBC) or, for ``hardover``, on ``fault.actuator``:

``stuck``     the signal keeps the raw value it had in the first frame of the window
``bias``      ``fault.bias`` (the signal's DBC unit) added, rounded to the nearest count
``drift``     ``fault.drift_per_s`` x (t - from_s) added (a ramp from 0 at the window start)
``delay``     every frame held back ``fault.ticks`` ticks (sent after that tick's own sensor
              frames, with its original payload: a sample tick in it shows its true age)
``jitter``    every frame held back a uniform random 0..``fault.ticks`` ticks
              (``fault.seed``), in order: a frame leaves no earlier than the one before it
              (a transmit FIFO), so jitter never reorders and loses no frame
``bitflip``   every ``fault.every``-th frame gets ``fault.bits`` distinct random bits flipped.
              ``fault.e2e = keep`` (default): on the wire, after the E2E protection, anywhere in
              the 8 bytes: the receiver's CRC must catch it (CRC-8H2F has Hamming distance 4
              over 8-byte frames, so 1..3 flipped bits are always detected; counted as
              ``corrupted``). ``recompute``: in the sensor, before protection, in the signal's
              own bits (a register upset): the frame passes E2E carrying a wrong value
              (``altered``; ``corrupted`` when the flipped value is outside the DBC range,
              which the receiver drops as malformed)
``babble``    ``fault.babble_count`` extra frames every tick on ``fault.babble_id``: ``own``
              (the frame's id, random payload with a wrong CRC: E2E drops each) or ``foreign``
              (id 0x7FF, in no catalog: dropped as unknown); both counted as ``corrupted``
``duplicate`` every ``fault.every``-th frame sent twice, same bytes (``duplicated``; the
              receiver drops the copy on its repeated alive counter)
``noise``     a noise burst: a normal random value of standard deviation ``fault.noise`` (the
              signal's DBC unit, ``fault.seed``) added to every frame's signal, rounded to the
              nearest count and saturated at the DBC range (``altered``)
``loss``      every frame of the window lost with probability ``fault.loss_pct`` % (``fault.seed``);
              its alive counter still advances, so the receiver counts the gap (``dropped``)
``reorder``   every ``fault.every``-th frame of the window held back ``fault.ticks`` ticks (at
              least 1) while the frames after it pass: it arrives after the frame of the tick
              ``fault.ticks`` later, out of order (``reordered``). Profile 2's 4-bit alive
              counter has no sequence window: the receiver takes the late frame as a new one (a
              counter step of 16 - ``fault.ticks``) and counts the three jumps around it (2, then
              16 - ticks, then ticks + 1) as 16 lost frames per late frame, isolated late frames
              of 1..14 ticks (``fault.every`` > ``fault.ticks`` + 1)
``hardover``  the command signal ``fault.actuator`` replaced by the DBC limit of its raw range
              (``fault.hardover = max | min``) in every frame of it the plant receives in the
              window: the actuator is driven to its stop whatever the flight software commands
``actuator_stuck``  the command signal ``fault.actuator`` keeps, at the plant, the raw value of
              the first frame of it received in the window (``overridden``)
``runaway``   the command signal ``fault.actuator`` ramps away from the raw value of the first
              frame of the window at ``fault.runaway_per_s`` (its DBC unit per second, rounded to
              the nearest count, saturated at the DBC range), whatever is commanded (``overridden``)

Frames still held back when the run ends are never sent. ``injected`` counts every injected
fault (the plant's ``faults_injected`` of ``summary.json``); a ``bias`` / ``drift`` / ``noise``
frame is counted ``altered`` only when its raw value changed (a magnitude of 0, a drift's first
frame or a noise draw that rounds to 0 counts is no fault injected). One kind per run.

fsw restart (besides any kind): ``fault.fsw_restart_s`` >= 0 kills the flight software after it
has run the ticks before ``restart_tick`` and starts a new one; for ``down_ticks``
(``fault.fsw_down_s``) the plant runs on with no fsw (its sensors keep sampling and their alive
counters advance, nothing is heard; the actuators hold their last command), then waits for the
new fsw's ready announcement and goes on at ``rejoin_tick`` (a new stream: the plant's receive
counters resynchronise). The plant node (:class:`plant_sim.node.PlantNode`, with ``hil run``'s
supervisor doing the kill and the relaunch) and :class:`tools.inprocess.InProcessRun` (a new app)
do the same, tick for tick.
"""

from __future__ import annotations

import random
from functools import lru_cache

import can
import cantools
from e2e.p02 import e2e_p02_check

from interfaces.can.codec import dbc_path
from plant_sim.settings import Setting

KINDS = ("none", "stuck", "bias", "drift", "noise", "delay", "jitter", "loss", "reorder", "bitflip", "babble",
         "duplicate", "hardover", "actuator_stuck", "runaway")
SIGNAL_KINDS = ("stuck", "bias", "drift", "noise")  #: faults on the signal's value, before encoding
ACTUATOR_KINDS = ("hardover", "actuator_stuck", "runaway")  #: faults on a received command
FOREIGN_ID = 0x7FF  #: the ``foreign`` babbling id: in no DBC of this project
MAX_FLIP_BITS = 3   #: CRC-8H2F detects every error of up to 3 bits in an 8-byte frame (HD 4)
_NOT_DATA = ("CRC", "ALIVE")


@lru_cache(maxsize=None)
def _catalog(app: str):
    return cantools.database.load_file(str(dbc_path(app)))


def _data_signals(app: str, frames) -> tuple[str, ...]:
    db = _catalog(app)
    return tuple(f"{f}.{s.name}" for f in frames for s in db.get_message_by_name(f).signals
                 if s.name not in _NOT_DATA)


def frame_fault_settings(app: str, sensor_frames: tuple[str, ...], actuator_frames: tuple[str, ...],
                         default_signal: str, default_actuator: str, horizon_s: float) -> list[Setting]:
    """The ``fault.*`` settings of an app: ``FRAME.SIGNAL`` choices from its DBC, times up to
    ``horizon_s`` (the app's longest run)."""
    h = horizon_s
    return [
        Setting("fault.sensor_frame", default_signal.split(".")[0], choices=sensor_frames,
                doc="frame the silence, corrupt and drop faults apply to"),
        Setting("fault.silence_from_s", -1.0, -1.0, h, "s", "that frame stops at this time (-1: never)"),
        Setting("fault.silence_for_s", h, 0.0, h, "s", "for this long"),
        Setting("fault.corrupt_every", 0, 0, 10**6, "", "every Nth frame of it has a bad CRC (0: none)", integer=True),
        Setting("fault.drop_every", 0, 0, 10**6, "", "every Nth frame of it is lost (0: none)", integer=True),
        Setting("fault.kind", "none", choices=KINDS, doc="fault over [fault.from_s, +fault.for_s) (plant_sim/faults.py)"),
        Setting("fault.from_s", -1.0, -1.0, h, "s", "the fault starts at this time (-1: never)"),
        Setting("fault.for_s", h, 0.0, h, "s", "and lasts this long"),
        Setting("fault.signal", default_signal, choices=_data_signals(app, sensor_frames),
                doc="FRAME.SIGNAL the sensor and wire faults apply to (its frame for the wire faults)"),
        Setting("fault.bias", 0.0, -1e9, 1e9, "", "bias: added to the signal, in its DBC unit"),
        Setting("fault.drift_per_s", 0.0, -1e9, 1e9, "", "drift: ramp added to the signal, its DBC unit per second"),
        Setting("fault.noise", 0.0, 0.0, 1e9, "", "noise: standard deviation added to the signal, in its DBC unit"),
        Setting("fault.ticks", 0, 0, 10**5, "",
                "delay: ticks each frame is held; jitter: the largest hold; reorder: ticks a frame is overtaken by",
                integer=True),
        Setting("fault.loss_pct", 0.0, 0.0, 100.0, "%", "loss: chance of each frame in the window being lost"),
        Setting("fault.every", 1, 1, 10**6, "", "bitflip, duplicate, reorder: every Nth frame in the window", integer=True),
        Setting("fault.bits", 1, 1, MAX_FLIP_BITS, "", "bitflip: bits flipped per frame", integer=True),
        Setting("fault.e2e", "keep", choices=("keep", "recompute"),
                doc="bitflip: keep = on the wire (E2E catches it), recompute = in the sensor (passes E2E)"),
        Setting("fault.babble_id", "own", choices=("own", "foreign"),
                doc="babble: the frame's own id (bad CRC) or id 0x7FF (unknown)"),
        Setting("fault.babble_count", 1, 1, 100, "", "babble: extra frames per tick", integer=True),
        Setting("fault.actuator", default_actuator, choices=_data_signals(app, actuator_frames),
                doc="hardover, actuator_stuck, runaway: FRAME.SIGNAL of the command overridden at the plant"),
        Setting("fault.hardover", "max", choices=("max", "min"), doc="hardover: which end of the DBC range"),
        Setting("fault.runaway_per_s", 0.0, -1e9, 1e9, "", "runaway: rate of the command's ramp, its DBC unit per second"),
        Setting("fault.seed", 0, 0, 2**31 - 1, "", "jitter, noise, loss, bitflip, babble: random seed", integer=True),
        Setting("fault.fsw_restart_s", -1.0, -1.0, h, "s",
                "the fsw process is killed before this tick and a new one started (-1: never; hil run, two processes)"),
        Setting("fault.fsw_down_s", 0.0, 0.0, h, "s", "fsw restart: ticks without an fsw (the actuators hold their last command)"),
    ]


FAULT_KEYS = tuple(s.key for s in frame_fault_settings("rv_roll", ("RATE_SENSOR",), ("VALVE_CMD",),
                                                       "RATE_SENSOR.ROLL_RATE", "VALVE_CMD.VALVE", 1.0))


def frame_fault_values(values: dict) -> dict:
    """The ``fault.*`` values :class:`FrameFaults` reads, from a model's resolved settings."""
    return {k: values[k] for k in FAULT_KEYS}


def raw_range(signal) -> tuple[int, int]:
    """Raw integer range of a cantools signal: its DBC [min|max], within its bit field."""
    lo = -(1 << (signal.length - 1)) if signal.is_signed else 0
    hi = (1 << (signal.length - signal.is_signed)) - 1
    if signal.minimum is not None:
        lo = max(lo, round((signal.minimum - signal.offset) / signal.scale))
    if signal.maximum is not None:
        hi = min(hi, round((signal.maximum - signal.offset) / signal.scale))
    return lo, hi


class FrameFaults:
    """The faults of one run (module docstring); ``injected``: counts of what was done."""

    def __init__(self, faults: dict, codec, period_s: float) -> None:
        self.codec = codec
        self.frame = faults["fault.sensor_frame"]
        start = faults["fault.silence_from_s"]
        self._silence = ((round(start / period_s), round((start + faults["fault.silence_for_s"]) / period_s))
                         if start >= 0 else (-1, -1))
        self._corrupt_every = faults["fault.corrupt_every"]
        self._drop_every = faults["fault.drop_every"]
        self._count = 0
        self.injected = {"silenced": 0, "corrupted": 0, "dropped": 0, "altered": 0, "delayed": 0,
                         "duplicated": 0, "hardover": 0, "reordered": 0, "overridden": 0, "fsw_restarts": 0}
        self.legacy = start >= 0 or bool(self._corrupt_every) or bool(self._drop_every)
        from_s = faults["fault.from_s"]
        self.kind = faults["fault.kind"] if from_s >= 0 else "none"
        self._k0 = round(from_s / period_s)
        self._k1 = round((from_s + faults["fault.for_s"]) / period_s)
        self.period_s = period_s
        self.target, self.signal = faults["fault.signal"].split(".")
        if self.kind in ACTUATOR_KINDS:
            self.target, self.signal = faults["fault.actuator"].split(".")
        sig = codec.db.get_message_by_name(self.target).get_signal_by_name(self.signal)
        self._lo, self._hi = raw_range(sig)
        self._length, self._signed = sig.length, sig.is_signed
        self._scale = float(sig.scale)
        self._bias = faults["fault.bias"]
        self._drift = faults["fault.drift_per_s"]
        self._ticks = faults["fault.ticks"]
        self._every = faults["fault.every"]
        self._bits = faults["fault.bits"]
        self._recompute = faults["fault.e2e"] == "recompute"
        self._babble_own = faults["fault.babble_id"] == "own"
        self._babble_count = faults["fault.babble_count"]
        self._hard = self._hi if faults["fault.hardover"] == "max" else self._lo
        self._noise = faults["fault.noise"]
        self._loss = faults["fault.loss_pct"] / 100.0
        self._overtake = max(1, self._ticks)  # reorder: ticks a held frame is overtaken by
        self._runaway_counts = faults["fault.runaway_per_s"] * period_s / self._scale  # per tick
        self._rng = random.Random(faults["fault.seed"])
        self._stuck: int | None = None
        self._held: list[tuple[int, can.Message]] = []  # delay / jitter: a FIFO
        self._late: list[tuple[int, can.Message]] = []  # reorder: frames the later ones overtake
        self._release = -1
        self._n = 0  # frames of the target in the window
        message = codec.db.get_message_by_name(self.target)
        self._data_ids = bytes([int(message.dbc.attributes["E2EDataID"].value)] * 16)
        self._target_id = message.frame_id
        self._length_bytes = message.length
        self._on = self.legacy or self.kind != "none"
        restart = faults["fault.fsw_restart_s"]
        self.restart_tick = round(restart / period_s) if restart >= 0 else -1  #: -1: no fsw restart
        self.down_ticks = round(faults["fault.fsw_down_s"] / period_s) if restart >= 0 else 0
        self.rejoin_tick = self.restart_tick + self.down_ticks  #: the new fsw's first tick

    @property
    def active(self) -> bool:
        """Whether any fault is set for this run."""
        return self._on

    def _in_window(self, k: int) -> bool:
        return self.kind != "none" and self._k0 <= k < self._k1

    def _sat(self, raw: int) -> int:
        return self._lo if raw < self._lo else self._hi if raw > self._hi else raw

    # -- sensor side ---------------------------------------------------------------------

    def sensor_frames(self, name: str, signals: dict, k: int, stamp: float) -> tuple[can.Message, ...]:
        """The frames to put on the bus now for the sensor frame ``name`` of tick ``k``."""
        encode = self.codec.encode
        if not self._on or (name != self.frame and name != self.target):
            return (encode(name, signals, stamp),)
        window = name == self.target and self._in_window(k)
        if window and self.kind in SIGNAL_KINDS:
            self._alter_value(signals, k)
        flip_here = False
        if window and self.kind in ("bitflip", "duplicate", "reorder"):
            self._n += 1
            flip_here = self._n % self._every == 0
            if flip_here and self.kind == "bitflip" and self._recompute:
                self._flip_signal(signals)
        msg = encode(name, signals, stamp)
        if name == self.frame:
            if self._silence[0] <= k < self._silence[1]:
                self.injected["silenced"] += 1
                return ()
            self._count += 1
            if self._drop_every and self._count % self._drop_every == 0:
                self.injected["dropped"] += 1
                return ()
            if self._corrupt_every and self._count % self._corrupt_every == 0:
                msg.data[0] ^= 0x5A
                self.injected["corrupted"] += 1
        if not window:
            if self._held and name == self.target:  # the FIFO still holds earlier frames: wait behind them
                self._release = max(self._release, k)
                self._held.append((self._release, _copy(msg)))
                return ()
            return (msg,)
        kind = self.kind
        if kind in ("delay", "jitter"):
            hold = self._ticks if kind == "delay" else self._rng.randint(0, self._ticks)
            self._release = max(self._release, k + hold)
            if self._release > k:
                self.injected["delayed"] += 1
            self._held.append((self._release, _copy(msg)))
            return ()
        if kind == "loss" and self._rng.random() < self._loss:
            self.injected["dropped"] += 1
            return ()
        if flip_here and kind == "reorder":
            self.injected["reordered"] += 1
            self._late.append((k + self._overtake, _copy(msg)))
            return ()
        if flip_here and kind == "bitflip" and not self._recompute:
            for bit in self._rng.sample(range(8 * len(msg.data)), self._bits):
                msg.data[bit >> 3] ^= 1 << (bit & 7)
            self.injected["corrupted" if not e2e_p02_check(msg.data, self._data_ids) else "altered"] += 1
        if flip_here and kind == "duplicate":
            self.injected["duplicated"] += 1
            return (msg, _copy(msg))
        return (msg,)

    def _alter_value(self, signals: dict, k: int) -> None:
        raw = signals[self.signal]
        if self.kind == "stuck":
            if self._stuck is None:
                self._stuck = raw
            new = self._stuck
        elif self.kind == "bias":
            new = self._sat(raw + round(self._bias / self._scale))
        elif self.kind == "noise":
            new = self._sat(raw + round(self._rng.gauss(0.0, self._noise) / self._scale))
        else:
            new = self._sat(raw + round(self._drift * (k - self._k0) * self.period_s / self._scale))
        signals[self.signal] = new
        if new != raw or self.kind == "stuck":  # a bias / drift / noise of 0 counts (no frame it left as it was)
            self.injected["altered"] += 1

    def _flip_signal(self, signals: dict) -> None:
        n = self._length
        raw = signals[self.signal] & ((1 << n) - 1)
        for bit in self._rng.sample(range(n), self._bits):
            raw ^= 1 << bit
        if self._signed and raw >> (n - 1):
            raw -= 1 << n
        signals[self.signal] = raw
        self.injected["altered" if self._lo <= raw <= self._hi else "corrupted"] += 1

    def tick_frames(self, k: int, stamp: float) -> tuple[can.Message, ...] | list[can.Message]:
        """Frames to send at tick ``k`` after its sensor frames: held frames now due, babble."""
        if not self._held and not self._late and (self.kind != "babble" or not self._in_window(k)):
            return ()
        out = []
        while self._held and self._held[0][0] <= k:
            out.append(self._held.pop(0)[1])
        while self._late and self._late[0][0] <= k:
            out.append(self._late.pop(0)[1])
        if self.kind == "babble" and self._in_window(k):
            for _ in range(self._babble_count):
                out.append(self._babble(stamp))
        return out

    def _babble(self, stamp: float) -> can.Message:
        rng = self._rng
        data = bytearray(rng.getrandbits(8) for _ in range(self._length_bytes if self._babble_own else 8))
        if self._babble_own:
            while e2e_p02_check(data, self._data_ids):  # a random payload passes 1 time in 256: not babble
                data[0] ^= 0xFF
        self.injected["corrupted"] += 1
        return can.Message(arbitration_id=self._target_id if self._babble_own else FOREIGN_ID, data=data,
                           is_extended_id=False, timestamp=stamp)

    # -- actuator side -------------------------------------------------------------------

    def command(self, name: str, signals: dict, k: int) -> dict:
        """A received command frame's signals as the actuator sees them at tick ``k``."""
        if name != self.target or self.kind not in ACTUATOR_KINDS or not self._in_window(k):
            return signals
        if self.kind == "hardover":
            signals[self.signal] = self._hard
            self.injected["hardover"] += 1
            return signals
        if self._stuck is None:
            self._stuck = signals[self.signal]
        if self.kind == "actuator_stuck":
            signals[self.signal] = self._stuck
        else:
            signals[self.signal] = self._sat(self._stuck + round(self._runaway_counts * (k - self._k0)))
        self.injected["overridden"] += 1
        return signals


def _copy(msg: can.Message) -> can.Message:
    """A frame of its own: the codec reuses one Message per frame name (precompiled codec), so a
    frame held back past the next encode, or sent twice, is copied."""
    return can.Message(arbitration_id=msg.arbitration_id, data=bytearray(msg.data),
                       is_extended_id=msg.is_extended_id, timestamp=msg.timestamp)
