"""Design calculator of the Sandia RV roll control report (seed 000), equations 12-61.

Pure float functions, one per equation, in the document's units (ft, lb, slug, s, rad), and
:func:`analyze`, which takes a flat mapping of named inputs, fills the defaults of Table I and
the analog runs, and returns every output those inputs determine together with its
equation number and unit, the inputs each missing output still needs, and notes.

Sign conventions (as in the document): the analysis is written for spin-up, ``alpha_t < 0``,
where the aerodynamic roll torque ``-N_th y0 alpha_t`` is positive and pushes p up to pd;
thrusters come on (u = -1) at pd and go off at pc. Roll reversal (alpha_t > 0) is the mirror
image at pa/pb, so every timing and boundary formula below takes the magnitude
``A = |N_th y0 alpha_t|``, the aerodynamic roll torque.

Where the OCR text or the document's own arithmetic is ambiguous, the choice and its reason
are written next to the function. In short:

* Example 6/7 use ``7.46 = A`` at q' = 35e3 lb/ft^2 (Example 5, case 1): A/Ix = 33.1 /s and
  ``(L_u - 7.46) 0.03 / 0.225 >= 12`` gives ``L_u >= 97.5`` (the minus sign is lost in OCR).
* Eq 54 (undesirable limit cycle): evaluating the printed integral of eq 53 with eqs 50 and 52
  gives ``sqrt(eps) - A tau [1 + ln(sqrt(eps)/(A tau))]`` (2.708 for Example 8). The printed
  value 3.676 comes from ``sqrt(eps) + A tau [ln(sqrt(eps)/(A tau)) - 1]``, which treats the
  aerodynamic torque as aiding the decaying thrust; that contradicts the definition of T*
  (eq 51: the instant the decaying thrust torque *equals* the opposing aerodynamic torque).
  ``limit_cycle_rhs`` is the physics form; ``limit_cycle_rhs_doc`` reproduces the printed one.
  Example 8's left-hand side 1.125 is Ix times a 5 rad/s band (pd - pc); with the analog band
  pc - pa = 12 it is 2.7. Both are below both right-hand sides.
* Eq 61 (with dead time): the physics form is
  ``Ix (pc - pa) - 2 rm F0 TD < 2 rm F0 tau - A tau [ln(2 rm F0 / A) + 1]`` (1.1 < 3.326 for
  Example 9); the printed "1.1 < 4 - 0.353" uses ``[ln(2 rm F0 / A) - 1]`` (the sign of the
  ``e^(-T*/tau)`` term flipped). ``dead_time_limit_cycle_rhs_doc`` reproduces the printed one.
  Eq 60 neglects the aerodynamic torque during TD, as the document states; kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

from scipy.optimize import brentq

DEG = math.pi / 180.0

#: eqs 20-22: integral of the Gaussian fit q' = 76.5e3 exp(-0.0278 (t-33)^2) over all time,
#: 76.5e3 * 6.0 * sqrt(pi) lb s/ft^2 (6.0 = 1/sqrt(0.0278), as the document rounds it).
Q_INTEGRAL_GAUSSIAN_PSF_S = 76.5e3 * 6.0 * math.sqrt(math.pi)


class RollInputError(ValueError):
    """A calculator input is unknown, not a finite number, or physically meaningless."""


# ---------------------------------------------------------------------------------------
# One function per equation
# ---------------------------------------------------------------------------------------

def normal_force_slope(cn_theta_per_rad: float, s_ft2: float, q_psf: float) -> float:
    """Eq 9a: ``N_th = CN_th S q'`` [lbf/rad], from CN_th [/rad], S [ft^2], q' [lb/ft^2]."""
    return cn_theta_per_rad * s_ft2 * q_psf


def dc_roll_torque(n_theta: float, y0_ft: float, alpha_t_rad: float) -> float:
    """Eq 12: short-term average (DC) aerodynamic roll torque ``L_DC = -N_th y0 alpha_t``
    [lb ft], signed: positive (spin-up) for alpha_t < 0 with y0 > 0."""
    return -n_theta * y0_ft * alpha_t_rad


def aero_roll_torque(n_theta: float, y0_ft: float, alpha_t_rad: float) -> float:
    """Eq 12 magnitude: ``A = |N_th y0 alpha_t|`` [lb ft], the torque every timing formula
    (eqs 27-61) is written with."""
    return abs(n_theta * y0_ft * alpha_t_rad)


def peak_roll_torque(n_theta: float, y0_ft: float, theta_rad: float,
                     alpha_t_rad: float) -> float:
    """Eq 13: peak roll torque at roll resonance p = psi' [lb ft].

    The document writes ``N_th y0 (theta - alpha_t)`` for alpha_t < 0 (peak at phi = -pi/2).
    From eq 11, ``|-N_th y0 (theta sin(phi) + alpha_t)|`` peaks at ``N_th y0 (|theta| +
    |alpha_t|)`` for either sign of alpha_t, which is what is returned (identical to the
    printed form for theta >= 0, alpha_t <= 0).
    """
    return abs(n_theta * y0_ft) * (abs(theta_rad) + abs(alpha_t_rad))


def impulse_min(cn_theta_per_rad: float, s_ft2: float, y0_ft: float, alpha_t_rad: float,
                rm_ft: float, q_integral_psf_s: float = Q_INTEGRAL_GAUSSIAN_PSF_S) -> float:
    """Eqs 18/23: minimum total impulse ``I = CN_th S y0 |alpha_t| / rm * integral(q' dt)``
    [lb s]. ``q_integral_psf_s`` [lb s/ft^2] defaults to the Gaussian fit of eqs 20-22; the
    bench passes the integral of its own q'(t) history. A lower bound: a real bang-bang-off
    system spends more (Figures 22-27)."""
    return cn_theta_per_rad * s_ft2 * y0_ft * abs(alpha_t_rad) / rm_ft * q_integral_psf_s


def fuel_mass(impulse_lbf_s: float, isp_s: float) -> float:
    """Example 4: propellant mass [lbm] for a total impulse [lb s] at specific impulse
    Isp [lb s/lbm]."""
    return impulse_lbf_s / isp_s


def time_off_hysteresis(ix: float, pc: float, pd: float, a: float) -> float:
    """Eq 27: ``T1 = Ix (pd - pc) / A`` [s], thrusters off, p rising from pc to pd."""
    return ix * (pd - pc) / a if a > 0 else math.inf


def time_on_hysteresis(ix: float, pc: float, pd: float, lu: float, a: float) -> float:
    """Eq 28: ``T2 = Ix (pd - pc) / (L_u - A)`` [s], thrusters on, p falling from pd to pc
    (ideal thrusters: no lag). ``inf`` when L_u <= A: the vehicle spins up."""
    return ix * (pd - pc) / (lu - a) if lu > a else math.inf


def dead_time_rise(a: float, tsd: float, ix: float) -> float:
    """Eq 29: roll-rate rise past pd during the switching dead time, ``A T_sd / Ix``
    [rad/s] (Example 6: 33.1 T_sd)."""
    return a * tsd / ix


def dead_time_drop(lu: float, a: float, tsd: float, ix: float) -> float:
    """Eq 30: roll-rate fall past pc during the switching dead time, ``(L_u - A) T_sd / Ix``
    [rad/s]."""
    return (lu - a) * tsd / ix


def dead_time_unstable(lu: float, a: float, tsd: float, ix: float, pa: float,
                       pc: float) -> bool:
    """Eqs 31/32: dead-time instability (the wrong thrusters fire) when
    ``(L_u - A) T_sd / Ix >= pc - pa``."""
    return dead_time_drop(lu, a, tsd, ix) >= pc - pa


def dead_time_torque_limit(ix: float, pa: float, pc: float, tsd: float, a: float) -> float:
    """Eq 32 solved for the control torque: unstable for ``L_u >= Ix (pc - pa) / T_sd + A``
    [lb ft] (Example 7: 0.225 * 12 / 0.03 + 7.46 = 97.5). ``inf`` when T_sd = 0."""
    return ix * (pc - pa) / tsd + a if tsd > 0 else math.inf


def valve_times(t1: float, t2: float, tsd: float) -> tuple[float, float]:
    """Eqs 33/34: valve off and on times with switching dead time, ``(T1 + T_sd,
    T2 + T_sd)`` [s]."""
    return t1 + tsd, t2 + tsd


def on_time_lag(ix: float, pc: float, pd: float, l0: float, a: float) -> float:
    """Eq 41: thruster on time with lag, ``T_on ~= Ix (pd - pc) / (2 rm F0 - A)`` [s];
    ``l0 = 2 rm F0`` [lb ft]. Eq 40 with tau << T_on; it drops ``-tau`` from
    ``T_on - tau (1 - exp(-T_on/tau))``, so it is short by about ``tau l0 / (l0 - A)``
    (see :func:`on_time_lag_exact`). ``inf`` when l0 <= A."""
    return ix * (pd - pc) / (l0 - a) if l0 > a else math.inf


def on_time_lag_exact(ix: float, pc: float, pd: float, l0: float, a: float,
                      tau: float) -> float:
    """Eq 40 solved exactly for T_on [s]: thrust ``f = -F0 (1 - exp(-t/tau))`` from f = 0 at
    pd (eq 39), ``Ix (pd - pc) = l0 (T - tau (1 - exp(-T/tau))) - A T``. ``inf`` when
    l0 <= A."""
    if l0 <= a:
        return math.inf
    dp = ix * (pd - pc)

    def g(t: float) -> float:
        return l0 * (t - tau * (1.0 - math.exp(-t / tau))) - a * t - dp

    hi = (dp + l0 * tau) / (l0 - a) + tau  # g(hi) > 0 since t - tau(1-e) > t - tau
    return brentq(g, 0.0, hi, xtol=1e-12)


def off_time_lag(ix: float, pc: float, pd: float, l0: float, a: float, tau: float) -> float:
    """Eq 44: thruster off time with decaying thrust ``f = -F0 exp(-t/tau)`` (eq 43),
    ``T_off ~= (Ix (pd - pc) + 2 rm F0 tau) / A`` [s] (T_off >> tau). ``inf`` when A = 0."""
    return (ix * (pd - pc) + l0 * tau) / a if a > 0 else math.inf


def off_time_lag_exact(ix: float, pc: float, pd: float, l0: float, a: float,
                       tau: float) -> float:
    """Eq 42 with eq 43 solved exactly for T_off [s]:
    ``Ix (pd - pc) = A T - l0 tau (1 - exp(-T/tau))``. ``inf`` when A = 0."""
    if a <= 0:
        return math.inf
    dp = ix * (pd - pc)

    def g(t: float) -> float:
        return a * t - l0 * tau * (1.0 - math.exp(-t / tau)) - dp

    return brentq(g, 0.0, (dp + l0 * tau) / a + tau, xtol=1e-12)


def switch_time_large_thrust_quadratic(ix: float, pc: float, pd: float, l0: float, a: float,
                                       tau: float) -> float:
    """Eq 47: time Tc [s] from pd back to pc when Tc < tau (thrust still rising linearly,
    ``f ~= -F0 t / tau``): root of ``l0 Tc^2 / (2 tau) - A Tc - Ix (pd - pc) = 0``,
    ``Tc = tau A / l0 + sqrt((tau A / l0)^2 + 2 tau Ix (pd - pc) / l0)``."""
    b = tau * a / l0
    return b + math.sqrt(b * b + 2.0 * tau * ix * (pd - pc) / l0)


def switch_time_large_thrust(ix: float, pc: float, pd: float, l0: float, tau: float) -> float:
    """Eq 49: ``Tc = sqrt(2 tau Ix (pd - pc) / (2 rm F0))`` [s], eq 47 when eq 48 holds
    (``2 tau Ix (pd - pc) / l0 >> (tau A / l0)^2``). Example 8: 0.034 s."""
    return math.sqrt(2.0 * tau * ix * (pd - pc) / l0)


def thrust_at_switch_off(f0: float, tc: float, tau: float) -> float:
    """Eq 50: ``F_c = -F0 Tc / tau`` [lb], eq 46 linearised for Tc < tau (Example 8: -68)."""
    return -f0 * tc / tau


def thrust_at_switch_off_exact(f0: float, tc: float, tau: float, td: float = 0.0) -> float:
    """Eqs 46/56: ``F_c = -F0 (1 - exp(-(Tc - TD)/tau))`` [lb]."""
    return -f0 * (1.0 - math.exp(-max(tc - td, 0.0) / tau))


def overshoot_time(rm: float, fc: float, a: float, tau: float) -> float:
    """Eqs 51/52 (and 58 with ``F_c = -F0``): ``T* = tau ln(2 rm |F_c| / A)`` [s], the time
    after switch-off at which the decaying thrust torque equals the aerodynamic torque and p
    stops falling. 0 when ``2 rm |F_c| <= A`` (p never falls past pc); ``inf`` when A = 0."""
    if a <= 0:
        return math.inf
    ratio = 2.0 * rm * abs(fc) / a
    return tau * math.log(ratio) if ratio > 1.0 else 0.0


def lag_epsilon(tau: float, l0: float, ix: float, pc: float, pd: float) -> float:
    """Eq 55: ``eps = 2 tau (2 rm F0) Ix (pd - pc)`` [(lb ft s)^2]; ``sqrt(eps) = 2 rm |F_c|
    tau`` with eqs 49/50."""
    return 2.0 * tau * l0 * ix * (pd - pc)


def limit_cycle_lhs(ix: float, pa: float, pc: float) -> float:
    """Eq 54 left-hand side ``Ix (pc - pa)`` [lb ft s]: the angular-momentum margin from the
    switch-off point pc down to the wrong-thruster switch pa."""
    return ix * (pc - pa)


def overshoot_momentum(l_fc: float, a: float, tau: float) -> float:
    """Eq 53 evaluated: ``integral_0^T* (2 rm |F_c| exp(-t/tau) - A) dt
    = l_fc tau - A tau [1 + ln(l_fc / A)]`` [lb ft s], ``l_fc = 2 rm |F_c|``: Ix times the
    fall of p below the switch-off point. 0 when l_fc <= A."""
    if l_fc <= a:
        return 0.0
    if a <= 0:
        return l_fc * tau
    return l_fc * tau - a * tau * (1.0 + math.log(l_fc / a))


def limit_cycle_rhs(eps: float, a: float, tau: float) -> float:
    """Eq 54 right-hand side, physics form [lb ft s]:
    ``sqrt(eps) - A tau [1 + ln(sqrt(eps) / (A tau))]`` (eq 53 with eqs 50 and 52, i.e.
    :func:`overshoot_momentum` with ``l_fc tau = sqrt(eps)``). Example 8: 2.708."""
    return overshoot_momentum(math.sqrt(eps) / tau, a, tau)


def limit_cycle_rhs_doc(eps: float, a: float, tau: float) -> float:
    """Eq 54 right-hand side as the document evaluates it [lb ft s]:
    ``sqrt(eps) + A tau [ln(sqrt(eps) / (A tau)) - 1]`` (Example 8's printed 3.676). Kept for
    traceability only; see the module docstring for why it is not the physics."""
    root = math.sqrt(eps)
    return root + a * tau * (math.log(root / (a * tau)) - 1.0) if a > 0 else root


def undesirable_limit_cycle(lhs: float, rhs: float) -> bool:
    """Eq 54: the undesirable (full-band) limit cycle exists when ``lhs < rhs``."""
    return lhs < rhs


def dead_time_limit_cycle_lhs(ix: float, pa: float, pc: float, l0: float, td: float) -> float:
    """Eqs 60/61 left-hand side ``Ix (pc - pa) - 2 rm F0 TD`` [lb ft s]: eq 60, p keeps
    falling at full thrust for TD after the switch-off command (aerodynamic torque over TD
    neglected, as the document assumes)."""
    return ix * (pc - pa) - l0 * td


def dead_time_limit_cycle_rhs(l0: float, a: float, tau: float) -> float:
    """Eq 61 right-hand side, physics form [lb ft s]: eq 59 with ``F_c ~= -F0`` (eq 57) and
    eq 58, ``2 rm F0 tau - A tau [1 + ln(2 rm F0 / A)]``. Example 9: 4 - 0.674 = 3.326."""
    return overshoot_momentum(l0, a, tau)


def dead_time_limit_cycle_rhs_doc(l0: float, a: float, tau: float) -> float:
    """Eq 61 right-hand side as Example 9 evaluates it [lb ft s]:
    ``2 rm F0 tau - A tau [ln(2 rm F0 / A) - 1]`` ("4 - 0.353"). Traceability only."""
    return l0 * tau - a * tau * (math.log(l0 / a) - 1.0) if a > 0 else l0 * tau


# ---------------------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class InputSpec:
    key: str
    unit: str
    default: float | None
    text: str
    check: str = "positive"  # positive | nonnegative | any


INPUTS: tuple[InputSpec, ...] = (
    InputSpec("q_psf", "lb/ft^2", None, "dynamic pressure q'"),
    InputSpec("y0_ft", "ft", None, "CG offset y0 (give the sign through alpha_t)",
              "nonnegative"),
    InputSpec("alpha_t_deg", "deg", None, "out-of-plane trim angle (< 0 spin-up)", "any"),
    InputSpec("alpha_t_rad", "rad", None, "same, in radians", "any"),
    InputSpec("theta_deg", "deg", None, "angle of attack at roll resonance (eq 13)", "any"),
    InputSpec("theta_rad", "rad", None, "same, in radians", "any"),
    InputSpec("Lu_lbft", "lb ft", None, "control torque L_u (default 2 rm F0)"),
    InputSpec("F0_lbf", "lbf", None, "thrust of one thruster F0"),
    InputSpec("rm_ft", "ft", 0.5, "thruster moment arm rm"),
    InputSpec("tau_s", "s", 0.05, "thruster lag time constant tau"),
    InputSpec("Tsd_s", "s", None, "switching dead time T_sd (eqs 29-34)", "nonnegative"),
    InputSpec("TD_s", "s", 0.0, "total dead time T_D (eqs 56-61)", "nonnegative"),
    InputSpec("pa", "rad/s", 8.0, "hysteresis: +thrust on below pa", "any"),
    InputSpec("pb", "rad/s", 13.0, "hysteresis: +thrust off above pb", "any"),
    InputSpec("pc", "rad/s", 20.0, "hysteresis: -thrust off below pc", "any"),
    InputSpec("pd", "rad/s", 25.0, "hysteresis: -thrust on above pd", "any"),
    InputSpec("Ix_slugft2", "slug ft^2", 0.225, "roll inertia Ix (Table I)"),
    InputSpec("S_ft2", "ft^2", 0.852, "reference area S (Table I)"),
    InputSpec("CN_theta_per_rad", "1/rad", 1.433, "normal force slope (Table I)"),
    InputSpec("CN_theta_per_deg", "1/deg", None, "same, per degree (Examples 1-5: 2.5e-2)"),
    InputSpec("Isp_s", "s", 210.0, "specific impulse (Example 4, hydrazine)"),
    InputSpec("q_integral_psf_s", "lb s/ft^2", Q_INTEGRAL_GAUSSIAN_PSF_S,
              "integral of q' dt (eq 23; default the eq 20-22 Gaussian fit)"),
)
INPUT_BY_KEY = {spec.key: spec for spec in INPUTS}

# Pairs of alternative spellings: (canonical, alternative, factor alternative -> canonical)
_ALTERNATIVES = (("alpha_t_rad", "alpha_t_deg", DEG), ("theta_rad", "theta_deg", DEG),
                 ("CN_theta_per_rad", "CN_theta_per_deg", 1.0 / DEG))


def resolve_inputs(raw: Mapping[str, float]) -> dict[str, float | None]:
    """Validate ``raw`` (input key -> float) and fill defaults.

    Returns canonical keys only (angles in rad, CN per rad, ``Lu_lbft`` filled from
    ``2 rm F0`` when only F0 is given); a key whose value is unknown maps to None.
    Raises :class:`RollInputError` with one line for an unknown key, a non-finite value, a
    value out of its physical range, two spellings of one quantity, a control torque that
    contradicts ``2 rm F0``, or a hysteresis band not ordered ``pa < pb < pc < pd``.
    """
    for key, value in raw.items():
        spec = INPUT_BY_KEY.get(key)
        if spec is None:
            raise RollInputError(f"unknown input {key!r}; known: {', '.join(INPUT_BY_KEY)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise RollInputError(f"{key} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise RollInputError(f"{key} must be finite, got {value!r}")
        if spec.check == "positive" and not value > 0:
            raise RollInputError(f"{key} must be > 0 ({spec.text}), got {value:g}")
        if spec.check == "nonnegative" and value < 0:
            raise RollInputError(f"{key} must be >= 0 ({spec.text}), got {value:g}")
    vals: dict[str, float | None] = {s.key: s.default for s in INPUTS}
    vals.update({k: float(v) for k, v in raw.items()})
    for canon, alt, factor in _ALTERNATIVES:
        if canon in raw and alt in raw:
            raise RollInputError(f"give {canon} or {alt}, not both")
        if alt in raw:
            vals[canon] = float(raw[alt]) * factor
        vals.pop(alt)
    band = [vals[k] for k in ("pa", "pb", "pc", "pd")]
    if not band[0] < band[1] < band[2] < band[3]:
        raise RollInputError("hysteresis band must satisfy pa < pb < pc < pd, got "
                             + ", ".join(f"{k}={v:g}" for k, v in zip(("pa", "pb", "pc", "pd"), band)))
    f0, rm = vals["F0_lbf"], vals["rm_ft"]
    if vals["Lu_lbft"] is None and f0 is not None:
        vals["Lu_lbft"] = 2.0 * rm * f0
    elif vals["Lu_lbft"] is not None and f0 is not None:
        if not math.isclose(vals["Lu_lbft"], 2.0 * rm * f0, rel_tol=1e-9):
            raise RollInputError(f"Lu_lbft={vals['Lu_lbft']:g} contradicts 2 rm F0 = "
                                 f"{2.0 * rm * f0:g}; give one of them")
    return vals


# ---------------------------------------------------------------------------------------
# The calculator
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Output:
    value: float | bool | None  # None: unbounded (inf) or undefined, see notes
    equation: str
    unit: str


@dataclass
class RollReport:
    """Result of :func:`analyze`: ``outputs`` (key -> Output), ``missing`` (output key ->
    inputs it still needs), ``notes`` (one line each), ``inputs`` (canonical values used)."""
    inputs: dict[str, float | None]
    outputs: dict[str, Output] = field(default_factory=dict)
    missing: dict[str, list[str]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def value(self, key: str) -> float | bool | None:
        return self.outputs[key].value

    def values(self) -> dict[str, float | bool | None]:
        return {k: o.value for k, o in self.outputs.items()}


_LU = "Lu_lbft or F0_lbf"
_AERO = ("q_psf", "y0_ft", "alpha_t")
# (output key, equation, unit, inputs needed); order is the display order.
OUTPUTS: tuple[tuple[str, str, str, tuple[str, ...]], ...] = (
    ("N_theta_lbf_per_rad", "9a", "lbf/rad", ("q_psf",)),
    ("aero_roll_torque_lbft", "12", "lb ft", _AERO),
    ("L_dc_lbft", "12", "lb ft", _AERO),
    ("L_peak_lbft", "13", "lb ft", _AERO + ("theta",)),
    ("impulse_min_lbf_s", "23", "lb s", ("y0_ft", "alpha_t")),
    ("fuel_min_lbm", "23/Ex4", "lbm", ("y0_ft", "alpha_t")),
    ("T1_s", "27", "s", _AERO),
    ("T2_s", "28", "s", _AERO + (_LU,)),
    ("dp_dead_time_rad_s", "29", "rad/s", _AERO + ("Tsd_s",)),
    ("dp_drop_dead_time_rad_s", "30", "rad/s", _AERO + ("Tsd_s", _LU)),
    ("Lu_dead_time_limit_lbft", "32", "lb ft", _AERO + ("Tsd_s",)),
    ("dead_time_unstable", "32", "bool", _AERO + ("Tsd_s", _LU)),
    ("T_valve_off_s", "33", "s", _AERO + ("Tsd_s",)),
    ("T_valve_on_s", "34", "s", _AERO + ("Tsd_s", _LU)),
    ("T_on_s", "41", "s", _AERO + ("F0_lbf",)),
    ("T_on_exact_s", "40", "s", _AERO + ("F0_lbf",)),
    ("T_off_s", "44", "s", _AERO + ("F0_lbf",)),
    ("T_off_exact_s", "42-43", "s", _AERO + ("F0_lbf",)),
    ("Tc_s", "49", "s", ("F0_lbf",)),
    ("Tc_quadratic_s", "47", "s", _AERO + ("F0_lbf",)),
    ("Fc_lbf", "50", "lbf", ("F0_lbf",)),
    ("Fc_exact_lbf", "45-46", "lbf", _AERO + ("F0_lbf",)),
    ("T_star_s", "52", "s", _AERO + ("F0_lbf",)),
    ("eps_lbfts2", "55", "(lb ft s)^2", ("F0_lbf",)),
    ("limit_cycle_lhs", "54", "lb ft s", ()),
    ("limit_cycle_rhs", "53-54", "lb ft s", _AERO + ("F0_lbf",)),
    ("limit_cycle_rhs_doc", "54 (printed)", "lb ft s", _AERO + ("F0_lbf",)),
    ("undesirable_limit_cycle", "54", "bool", _AERO + ("F0_lbf",)),
    ("limit_cycle_rhs_exact", "45,46,53", "lb ft s", _AERO + ("F0_lbf",)),
    ("undesirable_limit_cycle_exact", "45,46,53", "bool", _AERO + ("F0_lbf",)),
    ("dead_time_limit_cycle_lhs", "60-61", "lb ft s", ("F0_lbf",)),
    ("dead_time_limit_cycle_rhs", "59-61", "lb ft s", _AERO + ("F0_lbf",)),
    ("dead_time_limit_cycle_rhs_doc", "61 (printed)", "lb ft s", _AERO + ("F0_lbf",)),
    ("undesirable_limit_cycle_dead_time", "61", "bool", _AERO + ("F0_lbf",)),
)
OUTPUT_INFO = {key: (eq, unit) for key, eq, unit, _ in OUTPUTS}


def _have(vals: Mapping[str, float | None], need: str) -> bool:
    if need == _LU:
        return vals["Lu_lbft"] is not None
    if need in ("alpha_t", "theta"):
        return vals[need + "_rad"] is not None
    return vals[need] is not None


def _need_label(need: str) -> str:
    return {"alpha_t": "alpha_t_deg", "theta": "theta_deg"}.get(need, need)


def _compute(v: Mapping[str, float | None]) -> dict[str, Callable[[], object]]:
    """Lazily evaluated formulas for each output (only called when its inputs exist)."""
    ix, pa, pc, pd = v["Ix_slugft2"], v["pa"], v["pc"], v["pd"]
    tau, rm, td = v["tau_s"], v["rm_ft"], v["TD_s"]

    def n() -> float:
        return normal_force_slope(v["CN_theta_per_rad"], v["S_ft2"], v["q_psf"])

    def a() -> float:
        return aero_roll_torque(n(), v["y0_ft"], v["alpha_t_rad"])

    def l0() -> float:
        return 2.0 * rm * v["F0_lbf"]

    def eps() -> float:
        return lag_epsilon(tau, l0(), ix, pc, pd)

    def tc() -> float:
        return switch_time_large_thrust(ix, pc, pd, l0(), tau)

    def impulse() -> float:
        return impulse_min(v["CN_theta_per_rad"], v["S_ft2"], v["y0_ft"], v["alpha_t_rad"],
                           rm, v["q_integral_psf_s"])

    def t1() -> float:
        return time_off_hysteresis(ix, pc, pd, a())

    def t2() -> float:
        return time_on_hysteresis(ix, pc, pd, v["Lu_lbft"], a())

    def fc_exact() -> float:
        # eq 45 solved exactly is eq 40 (same on-phase from pd, f = 0): Tc = T_on exact
        t_c = on_time_lag_exact(ix, pc, pd, l0(), a(), tau)
        return thrust_at_switch_off_exact(v["F0_lbf"], t_c, tau) if math.isfinite(t_c) \
            else -v["F0_lbf"]

    def lc_rhs_exact() -> float:
        return overshoot_momentum(2.0 * rm * abs(fc_exact()), a(), tau)

    def lc_rhs() -> float:
        return limit_cycle_rhs(eps(), a(), tau)

    def dt_lhs() -> float:
        return dead_time_limit_cycle_lhs(ix, pa, pc, l0(), td)

    def dt_rhs() -> float:
        return dead_time_limit_cycle_rhs(l0(), a(), tau)

    return {
        "N_theta_lbf_per_rad": n,
        "aero_roll_torque_lbft": a,
        "L_dc_lbft": lambda: dc_roll_torque(n(), v["y0_ft"], v["alpha_t_rad"]),
        "L_peak_lbft": lambda: peak_roll_torque(n(), v["y0_ft"], v["theta_rad"],
                                                v["alpha_t_rad"]),
        "impulse_min_lbf_s": impulse,
        "fuel_min_lbm": lambda: fuel_mass(impulse(), v["Isp_s"]),
        "T1_s": t1,
        "T2_s": t2,
        "dp_dead_time_rad_s": lambda: dead_time_rise(a(), v["Tsd_s"], ix),
        "dp_drop_dead_time_rad_s": lambda: dead_time_drop(v["Lu_lbft"], a(), v["Tsd_s"], ix),
        "Lu_dead_time_limit_lbft": lambda: dead_time_torque_limit(ix, pa, pc, v["Tsd_s"], a()),
        "dead_time_unstable": lambda: dead_time_unstable(v["Lu_lbft"], a(), v["Tsd_s"], ix,
                                                         pa, pc),
        "T_valve_off_s": lambda: t1() + v["Tsd_s"],
        "T_valve_on_s": lambda: t2() + v["Tsd_s"],
        "T_on_s": lambda: on_time_lag(ix, pc, pd, l0(), a()),
        "T_on_exact_s": lambda: on_time_lag_exact(ix, pc, pd, l0(), a(), tau),
        "T_off_s": lambda: off_time_lag(ix, pc, pd, l0(), a(), tau),
        "T_off_exact_s": lambda: off_time_lag_exact(ix, pc, pd, l0(), a(), tau),
        "Tc_s": tc,
        "Tc_quadratic_s": lambda: switch_time_large_thrust_quadratic(ix, pc, pd, l0(), a(), tau),
        "Fc_lbf": lambda: thrust_at_switch_off(v["F0_lbf"], tc(), tau),
        "Fc_exact_lbf": fc_exact,
        "T_star_s": lambda: overshoot_time(rm, thrust_at_switch_off(v["F0_lbf"], tc(), tau),
                                           a(), tau),
        "eps_lbfts2": eps,
        "limit_cycle_lhs": lambda: limit_cycle_lhs(ix, pa, pc),
        "limit_cycle_rhs": lc_rhs,
        "limit_cycle_rhs_doc": lambda: limit_cycle_rhs_doc(eps(), a(), tau),
        "undesirable_limit_cycle": lambda: undesirable_limit_cycle(
            limit_cycle_lhs(ix, pa, pc), lc_rhs()),
        "limit_cycle_rhs_exact": lc_rhs_exact,
        "undesirable_limit_cycle_exact": lambda: undesirable_limit_cycle(
            limit_cycle_lhs(ix, pa, pc), lc_rhs_exact()),
        "dead_time_limit_cycle_lhs": dt_lhs,
        "dead_time_limit_cycle_rhs": dt_rhs,
        "dead_time_limit_cycle_rhs_doc": lambda: dead_time_limit_cycle_rhs_doc(l0(), a(), tau),
        "undesirable_limit_cycle_dead_time": lambda: undesirable_limit_cycle(dt_lhs(), dt_rhs()),
    }


def _add_notes(v: Mapping[str, float | None], rep: RollReport) -> None:
    out = rep.outputs
    a = out.get("aero_roll_torque_lbft")
    if a is not None and a.value == 0.0:
        rep.notes.append("A = 0 (y0 or alpha_t is zero): no aerodynamic roll torque, the "
                         "timing formulas are unbounded")
    if "T2_s" in out and out["T2_s"].value is None:
        rep.notes.append("L_u <= A: the control torque cannot overcome the aerodynamic "
                         "torque, the vehicle spins up (eq 28)")
    if "T_on_s" in out and out["T_on_s"].value is None:
        rep.notes.append("2 rm F0 <= A: thrust cannot stop the roll rate (eqs 40-41)")
    if "Tc_s" in out and out["Tc_s"].value >= v["tau_s"]:
        rep.notes.append(f"Tc = {out['Tc_s'].value:.3g} s >= tau: eqs 47-55 assume Tc < tau "
                         "(large thrust or lag); use limit_cycle_rhs_exact")
    if "dead_time_limit_cycle_lhs" in out and v["TD_s"] == 0.0:
        rep.notes.append("TD_s = 0: eqs 56-61 reduce to eq 54 with F_c = -F0 (an upper bound)")
    if "dead_time_limit_cycle_lhs" in out and v["TD_s"] > 0 and "Tc_s" in out:
        if out["Tc_s"].value + v["TD_s"] <= v["tau_s"]:
            rep.notes.append("Tc + TD <= tau: eq 57's F_c ~= -F0 overstates the thrust at "
                             "switch-off, so eq 61 is conservative")
    if "limit_cycle_rhs" in out:
        rep.notes.append("limit_cycle_rhs is eq 53 evaluated with eqs 49-52 (physics); "
                         "limit_cycle_rhs_doc is the printed eq 54 form (Example 8: 3.676); "
                         "limit_cycle_rhs_exact uses the exact F_c of eqs 45-46 (no Tc < tau)")


def analyze(raw: Mapping[str, float]) -> RollReport:
    """Evaluate every output of eqs 12-61 that ``raw`` (see :data:`INPUTS`) determines.

    Raises :class:`RollInputError` for bad input (see :func:`resolve_inputs`). Unbounded
    results (e.g. T2 when L_u <= A) have value None and a note.
    """
    vals = resolve_inputs(raw)
    rep = RollReport(inputs=vals)
    formulas = _compute(vals)
    for key, eq, unit, needs in OUTPUTS:
        lacking = [_need_label(n) for n in needs if not _have(vals, n)]
        if lacking:
            rep.missing[key] = lacking
            continue
        value = formulas[key]()
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        rep.outputs[key] = Output(value, eq, unit)
    _add_notes(vals, rep)
    return rep


def predict(params: Mapping[str, float]) -> dict[str, float | bool | None]:
    """The bench's entry point: output key -> value for ``params`` (same keys as the CLI's
    ``--set``), e.g. ``predict({"q_psf": 60e3, "y0_ft": 0.005, "alpha_t_deg": -1,
    "F0_lbf": 10})["T_on_s"]``. Outputs whose inputs are missing are absent."""
    return analyze(params).values()
