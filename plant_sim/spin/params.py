"""The one parameter file of the seed 002 plant: the simplified rolling airframe of section VIII.

SI units (m, kg, s, N, rad) except where a key says otherwise (``roll_hz`` in Hz, ``limit_deg``
in degrees, accelerations in G). Sources: the table of section VIII of Mracek, Stafford and
Unger, *Control of Spinning Symmetric Airframes* (2006) ("table"), its text, or the
reconstruction in ``seeds/002-design-notes.md`` ("[N]": the airframe derivatives are illegible
in the document and are the unique values for which the LQR designs of
:mod:`tools.spin.design` reproduce all five printed gains, see
:func:`tools.spin.design.airframe_from_printed_gains`, checked by a test), or "[C] chosen".

The settings are a dataclass tree whose attribute paths are the dotted keys of a scenario
(``settings.vehicle.roll_hz`` is ``vehicle.roll_hz``); :data:`SETTINGS` is the same schema as
:class:`plant_sim.settings.Setting` rows (defaults, ranges, units) and :func:`from_values`
builds the tree from resolved values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from plant_sim.settings import Setting

G_MPS2 = 9.81  # table: "g 9.81 Gravity Constant used for Unit Conversion" (only for G units)
DT_S = 1e-3  # [C] bench tick: the autopilots run at 1 kHz (notes section 2)
RK4_SUBSTEPS = 4  # [C] RK4 steps per tick: h*P = 0.24 at 150 Hz roll, 0.094 at 60 Hz (tested)


@dataclass(frozen=True)
class VehicleSettings:
    """Airframe, flight condition and aerodynamics (section VIII, eqs 1-2)."""

    roll_hz: float = 0.2  # section IX.A, the first rolling case (0.2 Hz); P = 2 pi roll_hz
    Ixx_kgm2: float = 0.0  # section VIII: "the x axis moment of inertia is zero"; IX.E uses 5
    U_mps: float = 50.0  # table "U 5": the OCR drops zeros (Figure 10 reads "Figure 1"); [N]
    m_kg: float = 46.0  # table: mass 46. kg
    I_kgm2: float = 22.0  # table: moment of inertia 22 kg m^2 (pitch = yaw, symmetric body)
    Z_alpha_n_rad: float = -4747.65  # [N] = m * (-103.21 m/s^2/rad) from the printed gains
    M_alpha_nm_rad: float = -665.67  # [N] from the printed gains at U = 50 m/s
    M_delta_nm_rad: float = -1582.44  # [N] = I * (-71.929 s^-2) from the printed gains
    aero: str = "atan"  # section VIII: alpha = atan(W/U), beta = atan(V/U); "linear": W/U, V/U
    speed: str = "constant"  # section VIII: "the forward velocity is constant"; "free": U' = RV - QW

    @property
    def P_rad_s(self) -> float:
        """Body roll rate P (rad/s)."""
        return 2.0 * math.pi * self.roll_hz


@dataclass(frozen=True)
class ActuatorSettings:
    """Fin actuators (control actuation system) on the body fins."""

    bw_hz: float = 16.0  # Conclusion: "a first order 16 Hz control actuation system"
    # [C] the document states no fin limit; its 5 G runs (Figs 22-23) scale with the command,
    # so none acted: the two-loop command starts at K_A K_SS 5 G = 71 deg. 90 deg keeps the
    # linear-in-delta moment model honest about not saturating in any document case.
    limit_deg: float = 90.0

    @property
    def w_rad_s(self) -> float:
        """Actuator bandwidth (rad/s)."""
        return 2.0 * math.pi * self.bw_hz

    @property
    def limit_rad(self) -> float:
        return math.radians(self.limit_deg)


@dataclass(frozen=True)
class SpinSettings:
    """All settings of the spin plant; attribute paths are the scenario keys."""

    vehicle: VehicleSettings = field(default_factory=VehicleSettings)
    actuator: ActuatorSettings = field(default_factory=ActuatorSettings)

    def with_(self, **changes) -> SpinSettings:
        """A copy with dotted-key changes, e.g. ``with_(**{"vehicle.roll_hz": 10.0})``."""
        values = to_values(self)
        values.update(changes)
        return from_values(values)


DEFAULT = SpinSettings()

# Ranges: U over the airframe family of the notes (40..70 m/s and some margin), roll rates to
# the 150 Hz of the onset scans, Ixx up to I (an axisymmetric body has Ixx <= 2 I; beyond I
# the roll-stabilized pitch equation changes character and no document case goes there).
SETTINGS = [
    Setting("vehicle.roll_hz", DEFAULT.vehicle.roll_hz, -150.0, 150.0, "Hz", "body roll rate P / (2 pi) (constant)"),
    Setting("vehicle.Ixx_kgm2", DEFAULT.vehicle.Ixx_kgm2, 0.0, 22.0, "kg m^2", "axial moment of inertia"),
    Setting("vehicle.U_mps", DEFAULT.vehicle.U_mps, 20.0, 100.0, "m/s", "forward speed"),
    Setting("vehicle.m_kg", DEFAULT.vehicle.m_kg, 1.0, 1000.0, "kg", "mass"),
    Setting("vehicle.I_kgm2", DEFAULT.vehicle.I_kgm2, 0.1, 1000.0, "kg m^2", "pitch/yaw moment of inertia"),
    Setting("vehicle.Z_alpha_n_rad", DEFAULT.vehicle.Z_alpha_n_rad, -1e5, -1.0, "N/rad", "normal force slope (Y_beta = Z_alpha)"),
    Setting("vehicle.M_alpha_nm_rad", DEFAULT.vehicle.M_alpha_nm_rad, -1e5, 1e3, "N m/rad", "pitch moment slope (N_beta = -M_alpha)"),
    Setting("vehicle.M_delta_nm_rad", DEFAULT.vehicle.M_delta_nm_rad, -1e5, -1.0, "N m/rad", "fin moment slope (N_delta = M_delta)"),
    Setting("vehicle.aero", DEFAULT.vehicle.aero, choices=("atan", "linear"),
            doc="atan: alpha = atan(W/U) (section VIII); linear: alpha = W/U"),
    Setting("vehicle.speed", DEFAULT.vehicle.speed, choices=("constant", "free"),
            doc="forward speed constant (section VIII) or integrated (U' = RV - QW, no axial force)"),
    Setting("actuator.bw_hz", DEFAULT.actuator.bw_hz, 0.5, 200.0, "Hz", "first-order fin actuator bandwidth"),
    Setting("actuator.limit_deg", DEFAULT.actuator.limit_deg, 1.0, 180.0, "deg", "fin position limit"),
]


def from_values(values: dict) -> SpinSettings:
    """The settings tree from a dict of dotted keys (missing keys take their defaults)."""
    groups = {"vehicle": {}, "actuator": {}}
    for key, value in values.items():
        group, name = key.split(".", 1)
        if group not in groups:
            raise KeyError(f"unknown key {key!r}")
        groups[group][name] = value
    return SpinSettings(vehicle=VehicleSettings(**groups["vehicle"]),
                        actuator=ActuatorSettings(**groups["actuator"]))


def to_values(s: SpinSettings) -> dict:
    """The dotted-key dict of a settings tree (the inverse of :func:`from_values`)."""
    out = {}
    for group in ("vehicle", "actuator"):
        obj = getattr(s, group)
        for f in fields(obj):
            out[f"{group}.{f.name}"] = getattr(obj, f.name)
    return out
