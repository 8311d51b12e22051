"""The landing roll-out directional control app (seed 001): frames to the law chain and back.

Inputs (DBC ``rollout``): ``WHEEL_SPEED`` (main wheels), ``WHEEL_NOSE``, ``BRAKE_PRESS``,
``STEER_POS`` every base tick (deadline ``HLTH_FAST_TMO``), ``INS_NAV`` (heading, yaw rate),
``INS_VEL`` (ground speed) and ``INS_POS`` (centre-line offset, distance) every 10th tick
(``HLTH_INS_TMO``). Every input is aged from its own ``SAMPLE_TICK`` (the low 16 bits of the
plant tick it was sampled at, :func:`sample_tick`): a late old sample is as stale as it is old.
Outputs every tick: ``VALVE_CMD`` (spool commands, mode), ``STEER_CMD`` (nose-wheel and rudder
angles, active axes). The laws are one :class:`fsw.apps.rollout.chain.RolloutChain` held in
``self.chain``; a test swaps it for the float reference (same methods and attributes).

Rate groups (base 1 kHz, Table 4.1):

=========  =========  ===============================================================
group      divisor    task
=========  =========  ===============================================================
guidance   10         ground path (INS offset -> heading command), 100 Hz
control    1          input health, modes, heading (3 axes), antiskid, pressure loops
telemetry  1000/TLM   ATTITUDE, NAMED_VALUE_FLOAT (loop internals, group timing)
heartbeat  1000       HEARTBEAT, SYS_STATUS, parameter and command service
=========  =========  ===============================================================

Modes (VALVE_CMD.MODE): INIT until every input has been healthy once; ACTIVE with all inputs
and all three axes; DEGRADED while the INS is lost (steering and rudder neutral, no
differential braking, symmetric antiskid braking goes on), an axis is disabled by parameter
or the steering is detected failed, or the steering feedback is lost (the steering monitor
is then suspended); SAFE while wheel speeds or brake pressures are lost (both spools to the
return port: brakes released, no wheel can lock). Every transition is counted, logged in
``events`` and sent as STATUSTEXT; recovery is automatic once the input is back.

Steering failure detection: a fixed-point model of the steering actuator
``H_steer = 2700/((s+20)(s+135))`` (Tustin at 1 kHz) runs on the command; when the measured
angle (``STEER_POS.DELTA_S``) differs from the model by more than ``STR_FAIL_TOL`` for
``STR_FAIL_TIME`` the steering axis is declared failed (latched): its command goes to zero.
"""

from __future__ import annotations


from fsw.apps.app_base import (BASE_HZ, MAV_SEVERITY_NOTICE, MAV_SEVERITY_WARNING, TELEMETRY_KEYS,
                               FlightApp, deadline_ticks, telemetry_rate_param, telemetry_rate_problem)
from fsw.contract import check_build
from fsw.executive import RateGroup
from fsw.health import InputMonitor, sample_tick
from fsw.apps.rollout.antiskid import TORQUE_Q, WHEEL_LSB
from fsw.apps.rollout.brake_pressure import PRESS_FRAC, PRESS_LSB_BAR, SPOOL_LSB_M
from fsw.apps.rollout.ground_path import OFFSET_LSB_M
from fsw.apps.rollout.heading import (ANGLE_LSB_RAD, AXIS_DIFF, AXIS_RUDDER, AXIS_STEER, HEADING_LSB_RAD,
                              PSI_FINE_LSB_RAD)
from fsw.apps.rollout.heading_estimate import RATE_LSB_RAD_S, HeadingEstimator
from fsw.apps.rollout.chain import ChainConfig, RolloutChain
from fsw.apps.rollout.steering_monitor import SteeringMonitor
from fsw.apps.rollout.touchdown import TouchdownDetector
from fsw.apps.rollout.wheel_reference import VX_LSB_MPS, SpeedReference
from fsw.params import DESIGN, ParamDef, ParamTable

