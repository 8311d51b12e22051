"""Dynamic pressure q'(t) and speed V(t) of the Castor reentry (seed 000, Figures 3-4).

Plant-side input for the RV roll model: the document programs q' (lb/ft^2) and V (ft/s) as
functions of time, taken from a 6-DOF run of the Castor RV entering at 300 kft with
25,000 ft/s and a -20 deg flight path angle. Those curves survive only as OCR-damaged
figures plus four numbers in the text, so this module rebuilds them with a point-mass
ballistic entry and calibrates its one free parameter to the document's peak.

Model
-----
Point mass, no lift, non-rotating spherical Earth (radius 6,371 km, inverse-square gravity),
USSA-1976 density from :mod:`plant_sim.atmosphere`::

    dh/dt     = V sin(gamma)
    dV/dt     = -q' g0 / beta - g sin(gamma)          q' = rho V^2 / 2
    dgamma/dt = -(g / V - V / r) cos(gamma)            r = R_E + h,  g = g0 (R_E / r)^2

with beta = W / (C_D A) in lb/ft^2 (W the sea-level weight). Integrated once at init with
``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10) from t = 0 at 300 kft, as in the
document, to the ground (h = 0, terminal event).

Why spherical: at 25,000 ft/s the centrifugal relief V^2/r is 0.93 g, so a flat Earth would
bend the path down about 2 deg more by the time of peak q'; at equal beta that steepening
raises the peak by 8 % and q' at 20-26 s by 26-41 % (further from every document point).
Earth rotation is left out because the document gives neither latitude nor azimuth.

Calibration and result (numbers checked by ``tests/plant_sim/test_entry_trajectory.py``)
---------------------------------------------------------------------------------------
beta is solved (Brent) so that the peak of q' is 76.5e3 lb/ft^2:

* beta = 1260.4 lb/ft^2 (39.2 slug/ft^2 as m / (C_D A)). The brief's "near 745" comes
  from the Allen-Eggers formula written without the 1/2 of q' = rho V^2 / 2; the complete
  form q_max = beta V_E^2 |sin gamma_E| / (2 e g0 H) with the local scale height at the
  peak (H = 20,880 ft, isothermal stratosphere) gives 73.8e3 lb/ft^2 for this beta
  (-3.6 %; gravity along the path and the non-exponential atmosphere account for the
  rest). beta = 745 lb/ft^2 gives a 45.1e3 lb/ft^2 peak.
* peak at t = 31.77 s (h = 37.7 kft, V = 15,290 ft/s), 1.23 s before the document's 33 s.
  The document itself reports a 1.0 s time-base error in the analog q' generator (Figure 23
  discussion), so a ~1 s offset is within what the source can resolve. The physics is the
  default; ``ballistic_profile(time_shift_s=...)`` moves the time origin for runs that
  must line up with the document's clock (``peak_align_shift_s()`` gives the 1.23 s that
  puts the peak on 33 s).
* ground at t = 47.41 s, V = 2,640 ft/s.
* integral of q' from 300 kft to the ground: 8.97e5 lb s/ft^2, 10 % above the eq 20-22
  Gaussian's 8.14e5 (8.13e5 over the same 0-47.41 s window): the ballistic pulse is as wide
  at half height (9.86 s against the Gaussian's 9.99 s) but q' stays at several 1e3 lb/ft^2
  down to the ground.

Residuals (model - document) / document:

=========================  ==========  ===========  ===========  ====================
document point             t (s)       q' doc       q' model     rel. residual
=========================  ==========  ===========  ===========  ====================
Example 1                  20.0        2.65e3       2.78e3       +5.1 %
Example 2                  25.5        17.0e3       22.26e3      +30.9 %
eq 20 second point         26.0        19.56e3      26.37e3      +34.8 %
peak (eq 20)               33.0        76.5e3       70.38e3      -8.0 % (peak 31.77 s)
=========================  ==========  ===========  ===========  ====================

With the peak-aligned shift (+1.23 s) they become -33.7 %, -15.4 %, -11.9 % and 0 %: the
6-DOF pulse rises later and more steeply than a point mass does (the real vehicle trims at
an angle of attack, so its drag and path differ from a constant-beta ballistic body).

Tables and lookup
-----------------
Profiles are sampled on a uniform 10 ms grid (``TABLE_DT_S``). Where q' is smooth the
linear interpolation error is at most dt^2/8 |q''| = 0.06 lb/ft^2 (|q''| <= 5e3 lb/ft^2/s^2
around the peak); the worst case is 6.4 lb/ft^2 (8e-5 of the peak) at t = 32.07 s, where the
vehicle crosses the tropopause (36,152 ft) and the USSA-1976 lapse-rate break puts a kink in
q'(t). A 1 ms table would buy nothing the plant can see and cost ten times the memory and
build time; 10 ms keeps ~4,700 samples per array. The plant's 1 ms tick
then interpolates between samples with ``at_tick(k)`` using only Python floats and tuples.

Public interface shared by every profile (:class:`QProfile`): ``at_tick(k)`` and
``at_time(t_s)`` -> (q' lb/ft^2, V ft/s), ``tick_dt_s``, ``duration_s`` (end of the profile
on its own clock, s), ``q_psf_peak`` and ``knot_times_s(t0, t1)`` (the times where q' is
sampled, used by :func:`q_integral`).
"""

