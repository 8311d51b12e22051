"""Gain design of the two- and three-loop autopilots of seed 002, and the coefficient generator.

**LQR in the Mracek-Ridgely form** (Mracek & Ridgely, *Missile Longitudinal Autopilots:
Connections Between Optimal Control and Classical Topologies*, AIAA GNC 2005). Pitch plant of
the non-rolling airframe, ``x = (alpha, q)``::

    alpha' = a alpha + q,  q' = b alpha + c delta,  A = ca alpha (G)
    a = Z_alpha/(m U), b = M_alpha/I, c = M_delta/I, ca = Z_alpha/(m g)

Two-loop: ``J = int(A^2 + rho2 delta^2)``, ``delta = -k_alpha alpha - k_q q``, so
``K_A = k_alpha m g / Z_alpha``, ``K_q = -k_q`` and, for unit DC gain,
``K_SS = 1 + (g/(K_A U)) (w0^2/(z mu) + K_q)`` with ``z = -a``, ``mu = -c``, ``w0^2 = -b``.
Three-loop: ``x = (alpha, q, delta)``, ``u = delta'``, ``J = int(A^2 + rho3 delta'^2)``,
``u = -k_alpha alpha - k_q q - k_delta delta``: ``K_q = -k_delta I/M_delta``,
``K_theta = -k_q``, ``K_IA = (k_alpha + K_q M_alpha/I) m g/Z_alpha``,
``K_SS = 1 + K_theta g/(U K_IA)`` (differentiate the three-loop law and match the terms).
With ``rho2 = 16.681 G^2/rad^2`` and ``rho3 = 0.29185 G^2 s^2/rad^2`` (notes section 1) the
default airframe gives all five printed gains.

**Pole placement** (second path, closed form, the idea of CADAC's ``control_accel``): the
closed-loop characteristic polynomials are
``s^2 + (c k_q - a) s + (c k_alpha - a c k_q - b)`` (two-loop) and
``s^3 + (k_delta - a) s^2 + (c k_q - a k_delta - b) s + (c k_alpha - a c k_q - b k_delta)``
(three-loop); matching them to the desired poles gives the gains by back-substitution.

``hil design spin [--set control.gains=document|design] [--check]`` writes (or checks)
:mod:`fsw.apps.spin.coefficients` through :func:`generate`: the integer gains of the one gain set
the design parameter ``CTRL_GAINS`` selects (0 document, 1 design; see
:data:`DESIGN_PARAMS`). The design set is the two LQR designs with the notes' weights unless
``--lqr LOOP=Q_A,R`` (``J = int(Q_A A^2 + R u^2)``, ``u`` the fin (two-loop) or the fin rate
(three-loop); only ``R/Q_A``, the notes' rho, matters) or ``--poles LOOP=P1,P2[,P3]``
(closed-loop poles in 1/s, complex as ``-5+10j``, conjugate pairs, left half-plane) chooses
otherwise for ``LOOP`` = ``two`` or ``three`` (:func:`design_options`); the file's SOURCE
records the choice as the command that remakes it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import least_squares

from plant_sim.spin.params import DEFAULT, DT_S, G_MPS2, VehicleSettings
from tools.errors import UsageError
from tools.spin.gains import Gains
from tools.spin.small_linalg import care

GENERATOR_VERSION = 1
RHO2 = 16.681  # G^2/rad^2, notes section 1: reproduces K_A, K_q of the two-loop
RHO3 = 0.29185  # G^2 s^2/rad^2, notes section 1: reproduces K_theta, K_q, K_SS of the three-loop
# The legible gains of section VIII ("K_theta = 2.42, K_q = .2594, K_SS = 1.345" and
# "K_A = .165, K_q = .2197"); K_IA and the two-loop K_SS are illegible.
PRINTED = {"K_theta": 2.42, "K_q3": 0.2594, "K_SS3": 1.345, "K_A": 0.165, "K_q2": 0.2197}


def pitch_plant(v: VehicleSettings) -> tuple[float, float, float, float]:
    """``(a, b, c, ca)`` of the non-rolling pitch plant (see the module docstring)."""
    return (v.Z_alpha_n_rad / (v.m_kg * v.U_mps), v.M_alpha_nm_rad / v.I_kgm2,
            v.M_delta_nm_rad / v.I_kgm2, v.Z_alpha_n_rad / (v.m_kg * G_MPS2))


def _lqr(A, B, Q, R) -> np.ndarray:
    X = care(A, B, Q, R)
    return np.linalg.solve(R, B.T @ X)


def k_ss_two_loop(v: VehicleSettings, K_A: float, K_q: float) -> float:
    a, b, c, _ = pitch_plant(v)
    return 1.0 + G_MPS2 / (K_A * v.U_mps) * ((-b) / ((-a) * (-c)) + K_q)


def k_ss_three_loop(v: VehicleSettings, K_IA: float, K_theta: float) -> float:
    return 1.0 + K_theta * G_MPS2 / (v.U_mps * K_IA)


def _two_loop_from_state_gains(v, k_alpha, k_q):
    K_A = float(k_alpha * v.m_kg * G_MPS2 / v.Z_alpha_n_rad)
    K_q = float(-k_q)
    return K_A, K_q, k_ss_two_loop(v, K_A, K_q)


def _three_loop_from_state_gains(v, k_alpha, k_q, k_delta):
    K_q = float(-k_delta * v.I_kgm2 / v.M_delta_nm_rad)
    K_theta = float(-k_q)
    K_IA = float((k_alpha + K_q * v.M_alpha_nm_rad / v.I_kgm2) * v.m_kg * G_MPS2 / v.Z_alpha_n_rad)
    return K_IA, K_theta, K_q, k_ss_three_loop(v, K_IA, K_theta)


def lqr_two_loop(v: VehicleSettings, rho2: float = RHO2):
    """``(K_A, K_q, K_SS, closed-loop poles)`` of the two-loop LQR design."""
    a, b, c, ca = pitch_plant(v)
    A = np.array([[a, 1.0], [b, 0.0]])
    B = np.array([[0.0], [c]])
    C = np.array([[ca, 0.0]])
    K = _lqr(A, B, C.T @ C, np.array([[rho2]]))
    poles = np.linalg.eigvals(A - B @ K)
    return (*_two_loop_from_state_gains(v, K[0, 0], K[0, 1]), poles)


def lqr_three_loop(v: VehicleSettings, rho3: float = RHO3):
    """``(K_IA, K_theta, K_q, K_SS, closed-loop poles)`` of the three-loop LQR design."""
    a, b, c, ca = pitch_plant(v)
    A = np.array([[a, 1.0, 0.0], [b, 0.0, c], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    C = np.array([[ca, 0.0, 0.0]])
    K = _lqr(A, B, C.T @ C, np.array([[rho3]]))
    poles = np.linalg.eigvals(A - B @ K)
    return (*_three_loop_from_state_gains(v, K[0, 0], K[0, 1], K[0, 2]), poles)


def _monic(poles) -> np.ndarray:
    coeffs = np.poly(poles)
    assert np.allclose(coeffs.imag, 0.0, atol=1e-9 * np.abs(coeffs).max()), "poles must be conjugate-closed"
    return coeffs.real


def place_two_loop(v: VehicleSettings, poles) -> tuple[float, float, float]:
    """``(K_A, K_q, K_SS)`` placing the two closed-loop poles (closed form)."""
    a, b, c, _ = pitch_plant(v)
    _, p1, p0 = _monic(poles)
    k_q = (p1 + a) / c
    k_alpha = (p0 + a * c * k_q + b) / c
    return _two_loop_from_state_gains(v, k_alpha, k_q)


def place_three_loop(v: VehicleSettings, poles) -> tuple[float, float, float, float]:
    """``(K_IA, K_theta, K_q, K_SS)`` placing the three closed-loop poles (closed form)."""
    a, b, c, _ = pitch_plant(v)
    _, p2, p1, p0 = _monic(poles)
    k_delta = p2 + a
    k_q = (p1 + a * k_delta + b) / c
    k_alpha = (p0 + a * c * k_q + b * k_delta) / c
    return _three_loop_from_state_gains(v, k_alpha, k_q, k_delta)


def design_gains(v: VehicleSettings = DEFAULT.vehicle, rho2: float = RHO2, rho3: float = RHO3,
                 two_poles=None, three_poles=None) -> Gains:
    """All gains from the two LQR designs on airframe ``v`` (K_SS from their formulas), or for
    a loop whose closed-loop poles are given, by pole placement."""
    K_A, K_q2, K_SS2 = lqr_two_loop(v, rho2)[:3] if two_poles is None else place_two_loop(v, two_poles)
    K_IA, K_theta, K_q3, K_SS3 = (lqr_three_loop(v, rho3)[:4] if three_poles is None
                                  else place_three_loop(v, three_poles))
    return Gains(K_A, K_q2, K_SS2, K_IA, K_theta, K_q3, K_SS3, source="design")


def document_gains() -> Gains:
    """The printed gains; the illegible ones derived: two-loop K_SS from its formula with the
    printed K_A, K_q on the default airframe, K_IA from the three-loop LQR (rho3)."""
    v = DEFAULT.vehicle
    K_IA = lqr_three_loop(v)[0]
    return Gains(PRINTED["K_A"], PRINTED["K_q2"], k_ss_two_loop(v, PRINTED["K_A"], PRINTED["K_q2"]),
                 K_IA, PRINTED["K_theta"], PRINTED["K_q3"], PRINTED["K_SS3"], source="document")


def gains(source: str, vehicle: VehicleSettings = DEFAULT.vehicle) -> Gains:
    """``"document"``: :func:`document_gains`; ``"design"``: :func:`design_gains` for ``vehicle``."""
    if source == "document":
        return document_gains()
    if source == "design":
        return design_gains(vehicle)
    raise ValueError(f"gain source {source!r}: choose document or design")


def airframe_from_printed_gains(U_mps: float = 50.0, m_kg: float = 46.0, I_kgm2: float = 22.0):
    """Solve for ``(Z_alpha, M_alpha, M_delta, rho2, rho3)`` so that both LQR designs give the
    five printed gains (five equations, five unknowns; m, I, U as printed)."""
    target = np.array([PRINTED[k] for k in ("K_A", "K_q2", "K_theta", "K_q3", "K_SS3")])

    def vehicle(x):
        return replace(DEFAULT.vehicle, U_mps=U_mps, m_kg=m_kg, I_kgm2=I_kgm2,
                       Z_alpha_n_rad=x[0] * m_kg, M_alpha_nm_rad=x[1] * I_kgm2, M_delta_nm_rad=x[2] * I_kgm2)

    def residual(x):
        v = vehicle(x)
        K_A, K_q2, _, _ = lqr_two_loop(v, math.exp(x[3]))
        _, K_theta, K_q3, K_SS3, _ = lqr_three_loop(v, math.exp(x[4]))
        return np.array([K_A, K_q2, K_theta, K_q3, K_SS3]) / target - 1.0

    # a generic start (not the answer): Z/m = -50 m/s^2/rad, M_alpha/I = -10, M_delta/I = -50 s^-2
    sol = least_squares(residual, x0=np.array([-50.0, -10.0, -50.0, 0.0, 0.0]), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if not sol.success or np.abs(sol.fun).max() > 1e-9:
        raise RuntimeError(f"no airframe reproduces the printed gains at U = {U_mps}: {sol.message}")
    x = sol.x
    return dict(Z_alpha_n_rad=float(x[0] * m_kg), M_alpha_nm_rad=float(x[1] * I_kgm2),
                M_delta_nm_rad=float(x[2] * I_kgm2), rho2=math.exp(x[3]), rho3=math.exp(x[4]))


# --- design choices of ``hil design spin`` ---------------------------------------------------

LOOPS = {"two": 2, "three": 3}  #: --lqr / --poles loop name -> number of closed-loop poles


def _loop_item(option: str, item: str) -> tuple[str, list[str]]:
    loop, sep, rest = item.partition("=")
    if not sep or loop.strip() not in LOOPS or not rest.strip():
        raise UsageError(f"{option} {item!r}: expected LOOP=Q_A,R with LOOP two or three (e.g. {option} two=1,16.681)"
                         if option == "--lqr" else
                         f"{option} {item!r}: expected LOOP=P1,P2[,P3] with LOOP two or three (e.g. {option} two=-9+10j,-9-10j)")
    return loop.strip(), [x.strip() for x in rest.split(",")]


def _lqr_item(item: str) -> tuple[str, float]:
    """``"two=Q_A,R"`` -> ``("two", R / Q_A)`` (the notes' rho)."""
    loop, parts = _loop_item("--lqr", item)
    try:
        q_a, r = (float(x) for x in parts)
    except ValueError:
        raise UsageError(f"--lqr {item!r}: expected two numbers Q_A,R (weights of A^2 and of the "
                         f"{'fin' if loop == 'two' else 'fin rate'} squared)") from None
    if not (math.isfinite(q_a) and math.isfinite(r) and q_a > 0.0 and r > 0.0):
        raise UsageError(f"--lqr {item!r}: both weights must be positive and finite")
    return loop, r / q_a


def _re_im(p: complex) -> tuple[float, float]:
    return p.real, p.imag


def _poles_item(item: str) -> tuple[str, tuple[complex, ...]]:
    """``"two=-9+10j,-9-10j"`` -> ``("two", poles)`` (1/s), checked: count, conjugates, left half-plane."""
    loop, parts = _loop_item("--poles", item)
    try:
        poles = tuple(complex(x.replace(" ", "").replace("i", "j")) for x in parts)
    except ValueError:
        raise UsageError(f"--poles {item!r}: a pole is a number in 1/s, complex as -5+10j") from None
    if len(poles) != LOOPS[loop]:
        raise UsageError(f"--poles {item!r}: the {loop}-loop has {LOOPS[loop]} closed-loop poles, not {len(poles)}")
    if not all(math.isfinite(p.real) and math.isfinite(p.imag) for p in poles):
        raise UsageError(f"--poles {item!r}: poles must be finite")
    if any(p.real >= 0.0 for p in poles):
        raise UsageError(f"--poles {item!r}: every pole must be in the left half-plane (Re < 0): "
                         f"an autopilot with a pole at Re >= 0 does not settle")
    if sorted(poles, key=_re_im) != sorted((p.conjugate() for p in poles), key=_re_im):
        raise UsageError(f"--poles {item!r}: complex poles come in conjugate pairs (the gains are real)")
    return loop, poles


def design_options(values: dict[str, float], explicit: set[str], lqr: list[str], poles: list[str]):
    """``hil design spin --lqr ... --poles ...``: the design values (``CTRL_GAINS`` = design)
    and the keyword arguments of :func:`generate`; bad input is a :class:`UsageError`.
    ``explicit``: the design parameters the user set (``--set``)."""
    if "CTRL_GAINS" in explicit and values["CTRL_GAINS"] != 1.0:
        raise UsageError("--lqr and --poles design the gains: they need control.gains=design, not document")
    by_loop: dict[str, tuple[str, object]] = {}
    for option, items, parse in (("--lqr", lqr, _lqr_item), ("--poles", poles, _poles_item)):
        for item in items:
            loop, value = parse(item)
            if loop in by_loop:
                raise UsageError(f"the {loop}-loop is given twice (one --lqr or --poles per loop)")
            by_loop[loop] = (option, value)
    options = {(f"rho{LOOPS[loop]}" if option == "--lqr" else f"{loop}_poles"): value
               for loop, (option, value) in by_loop.items()}
    return {**values, "CTRL_GAINS": 1.0}, options


def _command(rho2, rho3, two_poles, three_poles) -> str:
    """The ``hil design spin`` options that remake a design (for the file's SOURCE)."""
    def poles(ps):
        return ",".join(repr(p.real) if p.imag == 0.0 else f"{p.real!r}{p.imag:+}j" for p in ps)
    parts = [f"--poles two={poles(two_poles)}" if two_poles is not None else f"--lqr two=1,{rho2!r}",
             f"--poles three={poles(three_poles)}" if three_poles is not None else f"--lqr three=1,{rho3!r}"]
    return "hil design spin " + " ".join(parts)


# --- integer tables ------------------------------------------------------------------------

def quantize(x: float) -> tuple[int, int]:
    """``(value, frac)`` with ``value * 2**-frac ~= x`` and ``2**29 <= |value| < 2**30`` (an int32
    with one bit of headroom; relative error <= 2**-30)."""
    if x == 0.0:
        return 0, 0
    frac = 29 - math.floor(math.log2(abs(x)))
    value = round(x * 2.0 ** frac)
    if abs(value) >= 1 << 30:  # rounding up to the next power of two
        frac -= 1
        value = round(x * 2.0 ** frac)
    return value, frac


def integer_table(g: Gains, dt: float = DT_S) -> dict[str, tuple[int, int, float]]:
    """The law coefficients ``name -> (value, frac, real value)``; integrator gains per tick."""
    reals = {"2L_K_SS": g.K_SS2, "2L_K_A": g.K_A, "2L_K_Q": g.K_q2,
             "3L_K_SS": g.K_SS3, "3L_K_IA_T": g.K_IA * dt, "3L_K_THETA_T": g.K_theta * dt, "3L_K_Q": g.K_q3}
    return {k: (*quantize(x), x) for k, x in reals.items()}


def flight_refusal(tables: dict[str, tuple[int, int]]) -> str | None:
    """Why the four flight laws (:data:`fsw.apps.spin.laws.LAWS`) refuse the integer gain tables
    ``name -> (value, frac)`` (the names of :data:`fsw.apps.spin.laws.GAIN_NAMES`), None if they
    all build: a gain too large for the laws' rounding shifts is refused at design time rather
    than by the fsw at start-up."""
    from types import SimpleNamespace

    from fsw.apps.spin.laws import LAWS, three_loop_table, two_loop_table

    module = SimpleNamespace(**tables)
    two, three = two_loop_table(module), three_loop_table(module)
    for name, law in LAWS.items():
        try:
            law(two if name[0] == "2" else three)
        except ValueError as exc:
            return f"{name}: {exc}"
    return None


#: fsw parameter ids the generated tables depend on (``apply=DESIGN`` in the app's PARAMS)
DESIGN_PARAMS = ("CTRL_GAINS",)
#: CTRL_GAINS value -> gain source of :func:`gains`
GAIN_SOURCES = ("document", "design")


def generate(design: dict | None = None, dt: float = DT_S, rho2: float = RHO2, rho3: float = RHO3,
             two_poles=None, three_poles=None) -> str:
    """The text of :mod:`fsw.apps.spin.coefficients` for ``design`` (``{"CTRL_GAINS": 0 | 1}``;
    default: the document gains) on the default airframe, at the base tick ``dt``; the design
    set with the LQR weights ``rho2``, ``rho3`` or, for a loop, its closed-loop poles (1/s)."""
    from tools.design.codegen import render, tool_version

    code = 0.0 if design is None else float(design["CTRL_GAINS"])
    if code not in (0.0, 1.0):
        raise ValueError(f"CTRL_GAINS={code:g}: 0 (document) or 1 (design)")
    source_name = GAIN_SOURCES[int(code)]
    if source_name == "document" and (rho2, rho3, two_poles, three_poles) != (RHO2, RHO3, None, None):
        raise ValueError("LQR weights and poles choose the design gains, not the document's")
    v = DEFAULT.vehicle
    g = document_gains() if source_name == "document" else design_gains(v, rho2, rho3, two_poles, three_poles)
    table = integer_table(g, dt)
    names = {"2L_K_SS": "TWO_LOOP_K_SS", "2L_K_A": "TWO_LOOP_K_A", "2L_K_Q": "TWO_LOOP_K_Q",
             "3L_K_SS": "THREE_LOOP_K_SS", "3L_K_IA_T": "THREE_LOOP_K_IA_T",
             "3L_K_THETA_T": "THREE_LOOP_K_THETA_T", "3L_K_Q": "THREE_LOOP_K_Q"}
    how = ("the printed gains (section VIII); two-loop K_SS from its formula, K_IA from the "
           f"three-loop LQR (rho3 = {RHO3!r})" if source_name == "document" else
           f"{_command(rho2, rho3, two_poles, three_poles)} (LQR: rho = R/Q_A; poles in 1/s)")
    source = {
        "gains": f"{source_name}: {how}; K_A={g.K_A!r} K_q2={g.K_q2!r} K_SS2={g.K_SS2!r} "
                 f"K_IA={g.K_IA!r} K_theta={g.K_theta!r} K_q3={g.K_q3!r} K_SS3={g.K_SS3!r}",
        "airframe": f"m={v.m_kg!r} kg, I={v.I_kgm2!r} kg m^2, U={v.U_mps!r} m/s, "
                    f"Z_alpha={v.Z_alpha_n_rad!r} N/rad, M_alpha={v.M_alpha_nm_rad!r} N m/rad, "
                    f"M_delta={v.M_delta_nm_rad!r} N m/rad (plant_sim.spin.params)",
        "format": f"each gain (value, frac) = value * 2**-frac, 2**29 <= |value| < 2**30; "
                  f"K_IA and K_theta per tick of {dt!r} s",
        "tools": f"tools.spin.design v{GENERATOR_VERSION} (LQR: Hamiltonian CARE) of {tool_version()}",
    }
    tables = {names[k]: (value, frac) for k, (value, frac, _) in table.items()}
    refusal = flight_refusal(tables)
    if refusal:
        raise UsageError(f"{_command(rho2, rho3, two_poles, three_poles)}: gains K_A={g.K_A:.4g} K_q2={g.K_q2:.4g} "
                         f"K_IA={g.K_IA:.4g} K_theta={g.K_theta:.4g} K_q3={g.K_q3:.4g} do not fit the flight "
                         f"laws' integer tables ({refusal}); choose slower poles or a larger weight R")
    return render("Gain tables of the spin autopilots (seed 002): the two- and three-loop gains in integers.",
                  "hil design spin", {"CTRL_GAINS": code}, source, tables)
