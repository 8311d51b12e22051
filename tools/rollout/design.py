"""Seed 001 roll-out controllers as data, their digitization and their Q choices. Init time.

Every controller of the document is written here once, in the document's continuous form
and SI units, then digitized with :func:`tools.design.tustin.tustin` (root by root) and cut
into the structure the flight code runs (:mod:`fsw.integral_cascade`): an exact integer
integrator, clamped (anti-windup), in series with a fixed-point section
cascade holding every other pole and zero. That split is exact algebra (anti-windup by clamping the integrator)::

    k prod(z - z_i) / ((z - 1) prod(z - p_j))  =  1 / (1 - z^-1)  *  R(z),
    R(z) = k prod(z - z_i) / (z prod(z - p_j))          (the z = 1 pole moved to z = 0)

so ``R`` is a causal, stable section cascade, and the integrator in front of it is clamped
where it alone holds the output at its limit (the kernel's marginal section saturates at a
fixed headroom instead) and can be held by the caller.

Controllers (section numbers of seed 001):

* **pressure** (2.3.3): ``C = 3e-15 (s+250)(s+100)/s`` m of spool per Pa of pressure error,
  roll-off pole 2 pi 200 rad/s, Tustin at 1 kHz -> the printed
  ``2.7349e-12 (z-0.7778)(z-0.9048)/((z-1)(z-0.2283))`` (checked in
  ``tests/fsw/test_tustin_design.py``).
* **heading** (3.2-3.4): ``C = K (s+2.5)(s^2+0.8939s+0.7089)(s^2+0.6772s+5.353) / (s D(s))``,
  the model inversion ``C = G_des / G`` of ``G_des = (2 zeta wn s + wn^2)/s^2`` with wn = 3,
  zeta = 0.6 (so ``K_C * K_G = 3.6``). The printed plant transfer functions give the labels
  away: ``D(s)`` of the steering controller is the numerator of the TF printed as
  ``Psi/delta_c`` (gain 1.23 per rad), and that of the brake controller the numerator of the
  one printed as ``Psi/delta_s`` (3.76e-5 per N m): 2.9238 * 1.23 = 3.596 and
  95725 * 3.76e-5 = 3.599, while the swapped pairing would give 1.1e-4 and 1.2e5. The rudder
  plant gain is negative (-0.28: positive delta_r yaws the nose left), so the rudder
  controller's gain is **negative**, K = -12.74: the inversion of a negative plant, and then
  every axis has ``C G = +3.6 (s + 2.5) / s^2`` and one law class serves all three.
  These controllers are improper (5 zeros, 4 poles); plain Tustin puts a pole at z = -1 (the
  printed ``(z+1)``), a marginally stable Nyquist-rate mode. We add one roll-off pole
  ``wr/(s + wr)`` instead (:data:`HEADING_ROLLOFF_HZ`, a parameter of the app): unit DC gain,
  0.2 deg of phase at the 4 rad/s crossover for 200 Hz (the pressure controller's roll-off,
  the only one the thesis states), so the steering axis keeps the 45 deg of chapter 3 (45.05
  with the ZOH plant; 20 Hz would cost 1.8 deg and leave 43.4). The higher roll-off passes
  more of the sensors' quantization to the commands; the 1 kHz heading estimate and the
  smoothed heading command (:mod:`fsw.apps.rollout.heading_estimate`) keep that small (rudder command
  above 5 Hz 0.7 deg rms, actual rudder 0.1 deg). The closed loops with the printed plants
  stay stable (``tests/fsw/test_rollout_laws.py``, margins reported there).
* **ground path** (4.2): ``C_y = (4/34) (s+0.68)/(s+3)`` rad of heading demand per m of
  centre-line offset error, at 100 Hz (Table 4.1). The text prints ``172 (s+0.68)/(s+3)``;
  the document's own numbers say otherwise: its model inversion of ``G = 34/(s(s+0.68))`` to
  ``G_des = wn^2/(s(s+3))`` with the closed-loop polynomial ``s^2+3s+4`` it prints for
  ``Psi_i/v_g`` gives ``C_y = (4/34)(s+0.68)/(s+3)``; that open loop ``4/(s(s+3))`` crosses at
  1.23 rad/s with 67.7 deg of phase margin, exactly the printed "P.M. 67.7 deg, Freq 1.23
  rad/s" (with 172 the crossover would be 76 rad/s and the margin 2 deg); and Tustin of it at
  1 kHz gives the printed discrete gain ``0.11751 (z-0.9993)/...`` (4/34 * 2000.68/2003 =
  0.117511). So the printed Cdy was digitized at 1 kHz; we run it at 100 Hz, where the same
  controller is ``0.11630 (z-0.99322)/(z-0.97044)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fsw.coefficients import Series
from tools.design.quantize import CascadeTable, quantize_cascade
from tools.design.tustin import ContinuousZpk, DiscreteZpk, continuous_from_text, tustin

BASE_HZ = 1000.0          #: Table 4.1: pressure, antiskid and heading loops
GUIDANCE_HZ = 100.0       #: Table 4.1: ground path loop (INS rate)

PRESSURE_NUM = "3e-15*(s+250)*(s+100)"   #: m per Pa (section 2.3.3)
PRESSURE_DEN = "s"
PRESSURE_ROLLOFF_HZ = 200.0              #: 1256.6 rad/s (section 2.3.3)

HEADING_NUM = "(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)"
#: axis -> (controller gain K, D(s), plant gain K_G with its unit) of sections 3.1-3.4
HEADING_AXES = {
    "steering": (2.9238, "(s+0.7821)*(s^2+0.6682*s+5.265)", 1.23),      # rad / rad
    "brake": (95725.0, "(s+0.7349)*(s^2+0.6413*s+5.155)", 3.76e-5),     # N m / rad
    "rudder": (-12.74, "(s+0.6907)*(s^2+0.6491*s+5.316)", -0.28),       # rad / rad
}
HEADING_ROLLOFF_HZ = 200.0  #: default roll-off pole making the heading controllers proper
WN, ZETA = 3.0, 0.6         #: G_des of chapter 3

GROUND_PATH_GAIN = 4.0 / 34.0            #: rad/m (derivation in the module docstring)
GROUND_PATH_NUM = f"{GROUND_PATH_GAIN!r}*(s+0.68)"
GROUND_PATH_DEN = "(s+3)"

#: Printed plant transfer functions Psi/input of section 3.1 (labels as they belong, see above)
PLANT_DEN = "s*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)"
PLANT_NUM = {"steering": "1.23*(s+0.7821)*(s^2+0.6682*s+5.265)",
             "brake": "3.76e-5*(s+0.7349)*(s^2+0.6413*s+5.155)",
             "rudder": "-0.28*(s+0.6907)*(s^2+0.6491*s+5.316)"}
#: actuators: steering (section 3.1) and the closed pressure loop seen as a torque actuator (3.3)
ACTUATOR_NUM = {"steering": "2700", "brake": "47260*(s+250)*(s+100)", "rudder": None}
ACTUATOR_DEN = {"steering": "(s+20)*(s+135)",
                "brake": "(s+157)*(s+46.8)*(s^2+462.754*s+160801)", "rudder": None}
#: the H_brake denominator quadratic is printed as s^2 + 2*0.577*401 s + 401^2


def pressure_continuous() -> ContinuousZpk:
    """Pressure controller of section 2.3.3: m of spool per Pa of pressure error."""
    return continuous_from_text(PRESSURE_NUM, PRESSURE_DEN)


def heading_continuous(axis: str) -> ContinuousZpk:
    """Heading controller of one axis (rad, N m or rad per rad of heading error)."""
    k, den, _ = HEADING_AXES[axis]
    return continuous_from_text(f"{k!r}*{HEADING_NUM}", f"s*{den}")


def ground_path_continuous() -> ContinuousZpk:
    """Ground-path controller of section 4.2: rad of heading demand per m of offset error."""
    return continuous_from_text(GROUND_PATH_NUM, GROUND_PATH_DEN)


def pressure_discrete(fs: float = BASE_HZ) -> DiscreteZpk:
    return tustin(pressure_continuous(), fs, rolloff_hz=PRESSURE_ROLLOFF_HZ)


def heading_discrete(axis: str, rolloff_hz: float | None = HEADING_ROLLOFF_HZ,
                     fs: float = BASE_HZ) -> DiscreteZpk:
    """Tustin at ``fs``; ``rolloff_hz=None`` keeps the z = -1 pole (comparison only)."""
    return tustin(heading_continuous(axis), fs, rolloff_hz=rolloff_hz)


def ground_path_discrete(fs: float = GUIDANCE_HZ) -> DiscreteZpk:
    return tustin(ground_path_continuous(), fs)


def scaled(d: DiscreteZpk, in_lsb: float, out_lsb: float) -> DiscreteZpk:
    """The same filter from input counts (``in_lsb`` SI per count) to output counts."""
    return DiscreteZpk(d.zeros, d.poles, d.k * in_lsb / out_lsb, d.fs, d.marginal_poles, d.warnings)


# --------------------------------------------------------------------------------------------
# integrator + cascade split and its integer tables


@dataclass(frozen=True)
class SeriesTable(Series):
    """A flight :class:`fsw.coefficients.Series` (what
    :class:`fsw.integral_cascade.IntegralCascade` needs) with the cascade's DC gain and the
    scaled design (counts to counts) it came from."""

    dc_gain: float          # of the cascade R(z), output units per unit of w
    design: DiscreteZpk     # the scaled design (counts to counts) it came from


def series_table(d: DiscreteZpk, in_frac: int, out_frac: int, out_limit: float,
                 windup_margin: float = 1.0) -> SeriesTable:
    """Split ``d`` (one pole at z = 1) into integrator + cascade and quantize the cascade.

    ``d`` maps input units to output units (see :func:`scaled`); ``out_limit`` (output units)
    is the saturation of the output. The integrator is clamped where the cascade's DC output
    is ``windup_margin * out_limit`` (default 1): it can hold the output at its limit and no
    further.
    """
    ones = [p for p in d.poles if abs(p - 1) < 1e-12]
    if len(ones) != 1:
        raise ValueError(f"need exactly one pole at z = 1, got {len(ones)}")
    if not out_limit > 0:
        raise ValueError("output limit must be positive")
    poles = list(d.poles)
    poles[poles.index(ones[0])] = 0j
    marginal = tuple(p for p in d.marginal_poles if abs(p - 1) >= 1e-12)
    notes = tuple(w for w in d.warnings if not w.startswith("MARGINAL pole at z = +1"))
    rem = DiscreteZpk(d.zeros, tuple(poles), d.k, d.fs, marginal, notes)
    g = rem.k
    for z in rem.zeros:
        g *= 1 - z
    for p in rem.poles:
        if abs(p + 1) < 1e-12:  # z = -1 pole: DC gain 1/2 of that factor
            g /= 2.0
        else:
            g /= 1 - p
    g = float(g.real if isinstance(g, complex) else g)
    if g == 0 or not math.isfinite(g):
        raise ValueError("cascade DC gain is zero")
    w_real = windup_margin * out_limit / abs(g)
    table = quantize_cascade(rem, in_frac=in_frac, in_range=w_real)
    w_max = min(table.in_max, math.floor(w_real * 2.0 ** in_frac))
    shift = table.out_frac - out_frac  # < 0: the output word is coarser than out_frac
    return SeriesTable(table, in_frac, w_max, out_frac, shift,
                       math.floor(out_limit * 2.0 ** out_frac), 1 if g > 0 else -1, g, rem)


def pressure_table(in_lsb_pa: float, in_frac: int, out_lsb_m: float, out_frac: int,
                   travel_m: float) -> SeriesTable:
    """Pressure controller from pressure-error counts to spool counts, saturating at the travel."""
    return series_table(scaled(pressure_discrete(), in_lsb_pa, out_lsb_m), in_frac, out_frac,
                        travel_m / out_lsb_m)


def heading_table(axis: str, in_lsb_rad: float, out_lsb: float, out_frac: int, limit: float,
                  rolloff_hz: float | None = HEADING_ROLLOFF_HZ) -> SeriesTable:
    """Heading controller of ``axis`` from heading-error counts to output counts (limit in SI)."""
    return series_table(scaled(heading_discrete(axis, rolloff_hz), in_lsb_rad, out_lsb), 0,
                        out_frac, limit / out_lsb)


def ground_path_table(in_lsb_m: float, in_range_m: float, out_lsb_rad: float) -> CascadeTable:
    """Ground-path controller from offset-error counts (``|e| <= in_range_m``) to heading counts."""
    d = scaled(ground_path_discrete(), in_lsb_m, out_lsb_rad)
    return quantize_cascade(d, in_frac=0, in_range=in_range_m / in_lsb_m)


# --------------------------------------------------------------------------------------------
# the generated coefficient module of the flight image (``hil design rollout``)

STEER_ACTUATOR = ("2700", "(s+20)*(s+135)")   #: H_steer of section 3.1 (the steering monitor's model)
#: the fsw parameters the tables are made for (``apply=DESIGN`` in the app's PARAMS)
DESIGN_PARAMS = ("HDG_ROLLOFF", "STR_LIM", "RUD_LIM", "DIFF_LIM")


def coefficient_tables(design: dict[str, float]) -> dict:
    """Every designed controller of the roll-out app, quantized for the flight laws' scales."""
    from fsw.apps.rollout.antiskid import TORQUE_Q
    from fsw.apps.rollout.brake_pressure import PRESS_FRAC, PRESS_LSB_BAR, SPOOL_FRAC, SPOOL_LSB_M, VALVE_TRAVEL_M
    from fsw.apps.rollout.ground_path import OFFSET_LSB_M, OFFSET_RANGE_M
    from fsw.apps.rollout.heading import ANGLE_LSB_RAD, PSI_FINE_LSB_RAD

    rolloff = design["HDG_ROLLOFF"]
    steer_model = tustin(continuous_from_text(*STEER_ACTUATOR), BASE_HZ)
    return {
        "PRESSURE": pressure_table(PRESS_LSB_BAR * 1e5, PRESS_FRAC, SPOOL_LSB_M, SPOOL_FRAC, VALVE_TRAVEL_M),
        "HEADING_STEERING": heading_table("steering", PSI_FINE_LSB_RAD, ANGLE_LSB_RAD, 0,
                                          design["STR_LIM"], rolloff),
        "HEADING_BRAKE": heading_table("brake", PSI_FINE_LSB_RAD, TORQUE_Q.lsb, 0,
                                       max(1.0, design["DIFF_LIM"]), rolloff),
        "HEADING_RUDDER": heading_table("rudder", PSI_FINE_LSB_RAD, ANGLE_LSB_RAD, 0,
                                        design["RUD_LIM"], rolloff),
        "GROUND_PATH": ground_path_table(OFFSET_LSB_M, OFFSET_RANGE_M, PSI_FINE_LSB_RAD),
        "STEER_MODEL": quantize_cascade(steer_model, in_frac=0, in_range=32768.0),
    }


