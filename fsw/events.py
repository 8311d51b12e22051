"""The event log of an app: mode changes, detected failures, parameters applied.

An event is recorded where it happens, inside a rate group, at the cost of two list appends:
its ``(tick, text)`` is kept (the first :data:`KEPT` of a run, for ``fsw_stats.json``) and its
STATUSTEXT is queued. The queue is said to the ground station by :meth:`EventLog.flush`, which
the apps call from their telemetry and heartbeat groups: packing a MAVLink message, the UDP send
and the tlog write cost 0.1-0.4 ms, which a 1 kHz control group with a 200-500 us budget must not
pay (it did, on the first tick of every run: the INIT -> ACTIVE notice overran the budget). A
STATUSTEXT therefore reaches the ground station at the next telemetry or heartbeat group
after its event (within one telemetry period: 50 ms at the default 20 Hz); the event's own tick
is in the kept log. At most :data:`QUEUED` messages wait; more are counted as ``dropped``.

Deadline misses are said live the same way (:meth:`EventLog.deadlines`, once a second from the
heartbeat group): the run's count as NAMED_VALUE_FLOAT ``dl_miss`` and, when it grew, a WARNING
STATUSTEXT with the new misses.
"""

from __future__ import annotations

MAV_SEVERITY_WARNING = 4   #: MAVLink severity of a deadline-miss report

#: events kept per run for the stats (bounded memory over any run)
KEPT = 1000
#: STATUSTEXT messages waiting for the next flush, at most
QUEUED = 64


class EventLog:
    """Events of one app: ``events`` (tick, text) kept, STATUSTEXT queued for ``tlm``
    (a :class:`interfaces.mavlink.telemetry.TelemetryLink` or None: nothing queued)."""

    __slots__ = ("events", "queued", "dropped", "tlm", "misses_said")

    def __init__(self, tlm) -> None:
        self.events: list[tuple[int, str]] = []
        self.queued: list[tuple[int, str]] = []
        self.dropped = 0
        self.tlm = tlm
        self.misses_said = 0

    def record(self, tick: int, severity: int, text: str) -> None:
        """Keep the event (the first :data:`KEPT`) and queue its STATUSTEXT."""
        if len(self.events) < KEPT:
            self.events.append((tick, text))
        self.say(severity, text)

    def say(self, severity: int, text: str) -> None:
        """Queue a STATUSTEXT that is not an event of the run (e.g. parameters applied)."""
        if self.tlm is None:
            return
        if len(self.queued) < QUEUED:
            self.queued.append((severity, text))
        else:
            self.dropped += 1

    def deadlines(self, ms: int, total: int) -> None:
        """Once a second (heartbeat group): the run's deadline misses so far (``total``: rate
        groups over budget and cycles over their period) to the ground station, at ``ms`` of
        the run; a WARNING STATUSTEXT when they grew since the last call."""
        if self.tlm is None:
            return
        self.tlm.named_value_float(ms, "dl_miss", float(total))
        if total > self.misses_said:
            self.say(MAV_SEVERITY_WARNING, f"deadline: {total - self.misses_said} misses in the last "
                                           f"second ({total} since the start)")
            self.misses_said = total

    def flush(self) -> None:
        """Send the queued STATUSTEXT messages, oldest first (from a telemetry group)."""
        if self.queued:
            for severity, text in self.queued:
                self.tlm.statustext(severity, text)
            self.queued.clear()

    def stats(self, first: int = KEPT) -> dict:
        """The first ``first`` events (by default every kept one, so that a reader of
        ``fsw_stats.json`` knows the list was cut exactly when it has :data:`KEPT` events) and
        the count of STATUSTEXT messages not sent."""
        return {"events": [{"tick": t, "text": s} for t, s in self.events[:first]],
                "statustext_dropped": self.dropped}