APP = "rollout"
MODES = ("INIT", "ACTIVE", "DEGRADED", "SAFE")
INIT, ACTIVE, DEGRADED, SAFE = 0, 1, 2, 3
GUIDANCE_HZ = 100         #: Table 4.1: ground path loop (INS rate)
GUIDANCE_DIV = BASE_HZ // GUIDANCE_HZ
HEALTH_WHEELS, HEALTH_PRESS, HEALTH_INS, HEALTH_STEER_FAIL = 1, 2, 4, 8
#: reasons behind the mode (bits, internal)
WHY_WHEELS, WHY_PRESS, WHY_INS, WHY_STEER_FAILED, WHY_STEER_POS, WHY_DISABLED = 1, 2, 4, 8, 16, 32
WHY_NOSE_FAILED, WHY_NO_REF, WHY_VEL, WHY_NOSE_LOST = 64, 128, 256, 512
AXES_ALL = 7

PARAMS = [
    ParamDef("AX_STEER_EN", 1, 0, 1, "", "nose-wheel steering axis enabled", integer=True),
    ParamDef("AX_RUDDER_EN", 1, 0, 1, "", "rudder axis enabled", integer=True),
    ParamDef("AX_DIFF_EN", 1, 0, 1, "", "differential-brake axis enabled", integer=True),
    ParamDef("CTRL_BRAKE_ON", 2.0, 0.0, 600.0, "s", "brake-on time after the detected touchdown, ch. 5"),
    ParamDef("CTRL_SLIP", 0.1, 0.02, 0.3, "", "antiskid slip-ratio target (ch. 5)"),
    ParamDef("AS_KP", 60.0, 0.0, 2000.0, "N m s/rad", "antiskid proportional gain"),
    ParamDef("AS_RISE", 10000.0, 100.0, 1e6, "N m/s", "fastest rise of the antiskid torque allowance"),
    ParamDef("AS_RE", 0.256, 0.15, 0.5, "m", "main-wheel loaded rolling radius (speed reference)"),
    ParamDef("AS_RN", 0.2605, 0.15, 0.5, "m", "nose-wheel loaded rolling radius (speed reference)"),
    ParamDef("AS_NOSE_TOL", 0.1, 0.02, 0.5, "", "nose wheel vs INS speed: relative tolerance"),
    ParamDef("AS_KI", 1500.0, 1.0, 100000.0, "N m/rad", "antiskid integral gain"),
    ParamDef("BRK_TMAX", 4000.0, 100.0, 4000.0, "N m", "brake torque demand limit (Table 4.3)"),
    ParamDef("BRK_NFACES", 2, 1, 8, "", "friction faces Nd of the brake torque map", integer=True),
    ParamDef("BRK_PZTP", 15.0, 0.0, 50.0, "bar", "zero-torque pressure (Table 4.3)"),
    ParamDef("HDG_ROLLOFF", 200.0, 2.0, 400.0, "Hz", "roll-off pole of the heading controllers",
             apply=DESIGN),
    ParamDef("STR_LIM", 0.1047, 0.01, 1.0, "rad", "nose-wheel steering command limit (the actuator travel, Fig 4.18)",
             apply=DESIGN),
    ParamDef("RUD_LIM", 0.4363, 0.01, 1.0, "rad", "rudder command limit",
             apply=DESIGN),
    ParamDef("DIFF_LIM", 4000.0, 0.0, 8000.0, "N m", "differential brake torque demand limit",
             apply=DESIGN),
    ParamDef("GP_CMD_TAU", 0.05, 0.0, 0.5, "s", "lag of the heading command (0: none)"),
    ParamDef("GP_PSI_SLEW", 0.0175, 0.001, 1.0, "rad/s", "fastest change of the ground path's heading command"),
    ParamDef("GP_PSI_WN", 2.0, 0.1, 50.0, "rad/s", "heading reference: natural frequency of the engagement transition (from the measured heading)"),
    ParamDef("TRK_KV", 0.02, 0.0, 1.0, "rad s/m", "spin-up track demand: heading per lateral velocity (0: none)"),
    ParamDef("TRK_LIM", 0.01745, 0.001, 0.2, "rad", "spin-up track demand limit"),
    ParamDef("GP_PSI_LIM", 0.01745, 0.001, 0.2, "rad", "ground-path heading command limit (4.2)"),
    ParamDef("STR_FAIL_TOL", 0.0175, 0.002, 0.5, "rad", "steering monitor: model-vs-measured tolerance"),
    ParamDef("STR_RATE", 0.2269, 0.01, 5.0, "rad/s", "steering actuator slew limit (monitor model, Fig 4.18)"),
    ParamDef("STR_SAT", 0.1047, 0.01, 1.0, "rad", "steering actuator travel (monitor model, Fig 4.18)"),
    ParamDef("STR_FAIL_TIME", 0.3, 0.01, 5.0, "s", "steering monitor: time beyond tolerance"),
    ParamDef("HLTH_FAST_TMO", 0.003, 0.001, 0.1, "s", "wheel/pressure/steer frame deadline"),
    ParamDef("HLTH_INS_TMO", 0.03, 0.01, 1.0, "s", "INS frame deadline"),
    telemetry_rate_param(20),
]

