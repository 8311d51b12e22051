"""The landing roll-out plant on the bench (seed 001): settings, sensor frames, commands, truth log.

Maps the ``rollout`` DBC onto :class:`plant_sim.rollout.model.RolloutPlant`. Each 1 ms tick it
samples the wheel-speed, brake-pressure (12 bit) and actuator-position sensors; every
``GenMsgCycleTime`` of ``INS_NAV`` / ``INS_VEL`` / ``INS_POS`` (10 ms, Table 4.1) the INS
heading, yaw rate, ground speed, centre-line offset and distance. Every sensor frame carries
the low 16 bits of the tick its sample was taken at (``SAMPLE_TICK``), so the flight software
ages a sample by when it was taken, not by when it arrived. It applies the newest ``VALVE_CMD`` and
``STEER_CMD`` over the following step and writes one row of ``timeseries.csv`` per tick (the
truth before the step). The run ends when the aircraft has slowed below ``run.v_stop_mps``
(chapter 5: 1 m/s) or after ``run.duration_s``. Sensor values are quantized by the DBC
scales here, as the sensors would (the brake transducer's 0.05 bar count is section 2.3.3's).
"""

from __future__ import annotations

import dataclasses
import math

from plant_sim.rollout.brake import BrakeParams, HydraulicBrake
from plant_sim.rollout.model import RolloutConfig, RolloutPlant
from plant_sim.rollout.params import DEFAULT, VehicleParams
from plant_sim.faults import frame_fault_settings
from plant_sim.model_io import ModelIO
from plant_sim.model_io import raw_count as _raw
from plant_sim.model_io import truth_writer
from plant_sim.settings import Setting

APP = "rollout"
RX_NAMES = ("VALVE_CMD", "STEER_CMD", "FSW_ACK")
SENSOR_FRAMES = ("WHEEL_SPEED", "WHEEL_NOSE", "BRAKE_PRESS", "STEER_POS", "INS_NAV", "INS_VEL", "INS_POS")
SAMPLE_MASK = 0xFFFF  #: SAMPLE_TICK carries the low 16 bits of the tick a sample was taken at

#: setting key -> RolloutConfig field (values converted to SI where the key says deg)
_CONFIG_KEYS = {
    "vehicle.v0_mps": "v0_mps", "vehicle.y0_m": "y0_m", "vehicle.psi0_deg": "psi0_rad",
    "vehicle.wheel_spinup": "wheel_spinup",
    "runway.condition": "runway", "runway.mu_dry": "mu_dry", "runway.mu_wet": "mu_wet",
    "runway.puddle_x0_m": "puddle_x0_m", "runway.puddle_x1_m": "puddle_x1_m",
    "runway.puddle_y0_m": "puddle_y0_m", "runway.puddle_y1_m": "puddle_y1_m",
    "runway.mu_puddle": "mu_puddle",
    "gust.t0_s": "gust_t0_s", "gust.ude_mps": "gust_ude_mps", "gust.count": "gust_count",
    "thrust.cut_t_s": "thrust_cut_t_s",
    "fault.steer_fail_s": "steer_fail_t_s", "fault.steer_fail_mode": "steer_fail_mode", "fault.rudder_fail_s": "rudder_fail_t_s",
    "run.v_stop_mps": "v_stop_mps",
}

_D = RolloutConfig()

#: robustness keys: setting -> (parameter class, fields it scales). Multiplicative factors on
#: the plant's own values only; the flight software keeps its nominal constants (torque map,
#: zero-torque pressure, loaded rolling radius), so a factor is a model error it must survive.
SCALE_KEYS = {
    "plant.brake_friction_scale": (BrakeParams, ("friction",)),
    "plant.brake_ztp_scale": (BrakeParams, ("p_ztp_pa",)),
    "plant.tyre_stiffness_scale": (VehicleParams, ("cx_main_n", "cy_main_n_rad", "cx_nose_n", "cy_nose_n_rad")),
    "plant.tyre_longitudinal_scale": (VehicleParams, ("cx_main_n", "cx_nose_n")),
    "plant.tyre_cornering_scale": (VehicleParams, ("cy_main_n_rad", "cy_nose_n_rad")),
    "plant.wheel_radius_scale": (VehicleParams, ("wheel_radius_m",)),
    "plant.brake_valve_bw_scale": (BrakeParams, ("omega_v_rad_s",)),
}
#: one truth-log row (printf-style: half the cost of the same f-string, the same text)
_ROW = '%.4f,%.6f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.2f,%.2f,%.4f,%.4f,%.4f,%.5f,%.5f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.3f,%.3f,%.4f,%.2f,%.4f,%.4f,%.2f,%.2f,%s,%s,%s\n'


