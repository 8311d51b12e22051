"""The reentry-vehicle roll control app (seed 000): frames to law inputs, law outputs to frames.

Inputs (DBC ``rv_roll``): ``RATE_SENSOR`` every tick (roll rate, deadline ``HLTH_RATE_TMO``),
``THRUST_AIR`` every 10th tick (thrust and q', for telemetry and the impulse estimate,
deadline ``HLTH_AUX_TMO``). Output: ``VALVE_CMD`` every tick.

Rate groups (base tick 1 kHz, the document's analog loop sampled 20 times faster than the
thruster lag tau = 0.05 s and 30 times faster than its dead times):

=========  =======  ============================================================
group      divisor  task
=========  =======  ============================================================
control    1        input health, failsafe decision, switching law, roll angle
telemetry  1000/TLM_HZ  ATTITUDE, NAMED_VALUE_FLOAT (p, u, thrust, q', impulse), SYS_STATUS
heartbeat  1000     HEARTBEAT, parameter and command service
=========  =======  ============================================================

Modes: INIT until the first healthy roll-rate frame, ACTIVE while it stays healthy, FAILSAFE
(valve off, law reset) whenever it is stale or corrupt; back to ACTIVE on the next good frame.
Every transition is counted and announced by STATUSTEXT.
"""

from __future__ import annotations

import math

from fsw.apps.app_base import (BASE_HZ, MAV_SEVERITY_NOTICE, MAV_SEVERITY_WARNING, TELEMETRY_KEYS,
                               FlightApp, deadline_ticks, telemetry_rate_param, telemetry_rate_problem)
from fsw.executive import RateGroup
from fsw.health import InputMonitor, sample_tick
from fsw.apps.rv_roll.roll_angle import RollAngleIntegrator
from fsw.apps.rv_roll.switching import RATE_Q, RollSwitchingConfig, RollSwitchingLaw
from fsw.params import ParamDef, ParamTable

APP = "rv_roll"
MODES = ("INIT", "ACTIVE", "FAILSAFE")
INIT, ACTIVE, FAILSAFE = 0, 1, 2

PARAMS = [
    ParamDef("CTRL_PA", 8.0, -200.0, 200.0, "rad/s", "switch: CCW pair on when p falls to pa"),
    ParamDef("CTRL_PB", 13.0, -200.0, 200.0, "rad/s", "switch: CCW pair off when p rises to pb"),
    ParamDef("CTRL_PC", 20.0, -200.0, 200.0, "rad/s", "switch: CW pair off when p falls to pc"),
    ParamDef("CTRL_PD", 25.0, -200.0, 200.0, "rad/s", "switch: CW pair on when p rises to pd"),
    ParamDef("CTRL_TSD", 0.0, 0.0, 1.0, "s", "switching dead time T_sd (eq 29-34)"),
    ParamDef("HLTH_RATE_TMO", 0.005, 0.001, 1.0, "s", "roll-rate frame freshness deadline"),
    ParamDef("HLTH_AUX_TMO", 0.05, 0.01, 5.0, "s", "thrust/air-data frame freshness deadline"),
    telemetry_rate_param(50),
]

#: scenario keys (``hil run --set``) that map onto parameters of this app
SCENARIO_KEYS = {
    "control.pa": "CTRL_PA", "control.pb": "CTRL_PB", "control.pc": "CTRL_PC",
    "control.pd": "CTRL_PD", "control.switch_dead_time_s": "CTRL_TSD",
    "control.rate_deadline_s": "HLTH_RATE_TMO", "control.aux_deadline_s": "HLTH_AUX_TMO",
    **TELEMETRY_KEYS,
}


def check_params(v: dict[str, float]) -> str | None:
    """Cross-parameter checks: threshold order, representable dead time, telemetry divisor."""
    ticks = v["CTRL_TSD"] * BASE_HZ
    if abs(ticks - round(ticks)) > 1e-6:
        return (f"CTRL_TSD={v['CTRL_TSD']:g} s is not a whole number of {1000 // BASE_HZ} ms base ticks "
                f"(the delay line runs at the base rate: {math.floor(ticks) / BASE_HZ:g} or "
                f"{math.ceil(ticks) / BASE_HZ:g} s)")
    try:
        RollSwitchingConfig(v["CTRL_PA"], v["CTRL_PB"], v["CTRL_PC"], v["CTRL_PD"],
                            round(v["CTRL_TSD"] * BASE_HZ))
    except ValueError as exc:
        return str(exc)
    return telemetry_rate_problem(v)


def new_param_table() -> ParamTable:
    return ParamTable(PARAMS, check_params)