import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from plant_sim.atmosphere import M_PER_FT, density_slug_ft3

#: Standard gravity, ft/s^2 (9.80665 m/s^2).
G0_FPS2 = 9.80665 / M_PER_FT
#: Mean Earth radius, ft (6,371 km).
EARTH_RADIUS_FT = 6_371_000.0 / M_PER_FT

#: Entry interface of the document's 6-DOF run: altitude (ft), speed (ft/s), path angle (deg).
ENTRY_ALTITUDE_FT = 300_000.0
ENTRY_SPEED_FPS = 25_000.0
ENTRY_GAMMA_DEG = -20.0

#: Document's peak dynamic pressure (lb/ft^2) and its time from 300 kft (s), eq 20.
DOC_Q_PEAK_PSF = 76.5e3
DOC_T_PEAK_S = 33.0
#: Exponent coefficient of the eq 20 Gaussian fit, 1/s^2.
DOC_GAUSS_A_PER_S2 = 0.0278

#: Sample spacing of every tabulated profile, s (see module docstring for why 10 ms).
TABLE_DT_S = 0.01
#: Default plant tick, s (1 kHz).
TICK_DT_S = 0.001


class DocumentPoint(NamedTuple):
    """One q' value the document prints, with its source (label), time (s) and q' (lb/ft^2)."""

    label: str
    t_s: float
    q_psf: float


#: The q' values the document gives in its text (Examples 1 and 2, eq 20's points).
DOC_POINTS = (
    DocumentPoint("Example 1", 20.0, 2.65e3),
    DocumentPoint("Example 2", 25.5, 17.0e3),
    DocumentPoint("eq 20 second point", 26.0, 19.56e3),
    DocumentPoint("peak (eq 20)", DOC_T_PEAK_S, DOC_Q_PEAK_PSF),
)


class QProfile(Protocol):
    """What the plant needs from a q'(t), V(t) source; times in s, q' in lb/ft^2, V in ft/s."""

    tick_dt_s: float
    duration_s: float
    q_psf_peak: float

    def at_tick(self, k: int) -> tuple[float, float]:
        """(q', V) at t = k * tick_dt_s."""

    def at_time(self, t_s: float) -> tuple[float, float]:
        """(q', V) at time t_s."""

    def knot_times_s(self, t0_s: float, t1_s: float) -> list[float]:
        """Increasing times from t0_s to t1_s (both included) between which q' is linear."""