def _default(key: str):
    """The model's own default for a config-mapped key (one place for every value: the model)."""
    value = getattr(_D, _CONFIG_KEYS[key])
    return round(math.degrees(value), 9) if key.endswith("_deg") else value


SETTINGS = [
    Setting("vehicle.v0_mps", _default("vehicle.v0_mps"), 1.0, 100.0, "m/s", "touchdown speed (chapter 5: 50 m/s)"),
    Setting("vehicle.y0_m", _default("vehicle.y0_m"), -20.0, 20.0, "m", "CG offset from the centre line at touchdown"),
    Setting("vehicle.psi0_deg", _default("vehicle.psi0_deg"), -20.0, 20.0, "deg", "heading from the centre line at touchdown"),
    Setting("vehicle.wheel_spinup", _default("vehicle.wheel_spinup"), choices=("zero", "rolling"),
            doc="wheels at touchdown: not turning (chapter 5) or rolling at V/R (section 4.2)"),
    Setting("runway.condition", _default("runway.condition"), choices=("dry", "wet", "puddle"),
            doc="friction map: dry everywhere, wet everywhere, or dry with a low-friction patch"),
    Setting("runway.mu_dry", _default("runway.mu_dry"), 0.05, 1.2, "", "dry runway friction (chapter 5: 0.8)"),
    Setting("runway.mu_wet", _default("runway.mu_wet"), 0.05, 1.2, "", "wet runway friction"),
    Setting("runway.puddle_x0_m", _default("runway.puddle_x0_m"), 0.0, 5000.0, "m", "puddle start along the runway"),
    Setting("runway.puddle_x1_m", _default("runway.puddle_x1_m"), 0.0, 5000.0, "m", "puddle end along the runway"),
    Setting("runway.puddle_y0_m", _default("runway.puddle_y0_m"), -50.0, 50.0, "m", "puddle edge, left (y to the right)"),
    Setting("runway.puddle_y1_m", _default("runway.puddle_y1_m"), -50.0, 50.0, "m", "puddle edge, right"),
    Setting("runway.mu_puddle", _default("runway.mu_puddle"), 0.01, 1.2, "", "friction in the puddle"),
    Setting("gust.t0_s", _default("gust.t0_s"), 0.0, 600.0, "s", "time the lateral gust starts (chapter 5: 3 s)"),
    Setting("gust.ude_mps", 0.0, -30.0, 30.0, "m/s", "CS-23 derived gust velocity along +y (0: no gust; 15.24 = 50 ft/s)"),
    Setting("fault.steer_fail_mode", _default("fault.steer_fail_mode"), choices=("castor", "stuck"),
            doc="failed nose-wheel steering: free castoring (no side force) or stuck at its angle"),
    Setting("gust.count", _default("gust.count"), 1, 10, "", "number of consecutive (1 - cos) gusts", integer=True),
    Setting("thrust.cut_t_s", _default("thrust.cut_t_s"), 0.0, 600.0, "s", "thrust cut starts (Figure 5.1: 2 s, to zero in 1 s)"),
    Setting("fault.steer_fail_s", _default("fault.steer_fail_s"), -1.0, 600.0, "s", "nose-wheel steering actuator fails at this time (-1: never)"),
    Setting("fault.rudder_fail_s", _default("fault.rudder_fail_s"), -1.0, 600.0, "s", "rudder actuator fails at this time (-1: never)"),
    Setting("fault.nose_speed_zero_s", -1.0, -1.0, 600.0, "s",
            "the nose-wheel speed sensor reads 0 (still flagged valid) from this time (-1: never)"),
    *frame_fault_settings(APP, SENSOR_FRAMES, ("VALVE_CMD", "STEER_CMD"), "WHEEL_SPEED.W_LEFT", "STEER_CMD.DELTA_S", 600.0),
    Setting("plant.brake_friction_scale", 1.0, 0.5, 1.5, "",
            "factor on the disk friction coefficient f of both brakes (torque per pressure; Table 4.3: 0.35)"),
    Setting("plant.brake_ztp_scale", 1.0, 0.5, 1.5, "",
            "factor on the zero-torque pressure P_ztp of both brakes (Table 4.3: 15 bar)"),
    Setting("plant.tyre_stiffness_scale", 1.0, 0.5, 1.5, "",
            "factor on the Dugoff longitudinal and cornering stiffnesses of all tyres"),
    Setting("plant.tyre_longitudinal_scale", 1.0, 0.5, 1.5, "",
            "factor on the Dugoff longitudinal stiffnesses cx of all tyres (params.py: ~10.5 F_z)"),
    Setting("plant.tyre_cornering_scale", 1.0, 0.5, 1.5, "",
            "factor on the Dugoff cornering stiffnesses cy of all tyres (params.py: section 3.1 calibration)"),
    Setting("plant.brake_valve_bw_scale", 1.0, 0.5, 1.5, "",
            "factor on the brake servo-valve natural frequency (params.py: 60 Hz, fitted to the G_v G_p of 2.3.3)"),
    Setting("plant.wheel_radius_scale", 1.0, 0.5, 1.5, "",
            "factor on the unloaded rolling radius of all wheels (Table 4.4: 0.275 m)"),
    Setting("run.v_stop_mps", _default("run.v_stop_mps"), 0.0, 50.0, "m/s", "the run ends below this ground speed (chapter 5: 1 m/s)"),
    Setting("run.duration_s", 60.0, 0.01, 600.0, "s", "longest simulated time"),
]

