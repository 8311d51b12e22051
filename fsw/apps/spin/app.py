"""The spinning-airframe autopilot app (seed 002): IMU and roll-angle frames to fin commands.

Inputs (DBC ``spin``), every base tick (1 kHz): ``IMU_ACC`` (body accelerations A_y, A_z in G,
2**-11 G per count), ``IMU_RATE`` (body rates Q, R, 2**-10 rad/s per count), both with the
sample's ``SAMPLE_TICK``, and ``ROLL`` (roll angle phi as BAM32, with its SAMPLE_TICK). Each
input is aged by its sample's tick (:func:`fsw.health.sample_tick`), not by its arrival. Output every
tick: ``FIN_CMD`` (body fin commands dP, dY at 2**-13 rad per count, mode, topology).

The four autopilots of :mod:`fsw.apps.spin.laws` are built at init; ``control.topology``
(``CTRL_TOPO``: 0 2B, 1 2R, 2 3B, 3 3R) selects the one that flies, and may change in flight
(the newly selected law goes on from its own held state: zero integrators if it never flew).
sin and cos of the BAM32 roll angle come from :mod:`fsw.trig` (Q2.30). The command is
``control.cmd_g`` G along the inertial (roll-stabilized) z axis from ``control.cmd_t0_s``.
The laws' fin limit (their clamp and the three-loop integrators' anti-windup) is
``CTRL_FIN_LIM``, read at start-up; a scenario sets it from the plant's ``actuator.limit_deg``
(:data:`PLANT_KEYS`).

Rate groups (base 1 kHz):

=========  =========  ==========================================================
group      divisor    task
=========  =========  ==========================================================
control    1          input health, mode, the selected autopilot
telemetry  1000/TLM   ATTITUDE, SERVO_OUTPUT_RAW (fins), NAMED_VALUE_FLOAT
heartbeat  1000       HEARTBEAT, SYS_STATUS, parameter and command service
=========  =========  ==========================================================

Modes (FIN_CMD.MODE): INIT until every input has been healthy once (fins centred); ACTIVE;
FAILSAFE while the IMU (either frame) or the roll angle is stale (older than
``HLTH_IMU_TMO``), fails its E2E check, carries a clear valid bit, or the two IMU frames carry
samples further apart than that deadline (``SAMPLE_TICK``): fins centred and the law not stepped (integrators held). Control
resumes on the next good sample. Every transition is counted, logged in ``events`` and sent
as STATUSTEXT.

Scaling: wire counts are lifted to the laws' Q11.20 inputs by exact left shifts
(:data:`ACC_LIFT`, :data:`RATE_LIFT`); the laws' Q11.20 fins leave as wire counts by one
round-to-nearest shift (:data:`FIN_SH`), saturated to the signal's 16 bits.
"""

from __future__ import annotations

import math

from fsw.apps.spin.laws import ACC_Q, FIN_Q, GAIN_NAMES, LAWS, RATE_Q, three_loop_table, two_loop_table
from fsw.apps.app_base import (BASE_HZ, MAV_SEVERITY_NOTICE, MAV_SEVERITY_WARNING, TELEMETRY_KEYS,
                               FlightApp, deadline_ticks, telemetry_rate_param, telemetry_rate_problem)
from fsw.contract import check_build
from fsw.executive import RateGroup
from fsw.health import InputMonitor, sample_tick
from fsw.params import BOOT, DESIGN, ParamDef, ParamTable
from fsw.trig import cos_q30, sin_q30

APP = "spin"
MODES = ("INIT", "ACTIVE", "FAILSAFE")
INIT, ACTIVE, FAILSAFE = 0, 1, 2
TOPOLOGIES = ("2B", "2R", "3B", "3R")  # CTRL_TOPO value -> topology name (FIN_CMD.TOPOLOGY)
GAIN_SETS = ("document", "design")     # CTRL_GAINS value -> gain set of the generated tables
HEALTH_ACC, HEALTH_RATE, HEALTH_ROLL = 1, 2, 4