#: scenario keys (``hil run --set``) that map onto parameters of this app
SCENARIO_KEYS = {
    "control.steer_enable": "AX_STEER_EN", "control.rudder_enable": "AX_RUDDER_EN",
    "control.diffbrake_enable": "AX_DIFF_EN", "control.brake_on_s": "CTRL_BRAKE_ON",
    "control.slip_target": "CTRL_SLIP", "control.antiskid_kp": "AS_KP",
    "control.antiskid_ki": "AS_KI", "control.antiskid_rise_nm_s": "AS_RISE", "control.brake_torque_max_nm": "BRK_TMAX",
    "control.brake_friction_faces": "BRK_NFACES", "control.zero_torque_pressure_bar": "BRK_PZTP",
    "control.heading_rolloff_hz": "HDG_ROLLOFF", "control.steer_limit_rad": "STR_LIM",
    "control.rudder_limit_rad": "RUD_LIM", "control.diff_torque_limit_nm": "DIFF_LIM",
    "control.psi_cmd_limit_rad": "GP_PSI_LIM", "control.psi_cmd_tau_s": "GP_CMD_TAU", "control.psi_slew_rad_s": "GP_PSI_SLEW", "control.psi_ref_wn_rad_s": "GP_PSI_WN",
    "control.track_gain_rad_per_mps": "TRK_KV", "control.track_limit_rad": "TRK_LIM", "control.steer_fail_tol_rad": "STR_FAIL_TOL",
    "control.steer_fail_time_s": "STR_FAIL_TIME", "control.fast_deadline_s": "HLTH_FAST_TMO",
    "control.ins_deadline_s": "HLTH_INS_TMO", **TELEMETRY_KEYS,
}

RX_NAMES = ("TICK", "WHEEL_SPEED", "WHEEL_NOSE", "BRAKE_PRESS", "STEER_POS", "INS_NAV", "INS_VEL", "INS_POS")
#: frames that carry a SAMPLE_TICK (every sensor frame)
SAMPLED_FRAMES = RX_NAMES[1:]

#: (frame, signal) -> the scale the laws are built for; build() refuses a DBC that differs
LAW_SCALES = {
    ("WHEEL_SPEED", "W_LEFT"): WHEEL_LSB, ("WHEEL_SPEED", "W_RIGHT"): WHEEL_LSB,
    ("WHEEL_NOSE", "W_NOSE"): WHEEL_LSB,
    ("BRAKE_PRESS", "P_LEFT"): PRESS_LSB_BAR, ("BRAKE_PRESS", "P_RIGHT"): PRESS_LSB_BAR,
    ("STEER_POS", "DELTA_S"): ANGLE_LSB_RAD, ("STEER_POS", "DELTA_R"): ANGLE_LSB_RAD,
    ("INS_NAV", "PSI"): HEADING_LSB_RAD, ("INS_POS", "Y"): OFFSET_LSB_M,
    ("INS_NAV", "R"): RATE_LSB_RAD_S, ("INS_VEL", "VX"): VX_LSB_MPS,
    ("VALVE_CMD", "XV_LEFT"): SPOOL_LSB_M * 1e6, ("VALVE_CMD", "XV_RIGHT"): SPOOL_LSB_M * 1e6,
    ("STEER_CMD", "DELTA_S"): ANGLE_LSB_RAD, ("STEER_CMD", "DELTA_R"): ANGLE_LSB_RAD,
    **{(frame, "SAMPLE_TICK"): 1.0 for frame in SAMPLED_FRAMES},
}
#: frame -> period the rate groups assume (s)
LAW_PERIODS = {"WHEEL_SPEED": 1.0 / BASE_HZ, "WHEEL_NOSE": 1.0 / BASE_HZ, "BRAKE_PRESS": 1.0 / BASE_HZ,
               "STEER_POS": 1.0 / BASE_HZ, "INS_NAV": GUIDANCE_DIV / BASE_HZ,
               "INS_VEL": GUIDANCE_DIV / BASE_HZ, "INS_POS": GUIDANCE_DIV / BASE_HZ, "VALVE_CMD": 1.0 / BASE_HZ,
               "STEER_CMD": 1.0 / BASE_HZ}