COLUMNS = ("t_s", "x_m", "y_m", "nose_y_m", "psi_deg", "v_mps", "phi_deg", "theta_deg", "r_deg_s",
           "p_brake_left_bar", "p_brake_right_bar", "torque_left_nm", "torque_right_nm",
           "omega_left_rad_s", "omega_right_rad_s", "omega_nose_rad_s", "slip_left", "slip_right",
           "fz_left_kn", "fz_right_kn", "fz_nose_kn", "delta_r_deg", "delta_s_deg",
           "delta_r_cmd_deg", "delta_s_cmd_deg", "xv_left_cmd_um", "xv_right_cmd_um",
           "gust_mps", "thrust_n", "mu_left", "mu_right", "brake_temp_left_c", "brake_temp_right_c",
           "fsw_mode", "fsw_axes", "plant_wheel_locks")


def check_settings(values: dict) -> str | None:
    """Cross-setting checks (one line for the user), or None."""
    if values["runway.condition"] == "puddle":
        if values["runway.puddle_x1_m"] <= values["runway.puddle_x0_m"]:
            return (f"runway.puddle_x1_m={values['runway.puddle_x1_m']:g} must be beyond "
                    f"runway.puddle_x0_m={values['runway.puddle_x0_m']:g}")
        if values["runway.puddle_y1_m"] <= values["runway.puddle_y0_m"]:
            return (f"runway.puddle_y1_m={values['runway.puddle_y1_m']:g} must be right of "
                    f"runway.puddle_y0_m={values['runway.puddle_y0_m']:g}")
    return None


def plant_config(values: dict) -> RolloutConfig:
    """The model's configuration for resolved settings ``values``."""
    fields = {}
    for key, name in _CONFIG_KEYS.items():
        value = values[key]
        fields[name] = math.radians(value) if key.endswith("_deg") else value
    return dataclasses.replace(RolloutConfig(), **fields)


def _scaled(obj, values: dict, cls):
    """``obj`` with every field that a ``SCALE_KEYS`` entry of class ``cls`` names multiplied by
    its factor in ``values``."""
    changes = {}
    for key, (owner, names) in SCALE_KEYS.items():
        if owner is cls and values[key] != 1.0:
            # factors on one field multiply (tyre_stiffness_scale with tyre_cornering_scale)
            changes.update({n: changes.get(n, getattr(obj, n)) * values[key] for n in names})
    return dataclasses.replace(obj, **changes) if changes else obj