ACC_WIRE_FRAC = 11   # IMU_ACC.AY/AZ: 2**-11 G per count
RATE_WIRE_FRAC = 10  # IMU_RATE.Q/R: 2**-10 rad/s per count
FIN_WIRE_FRAC = 13   # FIN_CMD.DP/DY: 2**-13 rad per count
ACC_LIFT = ACC_Q.frac_bits - ACC_WIRE_FRAC
RATE_LIFT = RATE_Q.frac_bits - RATE_WIRE_FRAC
FIN_SH = FIN_Q.frac_bits - FIN_WIRE_FRAC
_FIN_H = 1 << (FIN_SH - 1)
FIN_WIRE_MAX = (1 << 15) - 1
SAMPLE_MASK = 0xFFFF  # SAMPLE_TICK carries the low 16 bits of the sample's tick
BAM32_RAD = 2.0 * math.pi / 2.0 ** 32

PARAMS = [
    ParamDef("CTRL_TOPO", 3, 0, 3, "", "autopilot: 0 2B, 1 2R, 2 3B, 3 3R (two/three loop, body/roll-stabilized)",
             integer=True, choices=TOPOLOGIES),
    ParamDef("CTRL_GAINS", 0, 0, 1, "", "gain set of the tables: 0 document (printed), 1 design (LQR)",
             integer=True, apply=DESIGN, choices=GAIN_SETS),
    ParamDef("CMD_G", 0.5, -15.0, 15.0, "G", "acceleration command along inertial z (section IX: 0.5 and 5 G; "
             "inside the accelerometer's +-16 G and the atan airframe's 16.5 G)"),
    ParamDef("CTRL_FIN_LIM", 90.0, 1.0, 180.0, "deg", "body fin limit of the laws' clamp and the three-loop "
             "integrators' anti-windup: the plant's actuator.limit_deg (same range), given by the same scenario key",
             apply=BOOT),
    ParamDef("CMD_T0", 0.0, 0.0, 600.0, "s", "time the command steps on"),
    ParamDef("HLTH_IMU_TMO", 0.003, 0.001, 0.1, "s", "IMU / roll-angle frame deadline"),
    telemetry_rate_param(50),
]

#: scenario keys (``hil run --set``) that map onto parameters of this app
SCENARIO_KEYS = {
    "control.topology": "CTRL_TOPO", "control.gains": "CTRL_GAINS", "control.cmd_g": "CMD_G",
    "control.cmd_t0_s": "CMD_T0", "control.imu_deadline_s": "HLTH_IMU_TMO", **TELEMETRY_KEYS,
}

#: plant settings (scenario keys) the flight software is given too, as these parameters: the
#: actuator's limit is the laws' fin limit, so the two cannot disagree in a scenario run
PLANT_KEYS = {"actuator.limit_deg": "CTRL_FIN_LIM"}

RX_NAMES = ("TICK", "IMU_ACC", "IMU_RATE", "ROLL")

#: (frame, signal) -> the scale the laws are built for; build() refuses a DBC that differs
LAW_SCALES = {
    ("IMU_ACC", "AY"): 2.0 ** -ACC_WIRE_FRAC, ("IMU_ACC", "AZ"): 2.0 ** -ACC_WIRE_FRAC,
    ("IMU_RATE", "Q"): 2.0 ** -RATE_WIRE_FRAC, ("IMU_RATE", "R"): 2.0 ** -RATE_WIRE_FRAC,
    ("ROLL", "PHI"): 1.0, ("ROLL", "SAMPLE_TICK"): 1.0,
    ("IMU_ACC", "SAMPLE_TICK"): 1.0, ("IMU_RATE", "SAMPLE_TICK"): 1.0,
    ("FIN_CMD", "DP"): 2.0 ** -FIN_WIRE_FRAC, ("FIN_CMD", "DY"): 2.0 ** -FIN_WIRE_FRAC,
}
#: frame -> period the control group assumes (s)
LAW_PERIODS = {"IMU_ACC": 1.0 / BASE_HZ, "IMU_RATE": 1.0 / BASE_HZ, "ROLL": 1.0 / BASE_HZ,
               "FIN_CMD": 1.0 / BASE_HZ}


