"""Input health: freshness of each input frame, integrity failures, and the failsafe decision.

Every input the app depends on has an :class:`InputMonitor` with a deadline in base ticks.
The app calls :meth:`InputMonitor.arrived` when a good frame of that input has arrived since
the previous tick and :meth:`InputMonitor.corrupt` when one failed its E2E check; once per tick
:meth:`InputMonitor.update` says whether the input may be used at that tick: it may not when
its newest sample is older than the deadline, or when a frame of it failed its check at this
tick (a corrupt frame is never used and also puts the app in its safe state for that tick).

A sample's age counts from the tick it was taken at, when its frame says so (``SAMPLE_TICK``,
passed to :meth:`arrived`): an old sample that arrives late is as stale as it is old. A frame
without a sample tick counts as taken at the tick it arrived for. A sample tick ahead of the
current tick by at most :data:`AHEAD_TICKS` (a plant clock running ahead in realtime) counts as
taken now; further ahead it is no sample (a stamp from the future: a corrupted sensor clock, or a
16-bit stamp frozen for half its wrap), and so is a frame repeating the stamp of the last
sample taken (equal in its low 16 bits: a frozen sensor clock, whose unwrapped stamp would
otherwise look new again every 65.5 s); both leave the input as it was: stale once its last
good sample is older than the deadline. Frames with room
for only the low 16 bits of the tick are unwrapped by :func:`sample_tick`.

Order: before it stores a frame's values the app asks :meth:`InputMonitor.accept`, which refuses a
sample older than, or the same as, the newest sample it accepted for that input (a frame
overtaken on the wire, a repeated stamp): its values are not stored, the input's freshness is
not touched, and it is counted (``out_of_order``). A stamp further ahead than
:data:`AHEAD_TICKS` is let through as before but does not become the newest (it would
otherwise refuse every good sample after it).
Counters of stale ticks, stale episodes, corrupt and out-of-order frames are kept for telemetry;
``corrupt_now`` says whether a frame failed its check at the last update (the FSW_ACK health
bit of the apps).
"""

from __future__ import annotations

#: a sample stamped up to this many ticks after the current one counts as taken now (1 s at 1 kHz:
#: a realtime plant starts and runs a few ticks ahead of the fsw, never this far)
AHEAD_TICKS = 1000
SAMPLE_MASK = 0xFFFF  #: a 16-bit SAMPLE_TICK holds the low 16 bits of the sample's tick (65.536 s at 1 kHz)
HALF_WRAP = 0x8000    #: samples up to this many ticks old (or ahead) are told apart


def sample_tick(now: int, low: int) -> int:
    """The full tick a sample stamped ``low`` (its tick's low 16 bits) was taken at, for a frame
    arriving for tick ``now``: the tick nearest ``now`` with those low bits, at most 32,767
    ticks before or 32,768 after it (0 at the earliest). A tick after ``now`` is a plant running
    ahead of the fsw (realtime mode, or ticks the fsw missed): :class:`InputMonitor` counts it
    as taken now. An age is misread only beyond 32.7 s at 1 kHz; every input deadline of the
    apps is at most 1 s, and a lockstep run's watchdog ends after 5 s without frames, so every
    sample older than its deadline is seen as stale. Integer only, allocation-free."""
    t = now - (((now - low + HALF_WRAP) & SAMPLE_MASK) - HALF_WRAP)
    return t if t > 0 else 0


class InputMonitor:
    """Freshness and integrity of one input. Integer tick arithmetic only."""

    __slots__ = ("name", "deadline_ticks", "last_tick", "_new", "_sample", "_stamp", "_bad", "healthy",
                 "corrupt_now", "stale_ticks", "stale_episodes", "corrupt_frames", "_newest", "out_of_order")

    def __init__(self, name: str, deadline_ticks: int) -> None:
        if deadline_ticks < 1:
            raise ValueError(f"{name}: deadline must be at least one tick")
        self.name = name
        self.deadline_ticks = deadline_ticks
        self.last_tick = -1
        self._new = False
        self._sample = -1
        self._stamp = -1   # the newest sample tick taken: a frame with the same stamp is no new sample
        self._bad = False
        self.healthy = False
        self.corrupt_now = False
        self.stale_ticks = 0
        self.stale_episodes = 0
        self.corrupt_frames = 0
        self._newest = -1  # the newest sample tick accepted (full tick), -1 before the first
        self.out_of_order = 0

    def accept(self, sample_tick: int, now: int) -> bool:
        """True when a frame whose sample was taken at ``sample_tick`` (full tick; -1: the
        frame does not say) may be stored for tick ``now``: it is newer than every sample
        accepted so far. False, and counted in ``out_of_order``, when it is older or the same
        (equal low 16 bits: a repeated stamp); the caller then drops the frame and does not
        call :meth:`arrived`. Integer only, allocation-free."""
        newest = self._newest
        if sample_tick < 0:
            return True
        if newest >= 0 and (sample_tick <= newest or not (sample_tick - newest) & SAMPLE_MASK):
            self.out_of_order += 1
            return False
        if sample_tick <= now + AHEAD_TICKS:
            self._newest = sample_tick
        return True

    def arrived(self, sample_tick: int = -1) -> None:
        """A good frame arrived; ``sample_tick``: the tick its sample was taken at, or -1 when
        the frame does not say (it then counts as taken at the next :meth:`update`)."""
        self._new = True
        self._sample = sample_tick

    def corrupt(self) -> None:
        self._bad = True
        self.corrupt_frames += 1

    def update(self, tick: int) -> bool:
        """Health of the input at ``tick``; call once per tick before the laws run."""
        if self._new:
            sample = self._sample
            if sample < 0:
                self.last_tick = tick
            elif self._stamp < 0 or (sample - self._stamp) & SAMPLE_MASK:   # a new stamp
                if sample <= tick:
                    self.last_tick = sample
                    self._stamp = sample
                elif sample <= tick + AHEAD_TICKS:
                    self.last_tick = tick
                    self._stamp = sample
            self._new = False
        fresh = self.last_tick >= 0 and tick - self.last_tick <= self.deadline_ticks
        ok = fresh and not self._bad
        self.corrupt_now = self._bad
        self._bad = False
        if not ok:
            self.stale_ticks += 1
            if self.healthy:
                self.stale_episodes += 1
        self.healthy = ok
        return ok
