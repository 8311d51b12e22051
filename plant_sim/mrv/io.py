"""The maneuvering reentry vehicle plant on the bench (seed 003): settings, sensor frames,
elevon commands, truth log.

Maps the ``mrv`` DBC onto :class:`plant_sim.mrv.model.MrvPlant` (one RK4 step per 1 ms base
tick). Every ``GenMsgCycleTime`` of each sensor frame (IMU, IMU_R, INS_U, INS_V, INS_W, INS_VH,
AIR: 5 ms; INS_ATT, INS_C33, INS_H, INS_HDOT: 10 ms), stamped with the low 16 bits of the tick
(``SAMPLE_TICK``: the fsw ages each input by its sample's tick, not by its arrival), the sensors (:class:`plant_sim.mrv.sensors.Sensors`, quantised to the LSBs of
``SensorScales`` = the DBC scales, optional seeded noise) go on the bus, each signal clamped
to its DBC range (a sensor past its full scale reads full scale, as a real gyro does; e.g.
the body rates at +-8 rad/s): the clamped samples are counted per output
(:attr:`MrvIO.sensor_clamps`) and, in total so far, in the truth log's ``sensor_clamps``. The newest
``ELEVON_A`` / ``ELEVON_B`` commands drive the four servos over the following step. One row of
``timeseries.csv`` per ``LOG_EVERY`` ticks (truth before the step). The run ends after
``run.duration_s``, or at the first logged tick (10 ms) below ``run.h_floor_ft`` or beyond
``run.alpha_t_max_deg`` (loss of control: the summary's ``diverged``).

``entry.level = 1`` starts trimmed in level flight at ``entry.h_ft`` / ``entry.v_fps``
(wings level, the trim elevons of the plant's own aero; :mod:`plant_sim.mrv.level`)
for the short level-flight manoeuvres, and needs ``entry.gamma_deg = 0`` (the level
scenarios set it; any other flight path is refused, not ignored); 0 (default) is the
section 7 entry.
"""

from __future__ import annotations

import math

from plant_sim.mrv.level import level_flight_state
from plant_sim.mrv.model import MrvPlant
from plant_sim.mrv.sensors import Sensors
from plant_sim.mrv.settings import SCHEMA, MrvSettings
from plant_sim.faults import frame_fault_settings
from plant_sim.model_io import ModelIO
from plant_sim.settings import Setting

APP = "mrv"
RX_NAMES = ("ELEVON_A", "ELEVON_B", "FSW_ACK")
#: frame -> ((signal, sensor output), ...); every frame also carries its SAMPLE_TICK
FRAME_SIGNALS = {
    "IMU": (("P", "p_rad_s"), ("Q", "q_rad_s")), "IMU_R": (("R", "r_rad_s"),),
    "INS_U": (("U", "u_fps"),), "INS_V": (("V", "v_fps"),), "INS_W": (("W", "w_fps"),),
    "INS_VH": (("VH", "vh_fps"),),
    "INS_ATT": (("C31", "c31"), ("C32", "c32")), "INS_C33": (("C33", "c33"), ("PSI", "psi")),
    "INS_H": (("H", "h_ft"),), "INS_HDOT": (("HDOT", "hdot_fps"),),
    "AIR": (("QBAR", "qbar_psf"),),
}
SENSOR_FRAMES = tuple(FRAME_SIGNALS)
SAMPLE_MASK = 0xFFFF  #: SAMPLE_TICK: the low 16 bits of the tick the sample was taken at
LOG_EVERY = 10   #: truth log every 10 ms

SETTINGS = list(SCHEMA) + [
    Setting("entry.level", 0, 0, 1, "", "1: trimmed level start at entry.h_ft / entry.v_fps, entry.gamma_deg = 0 (short manoeuvre runs)",
            integer=True),
    Setting("run.h_floor_ft", 20_000.0, 0.0, 200_000.0, "ft", "the run ends below this altitude (loss of control)"),
    Setting("run.alpha_t_max_deg", 40.0, 10.0, 180.0, "deg", "the run ends beyond this total angle of attack (loss of control)"),
    *frame_fault_settings(APP, SENSOR_FRAMES, ("ELEVON_A", "ELEVON_B"), "IMU.P", "ELEVON_A.D_R", 2000.0),
]
_SCHEMA_KEYS = tuple(s.key for s in SCHEMA)

