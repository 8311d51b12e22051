"""Settings of the seed 003 plant: dotted keys in document units, ranges, defaults.

:data:`SCHEMA` is the list of :class:`plant_sim.settings.Setting` (a scenario file and
``--set key=value`` go through :func:`plant_sim.settings.resolve`); :class:`MrvSettings` is the
typed, frozen view of one resolved set, made with :meth:`MrvSettings.from_overrides`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from plant_sim.mrv.params import ACTUATOR, ENTRY, MACH_REF, MASS
from plant_sim.settings import Setting, resolve

SCHEMA: list[Setting] = [
    Setting("vehicle.cg_frac", MASS.cg_frac_nominal, 0.60, 0.75, "",
            "CG of the flown aero model, fraction of the length from the nose "
            "(section 7: 0.69 nominal, 0.68 and 0.70 off-nominal)"),
    Setting("aero.scale_cn", 1.0, 0.5, 2.0, "", "factor on the airframe's transverse force"),
    Setting("aero.scale_cm", 1.0, 0.0, 3.0, "", "factor on the airframe's static moment"),
    Setting("aero.scale_ctrl", 1.0, 0.3, 2.0, "", "factor on the elevon force and moment increments"),
    Setting("aero.mach", MACH_REF, 4.0, 30.0, "", "Mach number of the flown aero model (tables: 8)"),
    Setting("actuator.wn_hz", ACTUATOR.wn_hz, 1.0, 100.0, "Hz", "elevon natural frequency (Table 7-1: 20)"),
    Setting("actuator.zeta", ACTUATOR.zeta, 0.1, 2.0, "", "elevon damping (Table 7-1: 0.707)"),
    Setting("actuator.limit_deg", ACTUATOR.limit_deg, 1.0, 45.0, "deg", "elevon deflection limit (Table 7-1: 20)"),
    Setting("actuator.rate_deg_s", ACTUATOR.rate_deg_s, 10.0, 2000.0, "deg/s", "elevon slew rate limit (Table 7-1: 200)"),
    Setting("entry.h_ft", ENTRY.h_ft, 10_000.0, 400_000.0, "ft", "initial altitude (section 7: 300,000)"),
    Setting("entry.v_fps", ENTRY.v_fps, 1_000.0, 30_000.0, "ft/s", "initial speed (section 7: 12,500)"),
    Setting("entry.gamma_deg", ENTRY.gamma_deg, -90.0, 30.0, "deg", "initial flight path angle (section 7: -15)"),
    Setting("run.duration_s", 250.0, 0.001, 2000.0, "s", "simulated time (Figure 7-6 axis: 250 s)"),
    Setting("sensor.noise", 0, 0, 1, "", "1: add seeded white noise to the INS/IMU outputs", integer=True),
    Setting("sensor.seed", 3, 0, 2**31 - 1, "", "seed of the sensor noise", integer=True),
]


@dataclass(frozen=True)
class MrvSettings:
    """One resolved set of plant settings (attribute = key with the dot as an underscore)."""

    vehicle_cg_frac: float
    aero_scale_cn: float
    aero_scale_cm: float
    aero_scale_ctrl: float
    aero_mach: float
    actuator_wn_hz: float
    actuator_zeta: float
    actuator_limit_deg: float
    actuator_rate_deg_s: float
    entry_h_ft: float
    entry_v_fps: float
    entry_gamma_deg: float
    run_duration_s: float
    sensor_noise: int
    sensor_seed: int

    @classmethod
    def from_overrides(cls, overrides: dict | None = None) -> "MrvSettings":
        """Defaults of :data:`SCHEMA` with dotted-key ``overrides`` applied and range-checked
        (:class:`plant_sim.settings.SettingError` on an unknown key or a bad value)."""
        values = resolve(SCHEMA, dict(overrides or {}))
        return cls(**{k.replace(".", "_"): v for k, v in values.items()})

    def as_dict(self) -> dict:
        """The settings as dotted keys (JSON-able)."""
        return {f.name.replace("_", ".", 1): getattr(self, f.name) for f in fields(self)}