#: cross-parameter checks: the telemetry divisor only
check_params = telemetry_rate_problem


def new_param_table() -> ParamTable:
    return ParamTable(PARAMS, check_params)


def build(params: ParamTable, telemetry, codec, tables) -> "SpinApp":
    """The app for ``params`` with the gain tables ``tables`` (the generated module
    ``fsw.apps.spin.coefficients``, or one made for the run); refuses a DBC whose scales or
    cycle times differ from the laws', and tables made for another gain set."""
    check_build(codec, LAW_SCALES, LAW_PERIODS, params, tables)
    return SpinApp(params, telemetry, tables)


class SpinApp(FlightApp):
    """The app's state, tasks and frame mapping; driven by :class:`fsw.node.FswNode`."""

    rx_names = RX_NAMES
    MODES = MODES
    FLYING_MODES, FAILSAFE_MODE, HEALTHY_MODES = (ACTIVE,), FAILSAFE, (INIT, ACTIVE)

    def __init__(self, params: ParamTable, telemetry, tables) -> None:
        super().__init__(params, telemetry, tables)
        self.mode = INIT
        # raw inputs (wire integers), valid bits and sample ticks
        self.ay = self.az = self.q = self.r = 0
        self.phi = 0
        self.dphi = 0  # BAM32 counts from the previous roll sample (telemetry's roll rate)
        self.v_acc = self.v_rate = self.v_roll = 0
        self.s_acc = self.s_rate = -1
        self.acc_ok = self.rate_ok = self.roll_ok = 0
        self.seen_all = False
        self.azc = self.ayc = 0  # inertial command, Q11.20 G
        self.dp = self.dy = 0    # fin commands sent, Q11.20 rad
        two, three = two_loop_table(tables), three_loop_table(tables)
        v = params.values()
        self.fin_max = FIN_Q.from_float(math.radians(v["CTRL_FIN_LIM"]))  # laws' clamp, Q11.20 rad
        self.laws = tuple(LAWS[name](two if name[0] == "2" else three, self.fin_max) for name in TOPOLOGIES)
        self.topology = int(v["CTRL_TOPO"])
        self.law = self.laws[self.topology]
        self._set_command(v)
        deadline = deadline_ticks(v["HLTH_IMU_TMO"])
        self.mon_acc = InputMonitor("IMU accelerations", deadline)
        self.mon_rate = InputMonitor("IMU rates", deadline)
        self.mon_roll = InputMonitor("roll angle", deadline)
        self.monitors = {"IMU_ACC": self.mon_acc, "IMU_RATE": self.mon_rate, "ROLL": self.mon_roll}
        self.sample_mismatches = 0
        if telemetry is not None:
            for name in ("a_inplane", "a_outplane", "dP_deg", "dY_deg", "topology", "mode", "ctl_us"):
                telemetry.register_named_value(name)
        # the frame tx_frames returns: made once here, its values updated in place
        self._fin_cmd = {"MODE": INIT, "DP": 0, "DY": 0, "TOPOLOGY": 0}
        self._tx = (("FIN_CMD", self._fin_cmd),)
        self._start([
            RateGroup("control", self._control, 1, 0, budget_us=500),
            RateGroup("telemetry", self._telemetry, self.telemetry_divisor(), 0, budget_us=2000),
            RateGroup("heartbeat", self._heartbeat, BASE_HZ, 0, budget_us=5000),
        ])

    # -- parameters, applied between ticks ------------------------------------------------

    def _set_command(self, v: dict[str, float]) -> None:
        self.cmd_q = ACC_Q.from_float(v["CMD_G"])
        self.cmd_t0_tick = round(v["CMD_T0"] * BASE_HZ)

    def _apply(self, changed: set[str], v: dict[str, float]) -> None:
        """Between ticks: apply exactly the parameters that changed. Every law keeps its
        state; a topology change switches which of the four (already built) laws flies."""
        if changed & {"CMD_G", "CMD_T0"}:
            self._set_command(v)
        if "CTRL_TOPO" in changed:
            self.topology = int(v["CTRL_TOPO"])
            self.law = self.laws[self.topology]
        if "HLTH_IMU_TMO" in changed:
            for m in self.monitors.values():
                m.deadline_ticks = deadline_ticks(v["HLTH_IMU_TMO"])

    # -- inputs -----------------------------------------------------------------------------

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        mon = self.monitors.get(name)
        if mon is None:
            return
        t = sample_tick(self.tick + 1, signals["SAMPLE_TICK"])
        if not mon.accept(t, self.tick + 1):
            return  # older than the input's newest sample: out of order, not stored
        valid = signals.get("STATUS", 0) & 1
        if name == "IMU_ACC":
            self.ay, self.az, self.s_acc = signals["AY"], signals["AZ"], signals["SAMPLE_TICK"]
            self.v_acc = valid
        elif name == "IMU_RATE":
            self.q, self.r, self.s_rate = signals["Q"], signals["R"], signals["SAMPLE_TICK"]
            self.v_rate = valid
        elif name == "ROLL":
            phi = signals["PHI"]
            self.dphi = ((phi - self.phi + 0x80000000) & 0xFFFFFFFF) - 0x80000000
            self.phi = phi
            self.v_roll = valid
        mon.arrived(t)

    # -- tasks ------------------------------------------------------------------------------

    def _control(self, tick: int) -> None:
        """1 kHz group: health, mode, the selected autopilot (integers only)."""
        self.tick = tick
        self.acc_ok = 1 if (self.mon_acc.update(tick) and self.v_acc) else 0
        self.rate_ok = 1 if (self.mon_rate.update(tick) and self.v_rate) else 0
        self.roll_ok = 1 if (self.mon_roll.update(tick) and self.v_roll) else 0
        skew = (self.s_acc - self.s_rate) & SAMPLE_MASK
        dl = self.mon_acc.deadline_ticks
        same = skew <= dl or skew >= SAMPLE_MASK + 1 - dl
        if not same and self.acc_ok and self.rate_ok:
            self.sample_mismatches += 1
        ok = self.acc_ok and self.rate_ok and self.roll_ok and same
        if ok and not self.seen_all:
            self.seen_all = True
        if not ok:
            self.dp = self.dy = 0  # fins centred; the law is not stepped: integrators held
            mode = FAILSAFE if self.seen_all else INIT
            if mode != self.mode:
                self._announce(mode, tick)
            return
        if tick >= self.cmd_t0_tick:
            self.azc = self.cmd_q
        law = self.law
        phi = self.phi
        law.step(self.ay << ACC_LIFT, self.az << ACC_LIFT, self.q << RATE_LIFT, self.r << RATE_LIFT,
                 self.ayc, self.azc, sin_q30(phi), cos_q30(phi))
        self.dp = law.dp
        self.dy = law.dy
        if self.mode != ACTIVE:
            self._announce(ACTIVE, tick)

    def _announce(self, mode: int, tick: int) -> None:
        """A change of mode: STATUSTEXT and an event (not step code)."""
        if mode == FAILSAFE:
            lost = [n for n, ok in (("IMU accelerations", self.acc_ok), ("IMU rates", self.rate_ok),
                                    ("roll angle", self.roll_ok)) if not ok]
            if not lost:
                lost = ["IMU sample ticks disagree"]
            text = f"FAILSAFE: {', '.join(lost)} stale or corrupt: fins centred, integrators held"
        elif mode == ACTIVE:
            text = f"ACTIVE: autopilot {TOPOLOGIES[self.topology]}"
        else:
            text = "INIT: waiting for the IMU and roll angle"
        self.mode = mode
        self.mode_changes += 1
        self.log.record(tick, MAV_SEVERITY_WARNING if mode == FAILSAFE else MAV_SEVERITY_NOTICE, text)

    def in_and_out_of_plane_g(self) -> tuple[float, float]:
        """The measured acceleration in the roll-stabilized frame as (in-plane, out-of-plane)
        fractions of the command direction (G): in-plane along +z, out-of-plane
        ``Im((A_y + i A_z) / (i))`` = ``-A_y`` (telemetry, float)."""
        s, c = sin_q30(self.phi) * 2.0 ** -30, cos_q30(self.phi) * 2.0 ** -30
        ay, az = self.ay * 2.0 ** -ACC_WIRE_FRAC, self.az * 2.0 ** -ACC_WIRE_FRAC
        return s * ay + c * az, -(c * ay - s * az)

    def _send_telemetry(self, tlm, ms: int, tick: int) -> None:
        rate = 2.0 ** -RATE_WIRE_FRAC
        tlm.attitude(ms, (self.phi * BAM32_RAD + math.pi) % (2 * math.pi) - math.pi, 0.0, 0.0,
                     self.dphi * BAM32_RAD * BASE_HZ, self.q * rate, self.r * rate)
        fin = FIN_Q.lsb
        dp_deg, dy_deg = math.degrees(self.dp * fin), math.degrees(self.dy * fin)
        # SERVO_OUTPUT_RAW: 1500 us centred, 500 us per 90 deg of fin
        tlm.servo_output_raw(tick * 1000, (round(1500 + dp_deg * 500 / 90), round(1500 + dy_deg * 500 / 90)))
        inplane, outplane = self.in_and_out_of_plane_g()
        for name, value in (("a_inplane", inplane), ("a_outplane", outplane), ("dP_deg", dp_deg),
                            ("dY_deg", dy_deg), ("topology", float(self.topology)),
                            ("mode", float(self.mode)),
                            ("ctl_us", self.executive.groups[0].last_ns / 1e3)):
            tlm.named_value_float(ms, name, value)

    # -- outputs ----------------------------------------------------------------------------

    def tx_frames(self, tick: int):
        """Frames this app sends after the rate groups of ``tick`` ran: ``(name, signals)`` pairs
        of raw integers. The pairs and the dict are the app's own, made at init and updated in
        place: encode (or copy) them before the next tick."""
        m = FIN_WIRE_MAX
        p = (self.dp + _FIN_H) >> FIN_SH
        y = (self.dy + _FIN_H) >> FIN_SH
        p = m if p > m else (-m if p < -m else p)
        y = m if y > m else (-m if y < -m else y)
        cmd = self._fin_cmd
        cmd["MODE"] = self.mode
        cmd["DP"] = p
        cmd["DY"] = y
        cmd["TOPOLOGY"] = self.topology
        return self._tx

    def health_bits(self) -> int:
        return ((0 if self.acc_ok else HEALTH_ACC) | (0 if self.rate_ok else HEALTH_RATE)
                | (0 if self.roll_ok else HEALTH_ROLL))

    def stats(self) -> dict:
        return {"mode": MODES[self.mode], "mode_changes": self.mode_changes,
                "topology": TOPOLOGIES[self.topology],
                "gains": {name: list(getattr(self.tables, name)) for name in GAIN_NAMES},  # flown: (value, frac)
                **self.log.stats(),
                "inputs": self.input_stats(),
                "sample_mismatches": self.sample_mismatches,
                "timing": self.executive.stats(),
                "params": self.params.values()}