COLUMNS = ("t_s", "h_ft", "v_fps", "mach", "qbar_psf", "gamma_deg", "alpha_t_deg", "alpha_deg",
           "beta_deg", "phi_deg", "theta_deg", "psi_deg", "p_deg_s", "q_deg_s", "r_deg_s",
           "d_r_deg", "d_l_deg", "d_t_deg", "d_b_deg", "d_r_cmd_deg", "d_l_cmd_deg",
           "d_t_cmd_deg", "d_b_cmd_deg", "fsw_mode", "fsw_sat", "sensor_clamps")


def check_settings(values: dict) -> str | None:
    """Cross-setting checks (one line for the user), or None."""
    if values["entry.level"] and values["entry.gamma_deg"] != 0.0:
        return (f"entry.level = 1 starts in level flight: entry.gamma_deg must be 0, got "
                f"{values['entry.gamma_deg']:g} (a start on a flight path is the entry, entry.level = 0)")
    if values["entry.level"] and values["entry.h_ft"] > 150_000.0:
        return "entry.level needs entry.h_ft at or below 150,000 ft (level flight needs lift)"
    if values["entry.level"]:
        try:   # the level start must trim (lift and elevons) at this height and speed
            plant = MrvPlant(MrvSettings.from_overrides({k: values[k] for k in _SCHEMA_KEYS}), 1e-3)
            level_flight_state(plant, values["entry.h_ft"], values["entry.v_fps"])
        except RuntimeError:
            return (f"entry.level at entry.h_ft={values['entry.h_ft']:g} ft, entry.v_fps="
                    f"{values['entry.v_fps']:g} ft/s: the vehicle has no level trim there (lower or faster)")
    return None


def _raw_range(codec, frame: str, signal: str) -> tuple[int, int]:
    """(lo, hi) raw counts of ``frame.signal`` in the DBC: its bit field narrowed to its
    [minimum|maximum] (all offsets are 0; the limits rounded to counts, as
    :mod:`interfaces.can.codec` does)."""
    sig = codec.db.get_message_by_name(frame).get_signal_by_name(signal)
    lo = -(1 << (sig.length - 1)) if sig.is_signed else 0
    hi = (1 << (sig.length - sig.is_signed)) - 1
    if sig.minimum is not None:
        lo = max(lo, round(sig.minimum / sig.scale))   # as the codec's decoder checks
    if sig.maximum is not None:
        hi = min(hi, round(sig.maximum / sig.scale))
    return lo, hi


def build(values: dict, period_s: float, csv_file, codec) -> "MrvIO":
    """The model IO for resolved ``values``, with the frame scales read from ``codec``."""
    return MrvIO(values, period_s, codec, csv_file)


