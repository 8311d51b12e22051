"""What the four flight apps share outside their step code: base rate, telemetry-rate
parameter, deadlines in ticks, the between-ticks parameter service, event log, telemetry and
heartbeat groups, input statistics.

An app (``fsw.apps.<app>.app``) subclasses :class:`FlightApp`, sets up its own laws, inputs and
frames in ``__init__`` and starts its rate groups with :meth:`FlightApp._start`. It writes only
what is its own: ``on_input``, its control tasks, ``tx_frames``, ``health_bits``, ``_apply``
(the parameters that changed, between ticks), ``_send_telemetry`` and ``stats``.

Nothing here sits on the per-tick path except the first two lines of
:meth:`FlightApp.apply_param_changes`, which the executive calls after every tick (bound once
at start-up; it returns at once unless a parameter changed, see ``tests/fsw/apps/*/
test_step_proofs.py``) and :meth:`FlightApp.on_corrupt` (a frame that failed its E2E check).
The tasks an app's groups run are the app's own methods, called directly by the executive.
"""

from __future__ import annotations

from fsw.events import EventLog
from fsw.executive import Executive
from fsw.params import ParamDef

BASE_HZ = 1000   #: base tick of every app (Hz): the bench's lockstep tick
MAV_SEVERITY_WARNING, MAV_SEVERITY_NOTICE, MAV_SEVERITY_INFO = 4, 5, 6   #: MAVLink common.xml

#: the scenario key of the telemetry rate (``hil run --set``), the same in every app
TELEMETRY_KEYS = {"telemetry.rate_hz": "TLM_HZ"}


def telemetry_rate_param(default_hz: int) -> ParamDef:
    """``TLM_HZ``: the MAVLink stream rate of the app's telemetry group (Hz, 1..100, a
    divisor of :data:`BASE_HZ`; :func:`telemetry_rate_problem` checks that)."""
    return ParamDef("TLM_HZ", default_hz, 1, 100, "Hz", "telemetry stream rate (must divide 1000)",
                    integer=True)


def telemetry_rate_problem(v: dict[str, float]) -> str | None:
    """Why ``TLM_HZ`` cannot be flown (it does not divide the base rate), or None."""
    if BASE_HZ % int(v["TLM_HZ"]):
        return f"TLM_HZ={v['TLM_HZ']:g} must divide the base rate {BASE_HZ} Hz"
    return None


def deadline_ticks(seconds: float) -> int:
    """A freshness deadline in seconds as base ticks (at least one)."""
    return max(1, round(seconds * BASE_HZ))


