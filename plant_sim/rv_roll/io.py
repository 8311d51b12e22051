"""The reentry-vehicle plant on the bench: settings, sensor frames, commands and the truth log.

Maps the ``rv_roll`` DBC onto :class:`plant_sim.rv_roll.model.RvRollPlant`: each tick it samples
the roll-rate gyro into ``RATE_SENSOR`` and, every ``GenMsgCycleTime`` of ``THRUST_AIR``, the
thrust and q'; it applies the newest ``VALVE_CMD`` over the following step; and it writes one
row of ``timeseries.csv`` per tick (the truth, before the step). The frame faults of the
``fault.*`` keys are applied to ``RATE_SENSOR`` by :class:`plant_sim.node.PlantNode`.
"""

from __future__ import annotations

import math

from plant_sim.rv_roll.entry_trajectory import ConstantProfile, default_profile, gaussian_fit_profile
from plant_sim.rv_roll.model import RvRollParams, RvRollPlant
from plant_sim.faults import frame_fault_settings
from plant_sim.model_io import ModelIO
from plant_sim.settings import Setting

APP = "rv_roll"

SETTINGS = [
    Setting("vehicle.S_ft2", 0.852, 0.01, 100.0, "ft^2", "reference area (Table I)"),
    Setting("vehicle.I_slugft2", 3.61, 0.01, 1e4, "slug ft^2", "pitch/yaw inertia (Table I)"),
    Setting("vehicle.Ix_slugft2", 0.225, 1e-3, 1e3, "slug ft^2", "roll inertia (Table I)"),
    Setting("vehicle.l_ft", 4.58, 0.1, 100.0, "ft", "reference length (Table I)"),
    Setting("vehicle.CN_theta_per_rad", 1.433, 0.0, 20.0, "/rad", "normal force slope (Table I)"),
    Setting("vehicle.CM_theta_per_rad", -0.1347, -20.0, 0.0, "/rad", "static pitch moment slope (Table I)"),
    Setting("vehicle.CM_q_per_rad", -1.0, -100.0, 0.0, "/rad", "pitch damping (illegible in the document: chosen)"),
    Setting("vehicle.y0_ft", 0.0, -1.0, 1.0, "ft", "CG offset from the aerodynamic axis"),
    Setting("vehicle.alpha_t_rad", 0.0, -0.2, 0.2, "rad", "out-of-plane trim angle"),
    Setting("vehicle.p0_rad_s", 18.8, -250.0, 250.0, "rad/s", "initial roll rate"),
    Setting("vehicle.theta0_rad", 0.0, -0.5, 0.5, "rad", "initial pitch angle"),
    Setting("vehicle.pitch_coupling", 1.0, 0.0, 1.0, "", "scale of the lock-in term theta sin(phi) (0 drops it)"),
    Setting("thruster.F0_lbf", 10.0, 0.0, 300.0, "lbf", "steady thrust of each nozzle"),
    Setting("thruster.rm_ft", 0.5, 0.01, 5.0, "ft", "moment arm of the nozzles"),
    Setting("thruster.tau_s", 0.05, 0.0, 1.0, "s", "thrust lag time constant (eq 35)"),
    Setting("thruster.dead_time_s", 0.0, 0.0, 1.0, "s", "valve-to-nozzle dead time T_Td"),
    Setting("sensor.noise_rad_s", 0.0, 0.0, 10.0, "rad/s", "gyro white noise (1 sigma)"),
    Setting("sensor.delay_s", 0.0, 0.0, 1.0, "s", "gyro dead time T_ad"),
    Setting("sensor.seed", 0, 0, 2**31 - 1, "", "noise seed", integer=True),
    Setting("env.profile", "ballistic", choices=("ballistic", "gaussian", "constant"),
            doc="q'(t): ballistic entry, eq 20 Gaussian fit, or constant env.q_psf"),
    Setting("env.q_psf", 60e3, 0.0, 2e5, "lbf/ft^2", "dynamic pressure of the constant profile"),
    Setting("env.V_fps", 20e3, 100.0, 4e4, "ft/s", "speed of the constant profile"),
    Setting("run.duration_s", 0.0, 0.0, 600.0, "s", "simulated time (0: to the end of the q' profile, ground impact)"),
    *frame_fault_settings(APP, ("RATE_SENSOR", "THRUST_AIR"), ("VALVE_CMD",), "RATE_SENSOR.ROLL_RATE", "VALVE_CMD.VALVE", 600.0),
]