class MrvIO(ModelIO):
    """Plant model plus its frame mapping; driven by :class:`plant_sim.node.PlantNode`."""

    rx_names = RX_NAMES

    def __init__(self, values: dict, dt_s: float, codec, csv_file=None) -> None:
        super().__init__(values, dt_s, check_settings)
        self.settings = MrvSettings.from_overrides({k: values[k] for k in _SCHEMA_KEYS})
        self.plant = MrvPlant(self.settings, dt_s)
        if values["entry.level"]:
            y, d_trim = level_flight_state(self.plant, values["entry.h_ft"], values["entry.v_fps"])
            self.plant.state = y
            for i in range(4):
                self.plant.servos.angle[i] = d_trim[i]
            self.cmd = list(d_trim)
        else:
            self.cmd = [0.0, 0.0, 0.0, 0.0]
        self.sensors = Sensors(noise=bool(values["sensor.noise"]), seed=int(values["sensor.seed"]))
        self.diverged = False
        every = {f: max(1, round(codec.cycle_time_s(f) / dt_s)) for f in SENSOR_FRAMES}
        # frames due at tick k: _due[k % len(_due)] (one entry per tick of the common period)
        cycle = math.lcm(*every.values())
        self._due = tuple(tuple((f, FRAME_SIGNALS[f]) for f in SENSOR_FRAMES if k % every[f] == 0)
                          for k in range(cycle))
        self._truth_tick = -1   # the tick of _truth: sensors and log of one tick share it
        self._truth = None
        for f, sigs in FRAME_SIGNALS.items():
            for sig, out in sigs:
                if not math.isclose(codec.scale(f, sig), self.sensors.lsb(out), rel_tol=1e-12):
                    raise ValueError(f"DBC scale of {f}.{sig} differs from the sensor LSB of {out}")
        #: output -> (raw lo, raw hi) of its DBC signal: a sensor reads full scale beyond it
        self._range = {out: _raw_range(codec, f, sig) for f, sigs in FRAME_SIGNALS.items()
                       for sig, out in sigs}
        #: output -> samples clamped at full scale (a sample of a frame counts once)
        self.sensor_clamps = {out: 0 for out in self._range}
        self._clamps_total = 0
        self._cmd_lsb = codec.scale("ELEVON_A", "D_R")
        self._h_floor = values["run.h_floor_ft"]
        self._at_max = math.radians(values["run.alpha_t_max_deg"])
        self.fsw_mode = 0
        self.fsw_sat = 0
        self._csv = csv_file
        if csv_file is not None:
            csv_file.write(",".join(COLUMNS) + "\n")

    def sensor_frames(self, k: int):
        """Frames the sensors put on the bus at tick ``k`` (before the TICK frame)."""
        due = self._due[k % len(self._due)]
        if not due:
            return []
        raw = self.sensors.measure(self._truth_at(k))
        frames = []
        for f, signals in due:
            sig = {"STATUS": 1, "SAMPLE_TICK": k & SAMPLE_MASK}
            for name, out in signals:
                value = raw[out]
                lo, hi = self._range[out]
                if not lo <= value <= hi:     # as a real gyro past its full scale: clamped, counted
                    value = hi if value > hi else lo
                    self.sensor_clamps[out] += 1
                    self._clamps_total += 1
                sig[name] = value
            frames.append((f, sig))
        return frames

    def _truth_at(self, k: int):
        """The plant's truth at tick ``k`` (before its step), computed once per tick."""
        if self._truth_tick != k:
            self._truth = self.plant.truth()
            self._truth_tick = k
        return self._truth

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        lsb = self._cmd_lsb
        if name == "ELEVON_A":
            self.cmd[0] = signals["D_R"] * lsb
            self.cmd[1] = signals["D_L"] * lsb
            self.fsw_mode = signals["MODE"]
        elif name == "ELEVON_B":
            self.cmd[2] = signals["D_T"] * lsb
            self.cmd[3] = signals["D_B"] * lsb
            self.fsw_sat = signals["SAT"]

    def digest_state(self) -> tuple[float, ...]:
        """The integrated state, exactly, for the run digest (:mod:`interfaces.can.digest`):
        the 6-DOF state (position, velocity, quaternion, rates)."""
        return tuple(float(x) for x in self.plant.state)

    def advance(self, k: int) -> None:
        """Log tick ``k`` (state at t_k, commands of tick k) and integrate to t_k+1. The truth
        (and with it the loss-of-control limits) is evaluated on the logged ticks only, every
        ``LOG_EVERY`` ticks: a run that departs ends at the next 10 ms sample."""
        pl = self.plant
        if k % LOG_EVERY:
            pl.step(self.cmd)
            return
        t = self._truth_at(k)
        if self._csv is not None:
            d = math.degrees
            e = t.elevon_rad
            c = self.cmd
            self._csv.write(
                f"{k * self.dt:.4f},{t.h_ft:.2f},{t.speed_fps:.3f},{t.mach:.4f},{t.qbar_psf:.3f},"
                f"{d(t.gamma_rad):.5f},{d(t.alpha_t_rad):.5f},{d(t.alpha_rad):.5f},{d(t.beta_rad):.5f},"
                f"{d(t.phi_rad):.5f},{d(t.theta_rad):.5f},{d(t.psi_rad):.5f},{d(t.p_rad_s):.5f},"
                f"{d(t.q_rad_s):.5f},{d(t.r_rad_s):.5f},{d(e[0]):.5f},{d(e[1]):.5f},{d(e[2]):.5f},"
                f"{d(e[3]):.5f},{d(c[0]):.5f},{d(c[1]):.5f},{d(c[2]):.5f},{d(c[3]):.5f},"
                f"{self.fsw_mode},{self.fsw_sat},{self._clamps_total}\n")
        if t.h_ft < self._h_floor or t.alpha_t_rad > self._at_max:
            self.diverged = True
            self.finished = True
            return
        pl.step(self.cmd)