def design_defaults() -> dict[str, float]:
    """The design parameters' defaults, from the app's parameter table."""
    from fsw.apps.rollout.app import new_param_table
    v = new_param_table().values()
    return {k: v[k] for k in DESIGN_PARAMS}


def generate(design: dict[str, float] | None = None) -> str:
    """The text of ``fsw/apps/rollout/coefficients.py`` for ``design`` (default: the defaults)."""
    from tools.design.codegen import render, tool_version

    d = design_defaults() if design is None else {k: float(design[k]) for k in DESIGN_PARAMS}
    source = {
        "pressure": f"C = {PRESSURE_NUM} / {PRESSURE_DEN} m/Pa, roll-off {PRESSURE_ROLLOFF_HZ:g} Hz, "
                    f"Tustin {BASE_HZ:g} Hz (section 2.3.3)",
        "heading": f"C = K {HEADING_NUM} / (s D(s)), K and D per axis {HEADING_AXES!r}, roll-off "
                   f"{d['HDG_ROLLOFF']!r} Hz, Tustin {BASE_HZ:g} Hz (sections 3.2-3.4)",
        "ground_path": f"C_y = {GROUND_PATH_NUM} / {GROUND_PATH_DEN} rad/m, Tustin {GUIDANCE_HZ:g} Hz (4.2)",
        "steer_model": f"H_steer = {STEER_ACTUATOR[0]} / ({STEER_ACTUATOR[1]}), Tustin {BASE_HZ:g} Hz (3.1)",
        "tools": f"tools.rollout.design and tools.design of {tool_version()}",
    }
    return render("Coefficient tables of the roll-out app (seed 001): every designed controller in integers.",
                  "hil design rollout", d, source, coefficient_tables(d))