COLUMNS = ("t_s", "p_rad_s", "p_meas_rad_s", "u_cmd", "u", "thrust_lbf", "q_psf", "V_fps",
           "psi_dot_rad_s", "theta_rad", "phi_rad", "impulse_lbf_s", "aero_torque_lbft", "mode")
#: one truth-log row (printf-style: half the cost of the same f-string, the same text)
_ROW = '%.4f,%.9g,%.9g,%s,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n'
#: the same row in the parts :meth:`RvRollIO.prepare_row` formats before the tick's command is
#: known (``_HEAD``: t to p_meas; ``_TAIL``: u to aero torque) and the command's (u_cmd, mode)
_HEAD = '%.4f,%.9g,%.9g,'
_TAIL = ',%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,'
_JOIN = '%s%s%s%s\n'


def make_profile(values: dict, dt_s: float):
    """The q'(t), V(t) source the settings ask for."""
    kind = values["env.profile"]
    if kind == "constant":
        return ConstantProfile(values["env.q_psf"], values["env.V_fps"], values["run.duration_s"] or 10.0, dt_s)
    return default_profile() if kind == "ballistic" else gaussian_fit_profile()


def plant_params(values: dict, dt_s: float) -> RvRollParams:
    v = values
    return RvRollParams(
        S_ft2=v["vehicle.S_ft2"], I_slugft2=v["vehicle.I_slugft2"], Ix_slugft2=v["vehicle.Ix_slugft2"],
        l_ft=v["vehicle.l_ft"], CN_theta_per_rad=v["vehicle.CN_theta_per_rad"],
        CM_theta_per_rad=v["vehicle.CM_theta_per_rad"], CM_q_per_rad=v["vehicle.CM_q_per_rad"],
        y0_ft=v["vehicle.y0_ft"], alpha_t_rad=v["vehicle.alpha_t_rad"], p0_rad_s=v["vehicle.p0_rad_s"],
        theta0_rad=v["vehicle.theta0_rad"], pitch_coupling=v["vehicle.pitch_coupling"],
        F0_lbf=v["thruster.F0_lbf"], rm_ft=v["thruster.rm_ft"], tau_s=v["thruster.tau_s"],
        thruster_dead_ticks=round(v["thruster.dead_time_s"] / dt_s),
        sensor_delay_ticks=round(v["sensor.delay_s"] / dt_s), sensor_noise_rad_s=v["sensor.noise_rad_s"],
        sensor_seed=v["sensor.seed"])


RX_NAMES = ("VALVE_CMD", "FSW_ACK")


def build(values: dict, period_s: float, csv_file, codec) -> "RvRollIO":
    """The model IO for resolved ``values``, with the frame scales read from ``codec``."""
    scales = {"THRUST": codec.scale("THRUST_AIR", "THRUST"), "QBAR": codec.scale("THRUST_AIR", "QBAR")}
    aux_every = round(codec.cycle_time_s("THRUST_AIR") / period_s)
    return RvRollIO(values, period_s, scales, aux_every, csv_file)