def chain_config(v: dict[str, float]) -> ChainConfig:
    """The chain's configuration from parameter values."""
    return ChainConfig(slip_target=v["CTRL_SLIP"], as_kp=v["AS_KP"], as_ki=v["AS_KI"],
                       as_rise_nm_s=v["AS_RISE"],
                       t_max_nm=v["BRK_TMAX"], n_faces=int(v["BRK_NFACES"]),
                       pztp_bar=v["BRK_PZTP"], psi_limit_rad=v["GP_PSI_LIM"],
                       psi_cmd_tau_s=v["GP_CMD_TAU"], psi_slew_rad_s=v["GP_PSI_SLEW"],
                       psi_ref_wn_rad_s=v["GP_PSI_WN"], track_gain_rad_per_mps=v["TRK_KV"],
                       track_limit_rad=v["TRK_LIM"])


#: the parameters the law chain is configured from (see :func:`chain_config`)
CHAIN_PARAMS = frozenset({"CTRL_SLIP", "AS_KP", "AS_KI", "AS_RISE", "BRK_TMAX", "BRK_NFACES", "BRK_PZTP",
                          "GP_PSI_LIM", "GP_CMD_TAU", "GP_PSI_SLEW", "GP_PSI_WN",
                          "TRK_KV", "TRK_LIM"})


def check_params(v: dict[str, float]) -> str | None:
    """Cross-parameter checks: telemetry divisor, roll-off below Nyquist, representable limits."""
    why = telemetry_rate_problem(v)
    if why:
        return why
    if v["STR_LIM"] > 3.2767 or v["RUD_LIM"] > 3.2767:
        return "steering/rudder limits must fit the STEER_CMD range (3.2767 rad)"
    if v["STR_FAIL_TOL"] >= v["STR_LIM"]:
        return (f"STR_FAIL_TOL={v['STR_FAIL_TOL']:g} rad must be below the steering limit "
                f"STR_LIM={v['STR_LIM']:g} rad, or a stuck actuator could never be told apart")
    return None


def new_param_table() -> ParamTable:
    return ParamTable(PARAMS, check_params)


def build(params: ParamTable, telemetry, codec, tables) -> "RolloutApp":
    """The app for ``params`` with the coefficient tables ``tables`` (the generated module
    ``fsw.apps.rollout.coefficients``, or one made for the run); refuses a DBC whose scales or
    cycle times differ from the laws', and tables made for other design parameters."""
    check_build(codec, LAW_SCALES, LAW_PERIODS, params, tables)
    return RolloutApp(params, telemetry, tables)