@dataclass(frozen=True, eq=False)
class EntryProfile:
    """A tabulated q'(t), V(t) history on a uniform grid, with the trajectory that made it.

    Arrays (read-only numpy, one entry per sample, spacing ``table_dt_s`` s): ``t_s`` time
    on the profile's clock (s), ``h_ft`` altitude (ft), ``V_fps`` speed (ft/s), ``q_psf``
    dynamic pressure (lb/ft^2), ``gamma_rad`` flight path angle to the local horizontal
    (rad, negative down). ``beta_lb_ft2`` is the ballistic coefficient of the run,
    ``t_ground_s`` the time of ground impact on the profile's clock (s), ``tick_dt_s`` the
    plant tick that ``at_tick`` assumes (s). Outside [t_s[0], t_s[-1]] lookups hold the
    end values.
    """

    name: str
    beta_lb_ft2: float
    t_ground_s: float
    table_dt_s: float
    tick_dt_s: float
    t_s: np.ndarray
    h_ft: np.ndarray
    V_fps: np.ndarray
    q_psf: np.ndarray
    gamma_rad: np.ndarray
    q_psf_peak: float = field(init=False)
    t_peak_s: float = field(init=False)
    duration_s: float = field(init=False)
    _q: tuple = field(init=False, repr=False)
    _v: tuple = field(init=False, repr=False)
    _last: int = field(init=False, repr=False)
    _x_per_tick: float = field(init=False, repr=False)
    _x_per_s: float = field(init=False, repr=False)
    _x0: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Freeze the arrays, find the peak and build the pure-Python lookup tables."""
        for name in ("t_s", "h_ft", "V_fps", "q_psf", "gamma_rad"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        n = len(self.t_s)
        others = ("h_ft", "V_fps", "q_psf", "gamma_rad")
        if n < 2 or any(len(getattr(self, a)) != n for a in others):
            raise ValueError("profile arrays must share one length of at least 2")
        if not np.allclose(np.diff(self.t_s), self.table_dt_s, rtol=0.0, atol=1e-9):
            raise ValueError("t_s must be uniformly spaced by table_dt_s")
        i = int(np.argmax(self.q_psf))
        t_pk, q_pk = _parabolic_peak(self.t_s, self.q_psf, i)
        set_ = object.__setattr__
        set_(self, "q_psf_peak", q_pk)
        set_(self, "t_peak_s", t_pk)
        set_(self, "duration_s", float(self.t_s[-1]))
        set_(self, "_q", tuple(self.q_psf.tolist()))
        set_(self, "_v", tuple(self.V_fps.tolist()))
        set_(self, "_last", n - 1)
        set_(self, "_x_per_tick", self.tick_dt_s / self.table_dt_s)
        set_(self, "_x_per_s", 1.0 / self.table_dt_s)
        set_(self, "_x0", float(self.t_s[0]) / self.table_dt_s)

    def _lookup(self, x: float) -> tuple[float, float]:
        """(q', V) at fractional sample index x, linear between samples, held outside."""
        if x <= 0.0:
            return self._q[0], self._v[0]
        i = int(x)
        if i >= self._last:
            return self._q[-1], self._v[-1]
        f = x - i
        q = self._q
        v = self._v
        q0 = q[i]
        v0 = v[i]
        return q0 + f * (q[i + 1] - q0), v0 + f * (v[i + 1] - v0)

    def at_tick(self, k: int) -> tuple[float, float]:
        """(q' lb/ft^2, V ft/s) at plant tick k, i.e. at t = k * tick_dt_s."""
        return self._lookup(k * self._x_per_tick - self._x0)

    def at_time(self, t_s: float) -> tuple[float, float]:
        """(q' lb/ft^2, V ft/s) at time t_s (s) on the profile's clock."""
        return self._lookup(t_s * self._x_per_s - self._x0)

    def knot_times_s(self, t0_s: float, t1_s: float) -> list[float]:
        """t0_s, the sample times strictly between t0_s and t1_s, then t1_s (s)."""
        inner = self.t_s[(self.t_s > t0_s) & (self.t_s < t1_s)]
        return [t0_s, *inner.tolist(), t1_s]


@dataclass(frozen=True)
class ConstantProfile:
    """Constant q' (lb/ft^2) and V (ft/s) for ``duration_s`` seconds, for analysis runs.

    Any positive duration (``math.inf`` included) is accepted; ``tick_dt_s`` is the plant
    tick in s.
    """

    q_psf: float
    V_fps: float
    duration_s: float
    tick_dt_s: float = TICK_DT_S
    q_psf_peak: float = field(init=False)
    _qv: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Check the duration and prebuild the returned pair."""
        if not self.duration_s > 0.0:
            raise ValueError("duration_s must be positive")
        object.__setattr__(self, "q_psf_peak", float(self.q_psf))
        object.__setattr__(self, "_qv", (float(self.q_psf), float(self.V_fps)))

    def at_tick(self, k: int) -> tuple[float, float]:
        """(q' lb/ft^2, V ft/s); the same at every tick k."""
        return self._qv

    def at_time(self, t_s: float) -> tuple[float, float]:
        """(q' lb/ft^2, V ft/s); the same at every time t_s."""
        return self._qv

    def knot_times_s(self, t0_s: float, t1_s: float) -> list[float]:
        """Just the ends [t0_s, t1_s] (s): q' is constant in between."""
        return [t0_s, t1_s]


def _parabolic_peak(t: np.ndarray, q: np.ndarray, i: int) -> tuple[float, float]:
    """Vertex (t, q) of the parabola through samples i-1, i, i+1 (the sample itself at an end)."""
    if i == 0 or i == len(q) - 1:
        return float(t[i]), float(q[i])
    qm, q0, qp = float(q[i - 1]), float(q[i]), float(q[i + 1])
    curv = qm - 2.0 * q0 + qp
    if curv >= 0.0:
        return float(t[i]), q0
    s = 0.5 * (qm - qp) / curv
    dt = float(t[i + 1] - t[i])
    return float(t[i]) + s * dt, q0 - 0.25 * (qm - qp) * s


def dynamic_pressure_psf(h_ft: float, V_fps: float) -> float:
    """q' = rho V^2 / 2 in lb/ft^2 at altitude h_ft (ft, clamped at sea level), speed V_fps (ft/s).

    The clamp only matters for Runge-Kutta trial stages past the ground: the terminal event
    at h = 0 ends every run, so no output sample lies below sea level.
    """
    return 0.5 * density_slug_ft3(max(h_ft, 0.0)) * V_fps * V_fps


def _rhs(t: float, y: np.ndarray, drag_per_q: float) -> list[float]:
    """Derivatives of (h ft, V ft/s, gamma rad); drag_per_q = g0 / beta, ft/s^2 per lb/ft^2."""
    h, v, gam = y
    r = EARTH_RADIUS_FT + h
    g = G0_FPS2 * (EARTH_RADIUS_FT / r) ** 2
    sg = math.sin(gam)
    return [
        v * sg,
        -dynamic_pressure_psf(h, v) * drag_per_q - g * sg,
        -(g / v - v / r) * math.cos(gam),
    ]


def _ground(t: float, y: np.ndarray, drag_per_q: float) -> float:
    """Event function of solve_ivp: altitude in ft, zero at ground impact."""
    return y[0]


_ground.terminal = True
_ground.direction = -1


def _integrate(beta_lb_ft2: float, t_max_s: float = 600.0):
    """solve_ivp solution (dense) of the entry from 300 kft to the ground for ``beta_lb_ft2``.

    ``beta_lb_ft2 = math.inf`` switches drag off (used by the energy check).
    """
    y0 = [ENTRY_ALTITUDE_FT, ENTRY_SPEED_FPS, math.radians(ENTRY_GAMMA_DEG)]
    sol = solve_ivp(
        _rhs,
        (0.0, t_max_s),
        y0,
        method="DOP853",
        rtol=1e-10,
        atol=[1e-4, 1e-6, 1e-10],
        dense_output=True,
        events=_ground,
        args=(G0_FPS2 / beta_lb_ft2,),
    )
    if sol.status != 1:
        raise RuntimeError(f"entry did not reach the ground within {t_max_s} s: {sol.message}")
    return sol


def _sample(sol, table_dt_s: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(t_ground s, sample times s, states [h, V, gamma] x samples) on the uniform grid."""
    t_ground = float(sol.t_events[0][0])
    n = int(math.floor(t_ground / table_dt_s + 1e-9)) + 1
    t = np.arange(n) * table_dt_s
    return t_ground, t, sol.sol(t)


def _q_on_grid(y: np.ndarray) -> np.ndarray:
    """q' (lb/ft^2) at each sampled state."""
    return np.array([dynamic_pressure_psf(h, v) for h, v in zip(y[0].tolist(), y[1].tolist())])


def _peak_of_run(beta_lb_ft2: float) -> tuple[float, float]:
    """(peak q' lb/ft^2, its time s) of the ballistic entry with ``beta_lb_ft2``."""
    _, t, y = _sample(_integrate(beta_lb_ft2), TABLE_DT_S)
    q = _q_on_grid(y)
    t_pk, q_pk = _parabolic_peak(t, q, int(np.argmax(q)))
    return q_pk, t_pk


def allen_eggers_q_peak_psf(
    beta_lb_ft2: float, V_fps: float, gamma_rad: float, H_ft: float
) -> float:
    """Allen-Eggers peak dynamic pressure (lb/ft^2) of a ballistic entry, exponential atmosphere.

    q_max = beta V^2 |sin gamma| / (2 e g0 H), beta = W / (C_D A) in lb/ft^2, V the entry
    speed (ft/s), gamma the entry path angle (rad), H the density scale height (ft).
    Neglects gravity along the path and the curvature of the path.
    """
    return beta_lb_ft2 * V_fps**2 * abs(math.sin(gamma_rad)) / (2.0 * math.e * G0_FPS2 * H_ft)


@functools.lru_cache(maxsize=None)
def calibrated_beta_lb_ft2(q_peak_psf: float = DOC_Q_PEAK_PSF) -> float:
    """Ballistic coefficient W/(C_D A) in lb/ft^2 whose entry peaks at ``q_peak_psf`` (lb/ft^2).

    Brent's method on the full integration, bracketed around the Allen-Eggers estimate with
    a 20,000 ft scale height; the peak is matched to 1e-8 relative.
    """
    guess = q_peak_psf * 2.0 * math.e * G0_FPS2 * 20_000.0 / (
        ENTRY_SPEED_FPS**2 * abs(math.sin(math.radians(ENTRY_GAMMA_DEG)))
    )
    return brentq(
        lambda b: _peak_of_run(b)[0] / q_peak_psf - 1.0,
        0.7 * guess,
        1.5 * guess,
        rtol=1e-10,
        xtol=1e-9,
    )


@functools.lru_cache(maxsize=None)
def ballistic_profile(
    beta_lb_ft2: float | None = None,
    time_shift_s: float = 0.0,
    tick_dt_s: float = TICK_DT_S,
) -> EntryProfile:
    """Ballistic entry profile, 300 kft to the ground, on the 10 ms grid (cached per arguments).

    ``beta_lb_ft2`` defaults to :func:`calibrated_beta_lb_ft2` (peak q' = 76.5e3 lb/ft^2).
    ``time_shift_s`` (s) is added to every time: the vehicle is at 300 kft at
    t = time_shift_s, and before that the lookups hold the 300 kft values (q' = 1.6 lb/ft^2);
    0 keeps the document's origin (t = 0 at 300 kft). ``tick_dt_s`` is the plant tick (s).
    """
    beta = calibrated_beta_lb_ft2() if beta_lb_ft2 is None else float(beta_lb_ft2)
    t_ground, t, y = _sample(_integrate(beta), TABLE_DT_S)
    return EntryProfile(
        name=f"ballistic beta={beta:.1f} lb/ft^2, shift {time_shift_s:+.3f} s",
        beta_lb_ft2=beta,
        t_ground_s=t_ground + time_shift_s,
        table_dt_s=TABLE_DT_S,
        tick_dt_s=tick_dt_s,
        t_s=t + time_shift_s,
        h_ft=y[0],
        V_fps=y[1],
        q_psf=_q_on_grid(y),
        gamma_rad=y[2],
    )


def default_profile() -> EntryProfile:
    """The calibrated ballistic profile on the document's clock, 1 ms plant tick (cached)."""
    return ballistic_profile()


def peak_align_shift_s(profile: EntryProfile | None = None) -> float:
    """Time shift (s) that moves the peak of ``profile`` (default: the default one) onto 33 s."""
    p = default_profile() if profile is None else profile
    return DOC_T_PEAK_S - p.t_peak_s


def gaussian_fit_profile(ballistic: EntryProfile | None = None) -> EntryProfile:
    """Eq 20, q' = 76.5e3 exp(-0.0278 (t - 33)^2) lb/ft^2, on the grid of a ballistic run.

    V, h and gamma are those of ``ballistic`` (default: :func:`default_profile`); only q' is
    replaced, so h and gamma are not consistent with this q'. Good for the impulse integral
    of eqs 21-23, not for instantaneous q' (0.7e3 lb/ft^2 at 20 s against 2.65e3).
    """
    b = default_profile() if ballistic is None else ballistic
    q = DOC_Q_PEAK_PSF * np.exp(-DOC_GAUSS_A_PER_S2 * (b.t_s - DOC_T_PEAK_S) ** 2)
    return EntryProfile(
        name="eq 20 Gaussian fit, V from " + b.name,
        beta_lb_ft2=b.beta_lb_ft2,
        t_ground_s=b.t_ground_s,
        table_dt_s=b.table_dt_s,
        tick_dt_s=b.tick_dt_s,
        t_s=b.t_s,
        h_ft=b.h_ft,
        V_fps=b.V_fps,
        q_psf=q,
        gamma_rad=b.gamma_rad,
    )


def constant_profile(
    q_psf: float, V_fps: float, duration_s: float = math.inf, tick_dt_s: float = TICK_DT_S
) -> ConstantProfile:
    """Constant q' (lb/ft^2) and V (ft/s) lasting ``duration_s`` s (unbounded by default)."""
    return ConstantProfile(q_psf=q_psf, V_fps=V_fps, duration_s=duration_s, tick_dt_s=tick_dt_s)


def q_integral(profile: QProfile, t0_s: float, t1_s: float) -> float:
    """Trapezoid integral of q' over [t0_s, t1_s] (s), in lb s/ft^2, at the profile's own knots.

    For tabulated profiles this is the exact integral of the piecewise-linear q' the plant
    flies; eq 23's minimum impulse uses it over a run's own profile.
    """
    if t1_s < t0_s:
        raise ValueError("t1_s must not precede t0_s")
    ts = profile.knot_times_s(t0_s, t1_s)
    qs = [profile.at_time(t)[0] for t in ts]
    return sum(0.5 * (qs[j] + qs[j + 1]) * (ts[j + 1] - ts[j]) for j in range(len(ts) - 1))


class Residual(NamedTuple):
    """Model against one document point: q' (lb/ft^2) at the point's time and the relative error."""

    label: str
    t_s: float
    q_doc_psf: float
    q_model_psf: float
    rel_error: float


class DocumentResiduals(NamedTuple):
    """All comparisons with the document: the four q' points, and the peak's value and time."""

    points: tuple[Residual, ...]
    peak_q_rel_error: float
    peak_t_error_s: float


def document_residuals(profile: EntryProfile | None = None) -> DocumentResiduals:
    """Residuals of ``profile`` (default: :func:`default_profile`) against the document.

    Each point compares q' at the document's time; the peak entries compare the profile's
    own peak value (relative) and time (model minus 33 s).
    """
    p = default_profile() if profile is None else profile
    pts = []
    for d in DOC_POINTS:
        q = p.at_time(d.t_s)[0]
        pts.append(Residual(d.label, d.t_s, d.q_psf, q, q / d.q_psf - 1.0))
    return DocumentResiduals(
        tuple(pts), p.q_psf_peak / DOC_Q_PEAK_PSF - 1.0, p.t_peak_s - DOC_T_PEAK_S
    )