RX_NAMES = ("TICK", "RATE_SENSOR", "THRUST_AIR")


def build(params: ParamTable, telemetry, codec, tables=None) -> "RvRollApp":
    """The app for ``params``, with the DBC's scales (read from ``codec``) checked against the law's.
    This app has no designed tables (its thresholds are parameters): ``tables`` is None."""
    return RvRollApp(params, telemetry, rate_scale=codec.scale("RATE_SENSOR", "ROLL_RATE"),
                     thrust_scale=codec.scale("THRUST_AIR", "THRUST"),
                     qbar_scale=codec.scale("THRUST_AIR", "QBAR"),
                     aux_period_s=codec.cycle_time_s("THRUST_AIR"))


class RvRollApp(FlightApp):
    """The app's state, tasks and frame mapping; driven by :class:`fsw.node.FswNode`."""

    rx_names = RX_NAMES
    MODES = MODES
    FLYING_MODES, FAILSAFE_MODE, HEALTHY_MODES = (ACTIVE,), FAILSAFE, (INIT, ACTIVE)

    def __init__(self, params: ParamTable, telemetry=None, rate_scale: float = RATE_Q.lsb,
                 thrust_scale: float = 0.01, qbar_scale: float = 2.0, aux_period_s: float = 0.01) -> None:
        if rate_scale != RATE_Q.lsb:
            raise ValueError(f"DBC roll-rate scale {rate_scale} differs from the law's {RATE_Q.lsb}")
        super().__init__(params, telemetry)
        self._thrust_scale = thrust_scale
        self._qbar_scale = qbar_scale
        self._impulse_lsb = thrust_scale * aux_period_s  # lbf s per unit of impulse_raw
        self.angle = RollAngleIntegrator(self.period_s)
        self.mode = INIT
        self.p_raw = 0
        self.rate_valid = False
        self.thrust_raw = 0
        self.qbar_raw = 0
        self.impulse_raw = 0  # sum of 2|f| over THRUST_AIR frames, units of thrust LSB * frame
        self.u = 0
        # the frames tx_frames returns: made once here, their values updated in place
        self._valve_cmd = {"MODE": INIT, "VALVE": 0}
        self._tx = (("VALVE_CMD", self._valve_cmd),)
        self.law = RollSwitchingLaw(self._switch_config())
        self.rate_in = InputMonitor("roll rate", self._deadline("HLTH_RATE_TMO"))
        self.aux_in = InputMonitor("thrust/air data", self._deadline("HLTH_AUX_TMO"))
        self.monitors = {"RATE_SENSOR": self.rate_in, "THRUST_AIR": self.aux_in}
        self._misses_seen = 0
        self._start([
            RateGroup("control", self._control, 1, 0, budget_us=200),
            RateGroup("telemetry", self._telemetry, self.telemetry_divisor(), 0, budget_us=2000),
            RateGroup("heartbeat", self._heartbeat, BASE_HZ, 0, budget_us=5000),
        ], status_monitors=(self.rate_in,))

    # -- parameters, applied between ticks ------------------------------------------------

    def _switch_config(self) -> RollSwitchingConfig:
        p = self.params
        return RollSwitchingConfig(p.get("CTRL_PA"), p.get("CTRL_PB"), p.get("CTRL_PC"),
                                   p.get("CTRL_PD"), round(p.get("CTRL_TSD") * BASE_HZ))

    def _deadline(self, name: str) -> int:
        return deadline_ticks(self.params.get(name))

    def _apply(self, changed: set[str], v: dict[str, float]) -> None:
        """Between ticks (:meth:`FlightApp.apply_param_changes`): apply exactly the
        parameters that changed, by the integer quantities they amount to; the switch state,
        the health monitors and every counter are kept."""
        if changed & {"CTRL_PA", "CTRL_PB", "CTRL_PC", "CTRL_PD", "CTRL_TSD"}:
            self.law.configure(self._switch_config())
        if "HLTH_RATE_TMO" in changed:
            self.rate_in.deadline_ticks = self._deadline("HLTH_RATE_TMO")
        if "HLTH_AUX_TMO" in changed:
            self.aux_in.deadline_ticks = self._deadline("HLTH_AUX_TMO")

    # -- inputs -----------------------------------------------------------------------------

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        """A decoded frame (raw integers): stored for the next control tick; builds nothing."""
        if name == "RATE_SENSOR":
            if not self.rate_in.accept(signals["SAMPLE_TICK"], self.tick + 1):
                return  # older than the newest sample taken: out of order, not stored
            self.p_raw = signals["ROLL_RATE"]
            self.rate_valid = signals["STATUS"] & 1 != 0
            self.rate_in.arrived(signals["SAMPLE_TICK"])  # aged from when it was sampled
        elif name == "THRUST_AIR":
            if not self.aux_in.accept(sample_tick(self.tick + 1, signals["SAMPLE_TICK"]), self.tick + 1):
                return
            self.thrust_raw = signals["THRUST"]
            self.qbar_raw = signals["QBAR"]
            self.impulse_raw += 2 * abs(self.thrust_raw)
            self.aux_in.arrived(sample_tick(self.tick + 1, signals["SAMPLE_TICK"]))  # low 16 bits

    # -- tasks ------------------------------------------------------------------------------

    def _control(self, tick: int) -> None:
        """1 kHz group: input health, failsafe decision, switching law, roll angle. Integer
        only and allocation-free on every tick that keeps the mode
        (``tests/fsw/apps/rv_roll/test_step_proofs.py``); a tick that changes it (an event)
        goes through :meth:`_set_mode`, which builds the STATUSTEXT."""
        self.tick = tick
        healthy = self.rate_in.update(tick) and self.rate_valid
        self.aux_in.update(tick)
        if healthy:
            self.u = self.law.step(self.p_raw)
            self.angle.step(self.p_raw)
            if self.mode != ACTIVE:
                self._set_mode(ACTIVE, tick)
        else:
            self.u = 0
            if self.mode == ACTIVE or (self.mode == INIT and tick >= self.rate_in.deadline_ticks):
                self.law.reset()
                self._set_mode(FAILSAFE, tick)

    def _set_mode(self, mode: int, tick: int) -> None:
        if mode == self.mode:
            return
        if mode == FAILSAFE:
            why = "stale" if self.rate_in.last_tick < 0 or tick - self.rate_in.last_tick > self.rate_in.deadline_ticks \
                else "corrupt or invalid"
            text = f"FAILSAFE: roll rate {why}, thrusters off"
            severity = MAV_SEVERITY_WARNING
        else:
            text = f"{MODES[mode]}: roll control on"
            severity = MAV_SEVERITY_NOTICE
        self.mode = mode
        self.mode_changes += 1
        self.log.record(tick, severity, text)

    def _send_telemetry(self, tlm, ms: int, tick: int) -> None:
        p = self.p_raw * RATE_Q.lsb
        tlm.attitude(ms, RollAngleIntegrator.to_rad(self.angle.phi), 0.0, 0.0, p, 0.0, 0.0)
        tlm.named_value_float(ms, "p", p)
        tlm.named_value_float(ms, "u", float(self.u))
        tlm.named_value_float(ms, "thrust", self.thrust_raw * self._thrust_scale)
        tlm.named_value_float(ms, "qbar", self.qbar_raw * self._qbar_scale)
        tlm.named_value_float(ms, "impulse", self.impulse_raw * self._impulse_lsb)
        tlm.named_value_float(ms, "mode", float(self.mode))

    # -- outputs ----------------------------------------------------------------------------

    def tx_frames(self, tick: int):
        """Frames this app sends after the rate groups of ``tick`` ran: ``(name, signals)``
        pairs of raw integers. The pairs and dicts are the app's own, made at init and
        updated in place: encode (or copy) them before the next tick."""
        cmd = self._valve_cmd
        cmd["MODE"] = self.mode
        cmd["VALVE"] = self.u
        return self._tx

    def health_bits(self) -> int:
        """FSW_ACK.HEALTH of this tick (DBC): bit 0 roll rate unusable, bit 1 a roll-rate frame
        failed its E2E check, bit 2 thrust/air data stale, bit 3 a rate group overran its budget
        (since the previous call: the node calls this once per tick)."""
        misses = 0
        for g in self.executive.groups:
            misses += g.misses
        overrun = misses != self._misses_seen
        self._misses_seen = misses
        return ((0 if self.rate_in.healthy else 1) | (2 if self.rate_in.corrupt_now else 0)
                | (0 if self.aux_in.healthy else 4) | (8 if overrun else 0))

    def stats(self) -> dict:
        return {"mode": MODES[self.mode], "mode_changes": self.mode_changes,
                **self.log.stats(),
                "rate_stale_ticks": self.rate_in.stale_ticks,
                "rate_stale_episodes": self.rate_in.stale_episodes,
                "rate_corrupt_frames": self.rate_in.corrupt_frames,
                "aux_stale_ticks": self.aux_in.stale_ticks,
                "out_of_order": {m.name: m.out_of_order for m in (self.rate_in, self.aux_in)},
                "impulse_estimate_lbf_s": self.impulse_raw * self._impulse_lsb,
                "params": self.params.values()}