class RolloutApp(FlightApp):
    """The app's state, tasks and frame mapping; driven by :class:`fsw.node.FswNode`."""

    rx_names = RX_NAMES
    MODES = MODES
    FLYING_MODES, FAILSAFE_MODE, HEALTHY_MODES = (ACTIVE, DEGRADED), SAFE, (INIT, ACTIVE)
    #: what the law chain is built with; see :meth:`use_chain`
    chain_factory = RolloutChain

    def __init__(self, params: ParamTable, telemetry, tables) -> None:
        super().__init__(params, telemetry, tables)
        self.mode = INIT
        # raw inputs (wire integers) and their STATUS valid bits
        self.w_left = self.w_right = self.w_nose = 0
        self.p_left = self.p_right = 0
        self.meas_s = self.meas_r = 0
        self.psi = self.y = self.r = 0
        self.nose_ok = self.v_nose = self.v_pos = 0
        self.nav_fresh = 0  # an INS_NAV arrived since the last control tick
        self.psi_est = HeadingEstimator(self.period_s)
        self.vx = self.x = 0
        self.v_wheels = self.v_press = self.v_steer = self.v_nav = self.v_vel = 0  # STATUS bit 0
        self.wheels_ok = self.press_ok = self.ins_ok = self.steer_pos_ok = self.vel_ok = 0
        self.axes = 0
        self.seen_all = False
        self._reason = ""
        self.why = 0
        v = params.values()
        self.chain = self.chain_factory(chain_config(v), tables)
        fast, slow = deadline_ticks(v["HLTH_FAST_TMO"]), deadline_ticks(v["HLTH_INS_TMO"])
        self.mon_wheels = InputMonitor("wheel speeds", fast)
        self.mon_press = InputMonitor("brake pressures", fast)
        self.mon_steer = InputMonitor("steering position", fast)
        self.mon_nose = InputMonitor("nose-wheel speed", fast)
        self.mon_nav = InputMonitor("INS navigation", slow)
        self.mon_vel = InputMonitor("INS velocity", slow)
        self.mon_pos = InputMonitor("INS position", slow)
        self.monitors = {"WHEEL_SPEED": self.mon_wheels, "WHEEL_NOSE": self.mon_nose,
                         "BRAKE_PRESS": self.mon_press, "STEER_POS": self.mon_steer,
                         "INS_NAV": self.mon_nav, "INS_VEL": self.mon_vel, "INS_POS": self.mon_pos}
        self.speed_ref = SpeedReference(v["AS_RE"], v["AS_RN"], v["AS_NOSE_TOL"])
        self.steer_mon = SteeringMonitor(tables.STEER_MODEL, v["STR_FAIL_TOL"], v["STR_FAIL_TIME"],
                                         v["STR_RATE"], v["STR_SAT"])
        self.touchdown = TouchdownDetector()
        self._set_brake_on_and_axes(v)
        # the frames tx_frames returns: made once here, their values updated in place
        self._valve_cmd = {"MODE": INIT, "XV_LEFT": 0, "XV_RIGHT": 0}
        self._steer_cmd = {"AXES": 0, "DELTA_S": 0, "DELTA_R": 0}
        self._tx = (("VALVE_CMD", self._valve_cmd), ("STEER_CMD", self._steer_cmd))
        self._start([
            RateGroup("control", self._control, 1, 0, budget_us=500),
            RateGroup("guidance", self._guidance, GUIDANCE_DIV, 0, budget_us=1000),
            RateGroup("telemetry", self._telemetry, self.telemetry_divisor(), 0, budget_us=2000),
            RateGroup("heartbeat", self._heartbeat, BASE_HZ, 0, budget_us=5000),
        ])

    # -- parameters, applied between ticks ------------------------------------------------

    def _set_brake_on_and_axes(self, v: dict[str, float]) -> None:
        self.brake_on_ticks = round(v["CTRL_BRAKE_ON"] * BASE_HZ)
        self.axes_enabled = ((AXIS_STEER if v["AX_STEER_EN"] else 0)
                             | (AXIS_RUDDER if v["AX_RUDDER_EN"] else 0)
                             | (AXIS_DIFF if v["AX_DIFF_EN"] else 0))

    def _apply(self, changed: set[str], v: dict[str, float]) -> None:
        """Between ticks (:meth:`FlightApp.apply_param_changes`): apply exactly the
        parameters that changed, by the integer quantities they amount to (gains re-scaled,
        limits and deadlines in counts and ticks). Every filter state, health monitor, latch
        (steering failure, nose-wheel failure, touchdown) and counter is kept; the mode does
        not pass through a safe state."""
        if changed & CHAIN_PARAMS:
            self.chain.configure(chain_config(v))
        if changed & {"AS_RE", "AS_RN", "AS_NOSE_TOL"}:
            self.speed_ref.configure(v["AS_RE"], v["AS_RN"], v["AS_NOSE_TOL"])
        if changed & {"STR_FAIL_TOL", "STR_FAIL_TIME", "STR_RATE", "STR_SAT"}:
            self.steer_mon.configure(v["STR_FAIL_TOL"], v["STR_FAIL_TIME"], v["STR_RATE"], v["STR_SAT"])
        if "HLTH_FAST_TMO" in changed:
            for m in (self.mon_wheels, self.mon_nose, self.mon_press, self.mon_steer):
                m.deadline_ticks = deadline_ticks(v["HLTH_FAST_TMO"])
        if "HLTH_INS_TMO" in changed:
            for m in (self.mon_nav, self.mon_vel, self.mon_pos):
                m.deadline_ticks = deadline_ticks(v["HLTH_INS_TMO"])
        self._set_brake_on_and_axes(v)

    def use_chain(self, factory) -> None:
        """Swap the law chain (e.g. for the float reference of the tests): ``factory(ChainConfig)``
        must give an object with ``step_guidance``, ``step_control``, ``reset_guidance``,
        ``saturations()`` and the output attributes of :class:`RolloutChain`."""
        self.chain_factory = factory
        self.chain = factory(chain_config(self.params.values()), self.tables)

    # -- inputs -----------------------------------------------------------------------------

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        """A decoded frame (raw integers): stored for the next control tick, its sample aged
        from its ``SAMPLE_TICK``; builds nothing. A sample older than its input's newest is
        dropped (out of order, counted by the monitor)."""
        mon = self.monitors.get(name)
        if mon is None:
            return
        t = sample_tick(self.tick + 1, signals["SAMPLE_TICK"])
        if not mon.accept(t, self.tick + 1):
            return
        valid = signals.get("STATUS", 0) & 1
        if name == "WHEEL_SPEED":
            self.w_left, self.w_right = signals["W_LEFT"], signals["W_RIGHT"]
            self.v_wheels = valid
        elif name == "WHEEL_NOSE":
            self.w_nose = signals["W_NOSE"]
            self.v_nose = valid
        elif name == "BRAKE_PRESS":
            self.p_left, self.p_right = signals["P_LEFT"], signals["P_RIGHT"]
            self.v_press = valid
        elif name == "STEER_POS":
            self.meas_s, self.meas_r = signals["DELTA_S"], signals["DELTA_R"]
            self.v_steer = valid
        elif name == "INS_NAV":
            self.psi, self.r = signals["PSI"], signals["R"]
            self.v_nav = valid
            self.nav_fresh = 1
        elif name == "INS_VEL":
            self.vx = signals["VX"]
            self.v_vel = valid
        elif name == "INS_POS":
            self.y, self.x = signals["Y"], signals["X"]
            self.v_pos = valid
        mon.arrived(t)

    # -- tasks ------------------------------------------------------------------------------

    def _health(self, tick: int) -> None:
        """Freshness and valid bits of every input at ``tick`` (integer flags)."""
        self.wheels_ok = 1 if (self.mon_wheels.update(tick) and self.v_wheels) else 0
        self.nose_ok = 1 if (self.mon_nose.update(tick) and self.v_nose) else 0
        self.press_ok = 1 if (self.mon_press.update(tick) and self.v_press) else 0
        self.steer_pos_ok = 1 if (self.mon_steer.update(tick) and self.v_steer) else 0
        nav_ok = self.mon_nav.update(tick) and self.v_nav
        pos_ok = self.mon_pos.update(tick) and self.v_pos
        self.ins_ok = 1 if (nav_ok and pos_ok) else 0
        self.vel_ok = 1 if (self.mon_vel.update(tick) and self.v_vel) else 0

    def _guidance(self, tick: int) -> None:
        """100 Hz group: the ground path on the newest INS offset."""
        if self.ins_ok and self.mode != INIT:
            self.chain.step_guidance(self.y)

    def _control(self, tick: int) -> None:
        """1 kHz group: health, axes, the law chain, the steering monitor, the mode. Integer
        only and allocation-free on every tick that keeps the mode and its reason
        (``tests/fsw/apps/rollout/test_step_proofs.py``); a tick that changes either (an
        event) goes through :meth:`_announce`, which builds the STATUSTEXT."""
        self.tick = tick
        self._health(tick)
        if not self.seen_all:
            self.seen_all = self.wheels_ok and self.press_ok and self.ins_ok and self.steer_pos_ok
        ch = self.chain
        if self.ins_ok:
            psi = self.psi_est.step(self.psi, self.r, self.nav_fresh)
        else:
            self.psi_est.reset()
            psi = 0
        self.nav_fresh = 0
        if self.mode == INIT and not self.seen_all:
            self.axes = 0
            ch.step_control(psi, self.w_left, self.w_right, self.w_nose, self.p_left,
                            self.p_right, 0, 0, 0, 0)
            return
        mon = self.steer_mon
        axes = self.axes_enabled if self.ins_ok else 0
        if mon.failed:
            axes &= ~AXIS_STEER
        if not self.ins_ok:
            ch.reset_guidance()
        self.axes = axes
        td = self.touchdown
        td.step(tick, self.w_left, self.w_right, self.wheels_ok)
        armed = 1 if td.tick_td >= 0 and tick >= td.tick_td + self.brake_on_ticks else 0
        ref = self.speed_ref
        if td.tick_td >= 0 and not armed and self.wheels_ok and self.vel_ok:
            ref.learn(self.w_left, self.w_right, self.vx)
        elif armed and not ref.settled:
            ref.settle()
        w_ref = ref.step(self.w_nose, self.vx, self.nose_ok, self.vel_ok)
        ch.step_control(psi, self.w_left, self.w_right, w_ref, self.p_left,
                        self.p_right, armed, axes, self.wheels_ok & ref.valid, self.press_ok)
        if self.steer_pos_ok and axes & AXIS_STEER:
            mon.step(ch.delta_s, self.meas_s, 1)
        # mode and its reason as integers; text is built only on a change
        why = 0
        if not self.wheels_ok:
            why |= WHY_WHEELS
        if not self.press_ok:
            why |= WHY_PRESS
        if not self.ins_ok:
            why |= WHY_INS
        if mon.failed:
            why |= WHY_STEER_FAILED
        if not self.steer_pos_ok:
            why |= WHY_STEER_POS
        if self.axes_enabled != AXES_ALL:
            why |= WHY_DISABLED
        ref = self.speed_ref
        if ref.nose_failed:
            why |= WHY_NOSE_FAILED
        if not self.vel_ok:
            why |= WHY_VEL
        if not self.nose_ok:
            why |= WHY_NOSE_LOST
        if self.wheels_ok and not ref.valid:
            why |= WHY_NO_REF
        mode = SAFE if why & (WHY_WHEELS | WHY_PRESS | WHY_NO_REF) else (DEGRADED if why else ACTIVE)
        if mode != self.mode or why != self.why:
            self._announce(mode, why, tick)

    def _announce(self, mode: int, why: int, tick: int) -> None:
        """A change of mode or of its reason: STATUSTEXT and an event (not step code)."""
        if why & WHY_STEER_FAILED and not self.why & WHY_STEER_FAILED:
            self.log.record(tick, MAV_SEVERITY_WARNING,
                            "steering axis FAILED: measured angle does not follow the command")
        if why & WHY_NOSE_FAILED and not self.why & WHY_NOSE_FAILED:
            self.log.record(tick, MAV_SEVERITY_WARNING,
                            "nose-wheel speed FAILED: disagrees with the INS ground speed")
        self.why = why
        if mode == SAFE:
            lost = " and ".join(n for n, b in (("wheel speeds", WHY_WHEELS), ("brake pressures", WHY_PRESS),
                                               ("the speed reference (INS velocity and nose wheel)", WHY_NO_REF))
                                if why & b)
            text = f"SAFE: {lost} lost, brakes released (spools to return)"
        elif mode == DEGRADED:
            parts = []
            if why & WHY_INS:
                parts.append("INS lost: steering, rudder neutral, no diff brakes")
            if why & WHY_STEER_FAILED:
                parts.append("steering failed")
            off = [n for n, b in (("steering", AXIS_STEER), ("rudder", AXIS_RUDDER),
                                  ("diff brakes", AXIS_DIFF)) if not self.axes_enabled & b]
            if off:
                parts.append("disabled: " + ", ".join(off))
            if why & WHY_STEER_POS:
                parts.append("steering feedback lost, monitor suspended")
            if why & WHY_NOSE_FAILED:
                parts.append("nose-wheel speed failed, antiskid on the INS ground speed")
            if why & WHY_VEL:
                parts.append("INS velocity lost, antiskid on the nose wheel")
            if why & WHY_NOSE_LOST:
                parts.append("nose-wheel speed lost, antiskid on the INS ground speed")
            text = "DEGRADED: " + "; ".join(parts)
        else:
            text = "ACTIVE: all inputs and axes"
        self._set_mode(mode, tick, text)

    def _set_mode(self, mode: int, tick: int, text: str) -> None:
        if mode == self.mode and text == self._reason:
            return
        changed = mode != self.mode
        self._reason = text
        if changed:
            self.mode = mode
            self.mode_changes += 1
        severity = MAV_SEVERITY_WARNING if mode in (SAFE, DEGRADED) else MAV_SEVERITY_NOTICE
        self.log.record(tick, severity, text)

    def _send_telemetry(self, tlm, ms: int, tick: int) -> None:
        ch = self.chain
        tlm.attitude(ms, 0.0, 0.0, self.psi * HEADING_LSB_RAD, 0.0, 0.0, self.r * HEADING_LSB_RAD)
        tq = TORQUE_Q.lsb
        pq = PRESS_LSB_BAR / (1 << PRESS_FRAC)
        g = self.executive.groups
        for name, value in (("psi", self.psi * HEADING_LSB_RAD), ("psi_cmd", ch.psi_cmd * PSI_FINE_LSB_RAD),
                            ("y", self.y * OFFSET_LSB_M), ("dlt_s", ch.delta_s * ANGLE_LSB_RAD),
                            ("dlt_r", ch.delta_r * ANGLE_LSB_RAD), ("dc_nm", ch.dc * tq),
                            ("T_l", ch.t_left * tq), ("T_r", ch.t_right * tq),
                            ("P_l", self.p_left * PRESS_LSB_BAR), ("P_r", self.p_right * PRESS_LSB_BAR),
                            ("Pd_l", ch.p_dem_left * pq), ("Pd_r", ch.p_dem_right * pq),
                            ("xv_l_um", ch.xv_left * SPOOL_LSB_M * 1e6),
                            ("xv_r_um", ch.xv_right * SPOOL_LSB_M * 1e6),
                            ("mode", float(self.mode)), ("axes", float(self.axes)),
                            ("ctl_us", g[0].last_ns / 1e3), ("gd_us", g[1].last_ns / 1e3),
                            ("ctl_miss", float(g[0].misses)), ("gd_miss", float(g[1].misses))):
            tlm.named_value_float(ms, name, value)

    # -- outputs ----------------------------------------------------------------------------

    def tx_frames(self, tick: int):
        """Frames this app sends after the rate groups of ``tick`` ran: ``(name, signals)``
        pairs of raw integers. The pairs and dicts are the app's own, made at init and
        updated in place: encode (or copy) them before the next tick."""
        ch = self.chain
        valve = self._valve_cmd
        valve["MODE"] = self.mode
        valve["XV_LEFT"] = ch.xv_left
        valve["XV_RIGHT"] = ch.xv_right
        steer = self._steer_cmd
        steer["AXES"] = self.axes
        steer["DELTA_S"] = ch.delta_s
        steer["DELTA_R"] = ch.delta_r
        return self._tx

    def health_bits(self) -> int:
        return ((0 if self.wheels_ok and self.nose_ok else HEALTH_WHEELS) | (0 if self.press_ok else HEALTH_PRESS)
                | (0 if self.ins_ok else HEALTH_INS)
                | (HEALTH_STEER_FAIL if self.steer_mon.failed else 0))

    def stats(self) -> dict:
        ch = self.chain
        return {"mode": MODES[self.mode], "mode_changes": self.mode_changes,
                **self.log.stats(),
                "axes": {"steering": {"enabled": bool(self.axes_enabled & AXIS_STEER),
                                      "failed": bool(self.steer_mon.failed),
                                      "active": bool(self.axes & AXIS_STEER)},
                         "rudder": {"enabled": bool(self.axes_enabled & AXIS_RUDDER),
                                    "active": bool(self.axes & AXIS_RUDDER)},
                         "diff_brakes": {"enabled": bool(self.axes_enabled & AXIS_DIFF),
                                         "active": bool(self.axes & AXIS_DIFF)}},
                "inputs": self.input_stats(),
                "saturations": ch.saturations(),
                "timing": self.executive.stats(),
                "params": self.params.values()}