def plant_parameters(values: dict) -> tuple[VehicleParams, BrakeParams]:
    """The vehicle and brake parameters for resolved settings ``values`` (the defaults of
    ``plant_sim.rollout.params`` times the ``plant.*_scale`` factors)."""
    return _scaled(DEFAULT, values, VehicleParams), _scaled(BrakeParams(), values, BrakeParams)


def build(values: dict, period_s: float, csv_file, codec) -> "RolloutIO":
    """The model IO for resolved ``values``, with the frame scales read from ``codec``."""
    return RolloutIO(values, period_s, codec, csv_file)


class RolloutIO(ModelIO):
    """Plant model plus its frame mapping; driven by :class:`plant_sim.node.PlantNode`."""

    rx_names = RX_NAMES

    def __init__(self, values: dict, dt_s: float, codec, csv_file=None) -> None:
        super().__init__(values, dt_s, check_settings)
        vehicle, brake = plant_parameters(values)
        self.plant = RolloutPlant(plant_config(values), dt_s, vehicle,
                                  (HydraulicBrake(brake), HydraulicBrake(brake)))
        sc = codec.scale
        self._w_lsb = sc("WHEEL_SPEED", "W_LEFT")
        self._p_lsb = sc("BRAKE_PRESS", "P_LEFT") * 1e5  # Pa per count
        self._ang_lsb = sc("STEER_POS", "DELTA_S")
        self._psi_lsb, self._r_lsb = sc("INS_NAV", "PSI"), sc("INS_NAV", "R")
        self._y_lsb, self._x_lsb = sc("INS_POS", "Y"), sc("INS_POS", "X")
        self._vx_lsb = sc("INS_VEL", "VX")
        self._xv_lsb = sc("VALVE_CMD", "XV_LEFT") * 1e-6  # m per count
        self._cmd_lsb = sc("STEER_CMD", "DELTA_S")
        self._ins_every = round(codec.cycle_time_s("INS_NAV") / dt_s)
        zero_s = values["fault.nose_speed_zero_s"]
        self._nose_zero_tick = round(zero_s / dt_s) if zero_s >= 0 else self.n_ticks + 1
        self.xv_left = self.xv_right = 0.0
        self.delta_s_cmd = self.delta_r_cmd = 0.0
        self.fsw_mode = 0
        self.fsw_axes = 0
        self._log = truth_writer(csv_file, COLUMNS, _ROW)
        # the sensor frames' signals, one dict per frame, rewritten every tick by sensor_frames
        self._sig_wheel = {"STATUS": 1, "W_LEFT": 0, "W_RIGHT": 0, "SAMPLE_TICK": 0}
        self._sig_nose = {"STATUS": 1, "SAMPLE_TICK": 0, "W_NOSE": 0}
        self._sig_press = {"STATUS": 1, "P_LEFT": 0, "P_RIGHT": 0, "SAMPLE_TICK": 0}
        self._sig_steer = {"STATUS": 1, "DELTA_S": 0, "DELTA_R": 0, "SAMPLE_TICK": 0}
        self._sig_nav = {"STATUS": 1, "PSI": 0, "R": 0, "SAMPLE_TICK": 0}
        self._sig_vel = {"STATUS": 1, "VX": 0, "SAMPLE_TICK": 0}
        self._sig_pos = {"STATUS": 1, "Y": 0, "X": 0, "SAMPLE_TICK": 0}
        self._frames_fast = (("WHEEL_SPEED", self._sig_wheel), ("WHEEL_NOSE", self._sig_nose),
                             ("BRAKE_PRESS", self._sig_press), ("STEER_POS", self._sig_steer))
        self._frames_all = self._frames_fast + (("INS_NAV", self._sig_nav), ("INS_VEL", self._sig_vel),
                                                ("INS_POS", self._sig_pos))

    def sensor_frames(self, k: int):
        """Frames the sensors put on the bus at tick ``k`` (before the TICK frame): this model's
        own list of its own (name, signals) pairs, rewritten every tick (nothing built per tick)."""
        pl = self.plant
        w, p, a = self._w_lsb, self._p_lsb, self._ang_lsb
        st = k & SAMPLE_MASK
        ws, wn, bp, sp = self._sig_wheel, self._sig_nose, self._sig_press, self._sig_steer
        ws["W_LEFT"] = _raw(pl.omega_left, w, 0, 65535)
        ws["W_RIGHT"] = _raw(pl.omega_right, w, 0, 65535)
        ws["SAMPLE_TICK"] = st
        wn["SAMPLE_TICK"] = st
        wn["W_NOSE"] = 0 if k >= self._nose_zero_tick else _raw(pl.omega_nose, w, 0, 65535)
        bp["P_LEFT"] = _raw(pl.p_brake_left_pa, p, 0, 4095)
        bp["P_RIGHT"] = _raw(pl.p_brake_right_pa, p, 0, 4095)
        bp["SAMPLE_TICK"] = st
        sp["DELTA_S"] = _raw(pl.delta_s_rad, a, -32768, 32767)
        sp["DELTA_R"] = _raw(pl.delta_r_rad, a, -32768, 32767)
        sp["SAMPLE_TICK"] = st
        if k % self._ins_every:
            return self._frames_fast
        nav, vel, pos = self._sig_nav, self._sig_vel, self._sig_pos
        nav["PSI"] = _raw(pl.psi_rad, self._psi_lsb, -32768, 32767)
        nav["R"] = _raw(pl.r_rad_s, self._r_lsb, -32768, 32767)
        nav["SAMPLE_TICK"] = st
        vel["VX"] = _raw(pl.vx_mps, self._vx_lsb, 0, 65535)
        vel["SAMPLE_TICK"] = st
        pos["Y"] = _raw(pl.y_m, self._y_lsb, -32768, 32767)
        pos["X"] = _raw(pl.x_m, self._x_lsb, 0, 65535)
        pos["SAMPLE_TICK"] = st
        return self._frames_all

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        if name == "VALVE_CMD":
            self.xv_left = signals["XV_LEFT"] * self._xv_lsb
            self.xv_right = signals["XV_RIGHT"] * self._xv_lsb
            self.fsw_mode = signals["MODE"]
        elif name == "STEER_CMD":
            self.delta_s_cmd = signals["DELTA_S"] * self._cmd_lsb
            self.delta_r_cmd = signals["DELTA_R"] * self._cmd_lsb
            self.fsw_axes = signals["AXES"]

    def digest_state(self) -> list[float]:
        """The integrated state, exactly: rigid body and wheels, then each brake's spool, piston,
        chamber pressure and disk temperature (for the run digest of :mod:`interfaces.can.digest`)."""
        pl = self.plant
        bl, br = pl.brake_left, pl.brake_right
        return [*pl.state.tolist(), bl.xv, bl.vv, bl.pa, bl.xa, bl.va, bl.temp_c,
                br.xv, br.vv, br.pa, br.xa, br.va, br.temp_c]

    def advance(self, k: int) -> None:
        """Log tick ``k`` (state at t_k, commands of tick k) and integrate to t_k+1."""
        pl = self.plant
        if self._log is not None:
            d = math.degrees
            self._log((k * self.dt, pl.x_m, pl.y_m, pl.nose_y_m, d(pl.psi_rad), pl.v_mps,
                d(pl.phi_rad), d(pl.theta_rad), d(pl.r_rad_s), pl.p_brake_left_pa * 1e-5,
                pl.p_brake_right_pa * 1e-5, pl.torque_left_nm, pl.torque_right_nm, pl.omega_left,
                pl.omega_right, pl.omega_nose, pl.slip_left, pl.slip_right, pl.fz_left_n * 1e-3,
                pl.fz_right_n * 1e-3, pl.fz_nose_n * 1e-3, d(pl.delta_r_rad), d(pl.delta_s_rad),
                d(self.delta_r_cmd), d(self.delta_s_cmd), self.xv_left * 1e6, self.xv_right * 1e6,
                pl.gust_mps, pl.thrust_n, pl.mu_left, pl.mu_right, pl.brake_temp_left_c,
                pl.brake_temp_right_c, self.fsw_mode, self.fsw_axes, pl.wheel_lock_events))
        pl.step(self.xv_left, self.xv_right, self.delta_s_cmd, self.delta_r_cmd)
        self.finished = bool(pl.stopped)