class FlightApp:
    """State and services every app has; driven by :class:`fsw.node.FswNode`.

    Class attributes an app sets for its heartbeat group (once a second):

    * ``MODES``: mode names (HEARTBEAT custom mode), indexed by ``self.mode``;
    * ``FLYING_MODES``: modes reported as MAV_STATE_ACTIVE; ``FAILSAFE_MODE``: the mode
      reported as failsafe; ``HEALTHY_MODES``: modes SYS_STATUS calls healthy;
    * ``LOAD_GROUP``, ``LOAD_HZ``: the rate group whose last run time is the SYS_STATUS load
      (permille of its period, at that group's rate in Hz);
    """

    MODES: tuple[str, ...] = ()
    FLYING_MODES: tuple[int, ...] = ()
    FAILSAFE_MODE = -1
    HEALTHY_MODES: tuple[int, ...] = ()
    LOAD_GROUP = 0
    LOAD_HZ = BASE_HZ

    def __init__(self, params, telemetry, tables=None) -> None:
        self.params = params
        self.tables = tables
        self.tlm = telemetry
        self.period_s = 1.0 / BASE_HZ
        self.tick = -1
        self.mode_changes = 0
        self.log = EventLog(telemetry)
        self.events = self.log.events  # (tick, text), the first KEPT of the run
        self.param_changes = []  # (tick, {id: value}) of every change applied in flight (hil replay)
        self.param_journal = None  # fsw.param_journal.ParamJournal of --param-journal (set by fsw.main)

    def _start(self, groups, status_monitors=None) -> None:
        """Start-up's last step: the executive over ``groups`` (the parameter service between
        ticks), the monitors SYS_STATUS counts (default every one in ``self.monitors``), and
        the parameter table put in flight (BOOT and DESIGN parameters refused from now on)."""
        self.status_monitors = tuple(self.monitors.values()) if status_monitors is None else status_monitors
        self._status_inputs = max(1, len(self.status_monitors))
        self.executive = Executive(groups, between_ticks=self.apply_param_changes)
        self.params.start_flight()
        self.params_start = self.params.values()  # the values flown from the first tick (hil replay)

    def telemetry_divisor(self) -> int:
        """Base ticks between two runs of the telemetry group, from ``TLM_HZ``."""
        return BASE_HZ // int(self.params.get("TLM_HZ"))

    # -- parameters, applied between ticks ------------------------------------------------

    def apply_param_changes(self) -> None:
        """Between ticks (after the rate groups, outside their budgets): the app applies
        exactly the parameters that changed (:meth:`_apply`), the telemetry group takes a new
        ``TLM_HZ``, and a STATUSTEXT lists them. Returns at once when nothing changed."""
        if not self.params.pending:
            return
        changed = self.params.take_changes()
        values = self.params.values()
        self._apply(changed, values)
        change = {n: values[n] for n in sorted(changed)}
        self.param_changes.append((self.executive.tick, change))
        if self.param_journal is not None:
            self.param_journal.change(self.executive.tick, change)
        if "TLM_HZ" in changed:
            self.executive.set_divisor("telemetry", self.telemetry_divisor())
        self.log.say(MAV_SEVERITY_INFO, "parameters applied: " + " ".join(sorted(changed)))

    def _apply(self, changed: set[str], v: dict[str, float]) -> None:
        """The app's part of :meth:`apply_param_changes` (``v``: every value)."""
        raise NotImplementedError

    # -- inputs -----------------------------------------------------------------------------

    def on_corrupt(self, name: str) -> None:
        """A frame of input ``name`` failed its E2E check: its monitor counts it."""
        mon = self.monitors.get(name)
        if mon is not None:
            mon.corrupt()

    # -- ground station -----------------------------------------------------------------------

    def _telemetry(self, tick: int) -> None:
        """Telemetry group: queued STATUSTEXT first, then the app's stream at ``ms`` of the run,
        then the parameter and command service (``poll``, bounded: junk cannot starve it)."""
        tlm = self.tlm
        if tlm is None:
            return
        self.log.flush()
        self._send_telemetry(tlm, tick * 1000 // BASE_HZ, tick)
        tlm.poll()

    def _send_telemetry(self, tlm, ms: int, tick: int) -> None:
        raise NotImplementedError

    def _heartbeat(self, tick: int) -> None:
        """Heartbeat group (1 Hz): STATUSTEXT, deadline misses, HEARTBEAT, SYS_STATUS (load of
        ``LOAD_GROUP``, corrupt frames and drop rate of ``status_monitors``), then the
        parameter and command service (``poll``)."""
        tlm = self.tlm
        if tlm is None:
            return
        self.log.flush()
        self.log.deadlines(tick * 1000 // BASE_HZ, self.executive.misses_total)
        mode = self.mode
        tlm.heartbeat(self.MODES[mode], mode in self.FLYING_MODES, mode == self.FAILSAFE_MODE)
        load = self.executive.groups[self.LOAD_GROUP].last_ns * self.LOAD_HZ // 1_000_000
        corrupt = sum(m.corrupt_frames for m in self.status_monitors)
        stale = sum(m.stale_ticks for m in self.status_monitors)
        tlm.sys_status(mode in self.HEALTHY_MODES, min(1000, load), corrupt,
                       min(10000, stale * 1000 // (self._status_inputs * (tick + 1))))
        tlm.poll()

    # -- statistics -----------------------------------------------------------------------

    def input_stats(self) -> dict:
        """Per input frame (``self.monitors``): stale ticks and episodes, corrupt frames, frames
        refused out of order (``fsw_stats.json``)."""
        return {name: {"stale_ticks": m.stale_ticks, "stale_episodes": m.stale_episodes,
                       "corrupt_frames": m.corrupt_frames, "out_of_order": m.out_of_order}
                for name, m in self.monitors.items()}