class RvRollIO(ModelIO):
    """Plant model plus its frame mapping; driven by :class:`plant_sim.node.PlantNode`."""

    rx_names = RX_NAMES

    def __init__(self, values: dict, dt_s: float, scales: dict[str, float], aux_every: int,
                 csv_file=None) -> None:
        super().__init__(values, dt_s)
        self.profile = make_profile(values, dt_s)
        self.plant = RvRollPlant(plant_params(values, dt_s), dt_s)
        duration = values["run.duration_s"] or self.profile.duration_s
        self.n_ticks = max(1, round(duration / dt_s))
        self._thrust_lsb = scales["THRUST"]
        self._qbar_lsb = scales["QBAR"]
        self._aux_every = aux_every
        self.u_cmd = 0
        self.fsw_mode = 0
        self._p_meas = 0
        self._csv = csv_file
        self._row_tick = -1  # the tick whose row prepare_row formatted (-1: none)
        self._row_head = self._row_tail = ""
        self._rate_signals = {"STATUS": 1, "ROLL_RATE": 0, "SAMPLE_TICK": 0}
        self._aux_signals = {"STATUS": 1, "THRUST": 0, "QBAR": 0, "SAMPLE_TICK": 0}
        self._frames_rate = (("RATE_SENSOR", self._rate_signals),)
        self._frames_both = (("RATE_SENSOR", self._rate_signals), ("THRUST_AIR", self._aux_signals))
        if csv_file is not None:
            csv_file.write(",".join(COLUMNS) + "\n")

    def sensor_frames(self, k: int):
        """Frames the sensors put on the bus at tick ``k`` (before the TICK frame): this model's
        own list of its own (name, signals) pairs, rewritten every tick (nothing built per tick)."""
        self._p_meas = self.plant.measure()
        rate = self._rate_signals
        rate["ROLL_RATE"] = self._p_meas
        rate["SAMPLE_TICK"] = k
        if k % self._aux_every:
            return self._frames_rate
        q, _ = self.profile.at_tick(k)
        aux = self._aux_signals
        aux["THRUST"] = max(-32768, min(32767, int(math.floor(self.plant.f / self._thrust_lsb + 0.5))))
        aux["QBAR"] = max(0, min(65535, int(q / self._qbar_lsb + 0.5)))
        aux["SAMPLE_TICK"] = k & 0xFFFF
        return self._frames_both

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        if name == "VALVE_CMD":
            u = signals["VALVE"]
            self.u_cmd = u if u in (-1, 0, 1) else 0  # a 2-bit field can also hold -2: not a command
            self.fsw_mode = signals["MODE"]

    def digest_state(self) -> tuple[float, ...]:
        """The integrated state, exactly (for the run digest of :mod:`interfaces.can.digest`)."""
        pl = self.plant
        return (pl.p, pl.phi, pl.Phi, pl.theta, pl.theta_dot, pl.f, pl.impulse, pl.psi_dot)

    def prepare_row(self, k: int) -> None:
        """Format the truth-log row of tick ``k`` but for the command (u_cmd, mode), which the
        fsw has not sent yet: the state at t_k does not change until :meth:`advance`. The plant
        node calls this in lockstep after TICK(k) is sent, while the fsw runs the tick, so that
        :meth:`advance` has only the command to add (the same text as :data:`_ROW`:
        ``tests/plant_sim/rv_roll/test_truth_row.py``)."""
        if self._csv is None:
            return
        q, V = self.profile.at_tick(k)
        pl = self.plant
        self._row_head = _HEAD % (k * self.dt, pl.p, self._p_meas * 2.0 ** -7)
        self._row_tail = _TAIL % (pl.u_applied, pl.f, q, V, pl.psi_dot, pl.theta, pl.phi, pl.impulse,
                                  pl.aero_roll_torque(q))
        self._row_tick = k

    def advance(self, k: int) -> None:
        """Log tick ``k`` (state at t_k, command of tick k) and integrate to t_k+1."""
        q, V = self.profile.at_tick(k)
        pl = self.plant
        if self._csv is not None:
            if self._row_tick == k:
                self._csv.write(_JOIN % (self._row_head, self.u_cmd, self._row_tail, self.fsw_mode))
            else:
                self._csv.write(_ROW % (k * self.dt, pl.p, self._p_meas * 2.0 ** -7, self.u_cmd, pl.u_applied,
                    pl.f, q, V, pl.psi_dot, pl.theta, pl.phi, pl.impulse, pl.aero_roll_torque(q), self.fsw_mode))
        pl.step(self.u_cmd, q, V)
