"""The spinning airframe on the bench (seed 002): settings, sensor frames, fin commands, truth log.

Maps the ``spin`` DBC onto :class:`plant_sim.spin.model.SpinPlant`. Each 1 ms tick it samples
the accelerometers at the CG (``IMU_ACC``, G), the rate gyros (``IMU_RATE``, rad/s), both
stamped with the tick's low 16 bits (``SAMPLE_TICK``), and the roll angle as BAM32
with the same tick (``ROLL``); values are quantized by the DBC scales here, as the sensors would, and
saturate at the signals' ranges. It applies the newest ``FIN_CMD`` (body fins, held over the
step) and writes one row of ``timeseries.csv`` per tick: the truth before the step, with the
acceleration both in body axes and in the roll-stabilized (inertial) frame.
"""

from __future__ import annotations

import math

from plant_sim.faults import frame_fault_settings
from plant_sim.model_io import ModelIO
from plant_sim.model_io import raw_count as _raw
from plant_sim.settings import Setting
from plant_sim.spin.model import SpinPlant
from plant_sim.spin.params import SETTINGS as MODEL_SETTINGS
from plant_sim.spin.params import from_values

APP = "spin"
RX_NAMES = ("FIN_CMD", "FSW_ACK")
SENSOR_FRAMES = ("IMU_ACC", "IMU_RATE", "ROLL")

SETTINGS = MODEL_SETTINGS + [
    Setting("run.duration_s", 2.0, 0.01, 600.0, "s", "simulated time"),
    Setting("run.substeps", 4, 1, 64, "", "RK4 steps per 1 ms tick", integer=True),
    *frame_fault_settings(APP, SENSOR_FRAMES, ("FIN_CMD",), "IMU_ACC.AY", "FIN_CMD.DP", 600.0),
]
_MODEL_KEYS = tuple(s.key for s in MODEL_SETTINGS)

COLUMNS = ("t_s", "phi_deg", "ay_body_g", "az_body_g", "ay_stab_g", "az_stab_g", "q_rad_s", "r_rad_s",
           "dp_deg", "dy_deg", "dp_cmd_deg", "dy_cmd_deg", "u_mps", "fsw_mode", "fsw_topology")


def build(values: dict, period_s: float, csv_file, codec) -> "SpinIO":
    """The model IO for resolved ``values``, with the frame scales read from ``codec``."""
    return SpinIO(values, period_s, codec, csv_file)


class SpinIO(ModelIO):
    """Plant model plus its frame mapping; driven by :class:`plant_sim.node.PlantNode`."""

    rx_names = RX_NAMES

    def __init__(self, values: dict, dt_s: float, codec, csv_file=None) -> None:
        super().__init__(values, dt_s)
        self.plant = SpinPlant(from_values({k: values[k] for k in _MODEL_KEYS}), dt_s, values["run.substeps"])
        sc = codec.scale
        self._a_lsb, self._w_lsb = sc("IMU_ACC", "AY"), sc("IMU_RATE", "Q")
        self._fin_lsb = sc("FIN_CMD", "DP")
        self.dp_cmd = self.dy_cmd = 0.0
        self.fsw_mode = 0
        self.fsw_topology = 0
        self._csv = csv_file
        if csv_file is not None:
            csv_file.write(",".join(COLUMNS) + "\n")

    def sensor_frames(self, k: int):
        """Frames the sensors put on the bus at tick ``k`` (before the TICK frame)."""
        m = self.plant.sensors()
        a, w = self._a_lsb, self._w_lsb
        tick = k & 0xFFFF
        return (("IMU_ACC", {"STATUS": 1, "AY": _raw(m.ay_g, a, -32768, 32767),
                             "AZ": _raw(m.az_g, a, -32768, 32767), "SAMPLE_TICK": tick}),
                ("IMU_RATE", {"STATUS": 1, "Q": _raw(m.q_rad_s, w, -32768, 32767),
                              "R": _raw(m.r_rad_s, w, -32768, 32767), "SAMPLE_TICK": tick}),
                ("ROLL", {"STATUS": 1, "PHI": m.phi_bam32, "SAMPLE_TICK": tick}))

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        if name == "FIN_CMD":
            self.dp_cmd = signals["DP"] * self._fin_lsb
            self.dy_cmd = signals["DY"] * self._fin_lsb
            self.fsw_mode = signals["MODE"]
            self.fsw_topology = signals["TOPOLOGY"]

    def digest_state(self) -> tuple[float, ...]:
        """The integrated state, exactly, for the run digest (:mod:`interfaces.can.digest`):
        the body-axis state (U, V, W, Q, R, dP, dY)."""
        return tuple(float(x) for x in self.plant.state)

    def advance(self, k: int) -> None:
        """Log tick ``k`` (state at t_k, commands of tick k) and integrate to t_k+1."""
        pl = self.plant
        if self._csv is not None:
            d = math.degrees
            s = pl.state
            ay, az = pl.accel_body_g()
            a = pl.accel_stabilized_g()
            self._csv.write(
                f"{k * self.dt:.4f},{d(pl.phi_rad) % 360.0:.5f},{ay:.7f},{az:.7f},{a.real:.7f},{a.imag:.7f},"
                f"{s[3]:.7f},{s[4]:.7f},{d(s[5]):.6f},{d(s[6]):.6f},{d(self.dp_cmd):.6f},{d(self.dy_cmd):.6f},"
                f"{s[0]:.4f},{self.fsw_mode},{self.fsw_topology}\n")
        pl.step(self.dp_cmd, self.dy_cmd)
