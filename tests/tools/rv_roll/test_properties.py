"""Seed 000 limit-cycle and stability bounds, proved with hypothesis on the flying code.

Every run is the fixed-point flight law (``fsw.apps.rv_roll.switching``, gyro word in RATE_Q,
1/128 rad/s) against the bench plant (``plant_sim.rv_roll.model``, RK4 at the 1 ms tick), stepped as
the bench steps them (``tools.rv_roll.sim.run_closed_loop``), at constant q' except property 5.

Each property is a *check function* ``check_...(case, law_factory) -> list[str]`` returning
the violations it finds, so the same check runs on the flight law (must return []) and on a
deliberately broken law (must not): see the mutation tests at the end.

Tolerances, derived once here and used below (``lsb`` = 1/128 rad/s, ``dt`` = 1 ms):

* Switching levels. The gyro rounds to nearest, so ``p_meas >= pd`` fires once the truth
  p >= pd - lsb/2 and ``p_meas <= pc`` once p < pc + lsb/2: the band the loop sees is
  ``pd - pc - lsb``. The law samples once a tick, so p is past a level by up to one tick's
  travel ``|p'| dt`` when it acts. Hence a measured band of ``pd - pc - lsb + [0, s dt)``
  with s the sum of the rates at both ends.
* Pitch coupling 1 (the plant's ``theta sin(phi)`` lock-in term, ``RvRollParams
  .pitch_coupling``). With the pitch response settled (``roll_sim.pitch_settle_s``, 4 time
  constants, cycles before it are not measured), the term is a ripple on p of amplitude at
  most ``r = roll_sim.lockin_ripple_bound``: 0.13-1.49 rad/s over what the coupling-1
  strategies draw (measured over 10500 draws; they keep bands >= 4r), from a lock-in torque
  bounded by ``L_lock = roll_sim.lockin_torque_bound`` = 1.03-1.25 A. The ripple moves each
  switching instant by up to 2r of band (measured: 0.9 rad/s on a 3 rad/s band), so it is
  not tolerated but *taken out*: ``roll_sim.lockin_momentum`` is the part of p the lock-in
  term put there (exact against the uncoupled plant under the same valve sequence, 1e-9
  rad/s), and times, duty cycles and excursions are compared with the document over the
  lock-in free band (``roll_sim.phase_lockin``, ``overshoots(..., lockin_free=True)``). What
  remains of the term is its torque in one tick's travel, ``L_lock dt / Ix`` at each end
  (0.03-0.1 rad/s). Only the wrong-way firing boundaries (eqs 32, 54, 61) keep 2r: a firing
  is p itself reaching pa, ripple included. Coupling-1 strategies keep q' >= 40e3 lb/ft^2
  so the band stays clear of the roll resonances p = psi'/2, psi' (at q' = 20e3 p = psi'/2
  = 27 rad/s and the duty cycle moves by 13 %: excluded by domain, as the analysis itself
  excludes p near psi').
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from fsw.apps.rv_roll.switching import RATE_Q, RollSwitchingConfig, RollSwitchingLaw
from plant_sim.rv_roll.entry_trajectory import default_profile
from plant_sim.rv_roll.model import RvRollParams
from tools.rv_roll import analysis as ra
from tools.rv_roll import sim as rs

LSB = RATE_Q.lsb          # gyro and law quantum, rad/s
DT = 1e-3                 # bench tick, s
IX, RM = 0.225, 0.5       # Table I roll inertia (slug ft^2), nozzle arm (ft)
V_FPS = 20e3              # speed of the constant-q' runs (only the pitch damping uses it)
EPS = 1e-9                # float slack on exact identities


@dataclass(frozen=True)
class Case:
    """One constant-q' configuration: q' lb/ft^2, y0 ft, alpha_t rad, F0 lbf, tau s, the band
    (rad/s), the law's switching dead time (ticks), the plant's valve dead time (ticks) and
    the pitch coupling. Runs start at the opposing pair's switch-off level (pc for spin-up,
    alpha_t < 0; pb for roll reversal), thrusters off: the start of an off phase."""

    q: float
    y0: float
    alpha: float
    f0: float
    tau: float = 0.0
    pa: float = 8.0
    pb: float = 13.0
    pc: float = 20.0
    pd: float = 25.0
    dead_ticks: int = 0
    valve_dead_ticks: int = 0
    coupling: float = 0.0

    @property
    def a(self) -> float:
        """Eq 12 magnitude A = |N_th y0 alpha_t| [lb ft]."""
        return ra.aero_roll_torque(ra.normal_force_slope(1.433, 0.852, self.q), self.y0,
                                   self.alpha)

    @property
    def l0(self) -> float:
        """Control torque 2 rm F0 [lb ft]."""
        return 2.0 * RM * self.f0

    @property
    def band(self) -> float:
        """Width of the opposing pair's hysteresis [rad/s] (pd - pc, mirrored pb - pa)."""
        return self.pd - self.pc if self.alpha < 0 else self.pb - self.pa

    @property
    def margin_band(self) -> float:
        """Room from the switch-off level to the wrong-way switch [rad/s] (pc - pa, or
        mirrored pd - pb): the left-hand sides of eqs 32 and 54."""
        return self.pc - self.pa if self.alpha < 0 else self.pd - self.pb

    def params(self) -> RvRollParams:
        return RvRollParams(y0_ft=self.y0, alpha_t_rad=self.alpha, F0_lbf=self.f0,
                            tau_s=self.tau, pitch_coupling=self.coupling,
                            p0_rad_s=self.pc if self.alpha < 0 else self.pb,
                            thruster_dead_ticks=self.valve_dead_ticks)

    def config(self) -> RollSwitchingConfig:
        return RollSwitchingConfig(self.pa, self.pb, self.pc, self.pd, self.dead_ticks)

    def t_settle(self) -> float:
        """Start of the measured window [s]: the pitch transient (coupling 1 only)."""
        return rs.pitch_settle_s(self.params(), self.q, V_FPS) if self.coupling else 0.0

    def ripple(self) -> float:
        """Lock-in ripple bound r [rad/s] over the band and its excursions (0 uncoupled)."""
        if not self.coupling:
            return 0.0
        return rs.lockin_ripple_bound(self.params(), self.q, self.pa - 5.0, self.pd + 5.0)

    def lock_torque(self) -> float:
        """Lock-in torque bound [lb ft] over the band and its excursions (0 uncoupled)."""
        if not self.coupling:
            return 0.0
        return rs.lockin_torque_bound(self.params(), self.q, self.pd + 5.0)

    def run(self, seconds: float, law_factory=RollSwitchingLaw) -> rs.ClosedLoopRun:
        return rs.run_closed_loop(self.params(), self.config(), max(1, round(seconds / DT)),
                                  q_psf=self.q, V_fps=V_FPS, law_factory=law_factory)


def cycle_seconds(c: Case) -> float:
    """One limit cycle [s]: eqs 27-28 over the band widened by the excursions past both
    levels (eqs 29-30 for the dead time, ``roll_sim.lag_rise`` and eq 53 for the lag), plus
    the dead time and the lag at each switching."""
    td = (c.dead_ticks + c.valve_dead_ticks) * DT
    wide = (c.band + (c.a + c.l0) * td / IX + rs.lag_rise(c.l0, c.a, c.tau, IX)
            + ra.overshoot_momentum(c.l0, c.a, c.tau) / IX)
    return (ra.time_off_hysteresis(IX, 0.0, wide, c.a)
            + ra.time_on_hysteresis(IX, 0.0, wide, c.l0, c.a) + 2.0 * (c.tau + td))


def run_length(c: Case, n_cycles: int) -> float:
    """Settling plus ``n_cycles`` cycles plus two for the start-up and the skipped one [s];
    with coupling 1 cycles 30 % longer (the ripple widens the band by up to 2r)."""
    return c.t_settle() + (n_cycles + 2) * cycle_seconds(c) * (1.3 if c.coupling else 1.0)


# ------------------------------------------------------------------------------------------
# Strategies: the document's assumptions (|alpha_t| small, A < 2 rm F0, p well below psi').
# ------------------------------------------------------------------------------------------

def eighths(lo: float, hi: float):
    """Band edges on a 1/8 rad/s grid: exactly representable in RATE_Q."""
    return st.integers(round(lo * 8), round(hi * 8)).map(lambda n: n / 8.0)


@st.composite
def cases(draw, coupling: float = 0.0, tau=st.just(0.0), ratio=st.floats(0.2, 0.8),
          dead=st.just(0), band=eighths(2.0, 6.0), gap=eighths(2.0, 12.0)):
    """A Case with A / (2 rm F0) = ``ratio`` (F0 follows), spin-up or roll reversal."""
    q = draw(st.floats(40e3 if coupling else 20e3, 76.5e3))
    y0 = draw(st.floats(0.003, 0.01))
    alpha = math.radians(draw(st.floats(0.5, 1.5))) * draw(st.sampled_from((-1, 1)))
    w_hi, w_mid, w_lo = draw(band), draw(gap), draw(band)
    pa = 8.0
    c = Case(q=q, y0=y0, alpha=alpha, f0=1.0, tau=draw(tau), pa=pa, pb=pa + w_lo,
             pc=pa + w_lo + w_mid, pd=pa + w_lo + w_mid + w_hi, dead_ticks=draw(dead),
             coupling=coupling)
    assume(c.a >= 2.0)                 # keeps a run to a few seconds (T1 <= 0.7 s)
    c = replace(c, f0=c.a / (draw(ratio) * 2.0 * RM))
    # With coupling 1 the lock-in ripple must stay well inside the band: with 2r near the
    # band a crossing can bounce back over the level and the document's cycle does not exist.
    assume(c.band >= 4.0 * c.ripple())
    return c


# ------------------------------------------------------------------------------------------
# Property 1: tau = 0, no dead time: eqs 27-28 and the torque balance
# ------------------------------------------------------------------------------------------

def check_times_and_duty(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eqs 27-28 per cycle and duty cycle A / L_u (torque balance) over whole cycles.

    Between two switchings the thrust and aero terms move p at the constant rate A/Ix (off)
    or (L_u - A)/Ix (on), so a measured time is exactly the band they covered over that
    rate. The band is the module docstring's; with coupling 1 the lock-in momentum gained
    over the phase (``roll_sim.phase_lockin``, exact) is taken out of it, so ``T_off A / Ix
    - (pd - pc - lock_off)`` lies in ``[-lsb, -lsb + s dt]`` in both couplings (s dt the
    tick's travel at both ends, ``(L_u + 2 L_lock) dt / Ix`` with the lock-in torque bound,
    0 uncoupled), likewise T_on with L_u - A and ``pd - pc + lock_on``. Over whole cycles
    ``Ix (dp - dL) = A T - L_u T_on_total`` with dp the spread of the switch-on samples (one
    tick's travel) and dL the lock-in momentum over the window, so the duty cycle is the
    torque balance with the lock-in term's mean torque ``Ix dL / T`` added to A, to within
    ``(A + L_lock) dt / (L_u T)``.
    """
    bad = []
    run = c.run(run_length(c, 4), law_factory)
    on, off = rs.on_off_times(run, 1, c.t_settle())
    if len(on) < 3:
        return [f"only {len(on)} regular cycles"]
    lock_on, lock_off = rs.phase_lockin(run, 1, c.t_settle())
    lock = c.lock_torque()
    s_dt = (c.l0 + 2.0 * lock) * DT / IX
    lo, hi = -LSB - EPS, -LSB + s_dt + EPS
    t1 = ra.time_off_hysteresis(IX, 0.0, c.band, c.a)             # eq 27
    t2 = ra.time_on_hysteresis(IX, 0.0, c.band, c.l0, c.a)        # eq 28
    for name, meas, t_eq, band, rate in (("T_off", off, t1, c.band - lock_off, c.a),
                                         ("T_on", on, t2, c.band + lock_on, c.l0 - c.a)):
        err = meas * rate / IX - band            # in rad/s of band
        if err.min() < lo or err.max() > hi:
            bad.append(f"{name} {meas.min():.4f}..{meas.max():.4f} s vs eq {t_eq:.4f} s "
                       f"(band error {err.min():+.4f}..{err.max():+.4f} not in "
                       f"[{lo:+.4f}, {hi:+.4f}] rad/s)")
    cs = rs.cycles(run, 1, c.t_settle())
    k0, k1 = cs[0].k_on, cs[-1].k_next
    span = (k1 - k0) * DT
    lm = rs.lockin_momentum(run)
    a_eff = c.a + run.aero_sign * IX * (lm[k1] - lm[k0]) / span    # A + mean lock-in torque
    duty = rs.duty_cycle(run, 1, c.t_settle())
    tol = (c.a + lock) * DT / (c.l0 * span) + EPS
    if abs(duty - a_eff / c.l0) > tol:
        bad.append(f"duty {duty:.5f} vs (A + lock-in mean) / L_u {a_eff / c.l0:.5f} "
                   f"(tolerance {tol:.5f})")
    return bad


FIG_RUN = Case(q=60e3, y0=0.005, alpha=-math.radians(1.0), f0=10.0)   # Figure 18's point


@given(cases())
@example(FIG_RUN)
@example(replace(FIG_RUN, alpha=math.radians(1.0)))            # roll reversal, mirrored
def test_p1_eqs_27_28_and_torque_balance_uncoupled(c):
    assert check_times_and_duty(c) == []


@given(cases(coupling=1.0))
@example(replace(FIG_RUN, coupling=1.0))
@example(Case(q=40000.0, y0=0.008263765980179551, alpha=-0.017453292519943295,   # hypothesis:
              f0=18.78321312776056, pa=8.0, pb=14.0, pc=16.0, pd=21.375,         # run too
              coupling=1.0))                                                     # short
def test_p1_eqs_27_28_and_torque_balance_coupled(c):
    assert check_times_and_duty(c) == []


# ------------------------------------------------------------------------------------------
# Property 2: switching dead time: eqs 29-30 and the eq 32 boundary
# ------------------------------------------------------------------------------------------

def check_dead_time_excursions(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eq 29 overshoot past pd ``A T_sd / Ix`` and eq 30 undershoot below pc
    ``(L_u - A) T_sd / Ix`` per cycle (only for runs eq 32 calls stable).

    The law decides at the first sample past the (lsb/2-shifted) level and the valve follows
    T_sd = n ticks later, during which the thrust and aero terms move p at a constant rate:
    so measured minus predicted is in ``[-lsb/2, -lsb/2 + |p'| dt]``. With coupling 1 the
    excursion is measured lock-in free (``roll_sim.overshoots(..., lockin_free=True)``: p
    less the lock-in momentum gained since the decision, exact), so the only trace of the
    term left is its torque bound in the tick's travel |p'| dt.
    """
    run = c.run(run_length(c, 3), law_factory)
    tsd = c.dead_ticks * DT
    free = bool(c.coupling)
    bad = []
    for name, meas, pred, rate in (
            ("overshoot", rs.overshoots(run, 1, c.t_settle(), free),
             ra.dead_time_rise(c.a, tsd, IX), c.a),                       # eq 29
            ("undershoot", rs.undershoots(run, 1, c.t_settle(), free),
             ra.dead_time_drop(c.l0, c.a, tsd, IX), c.l0 - c.a)):           # eq 30
        if len(meas) < 2:
            return [f"only {len(meas)} regular cycles"]
        err = meas - pred
        lo = -LSB / 2 - EPS
        hi = -LSB / 2 + (rate + c.lock_torque()) * DT / IX + EPS
        if err.min() < lo or err.max() > hi:
            bad.append(f"{name} {meas.min():.4f}..{meas.max():.4f} vs eq {pred:.4f} rad/s "
                       f"(error {err.min():+.4f}..{err.max():+.4f} not in [{lo:+.4f}, {hi:+.4f}])")
    return bad


def eq32_margin(c: Case) -> float:
    """Signed distance to the eq 32 boundary [rad/s]: ``(L_u - A) T_sd / Ix - (pc - pa)``."""
    return ra.dead_time_drop(c.l0, c.a, c.dead_ticks * DT, IX) - c.margin_band


def eq32_resolution(c: Case) -> float:
    """How close to the eq 32 boundary a run can be decided [rad/s]: the switch-off sample is
    up to one tick's travel ``(L_u - A) dt / Ix`` past pc, plus lsb, plus 2r (coupling 1)."""
    return (c.l0 - c.a) * DT / IX + LSB + 2 * c.ripple()


def check_eq32_boundary(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eq 32: wrong-way firings happen iff ``(L_u - A) T_sd / Ix >= pc - pa``."""
    run = c.run(run_length(c, 3), law_factory)
    unstable = eq32_margin(c) >= 0
    n = rs.wrong_way_firings(run)
    if unstable != (n > 0):
        return [f"eq 32 says {'unstable' if unstable else 'stable'} (margin "
                f"{eq32_margin(c):+.3f} rad/s) but {n} wrong-way firings"]
    return []


DEAD_RUN = replace(FIG_RUN, dead_ticks=30)        # Example 6's T_sd = 0.03 s


@given(cases(dead=st.integers(5, 60)))
@example(DEAD_RUN)
def test_p2_eqs_29_30_dead_time_excursions_uncoupled(c):
    assume(eq32_margin(c) < -eq32_resolution(c))
    assert check_dead_time_excursions(c) == []


@given(cases(coupling=1.0, dead=st.integers(5, 60)))
@example(replace(DEAD_RUN, coupling=1.0))
def test_p2_eqs_29_30_dead_time_excursions_coupled(c):
    assume(eq32_margin(c) < -eq32_resolution(c))
    assert check_dead_time_excursions(c) == []


# Bigger torques and dead times reach the boundary: ratio A / L_u down to 0.05.
BOUNDARY_CASES = dict(ratio=st.floats(0.05, 0.5), dead=st.integers(10, 120),
                      gap=eighths(1.0, 6.0))


@given(cases(**BOUNDARY_CASES))
@example(replace(FIG_RUN, f0=120.0, dead_ticks=30))     # past Example 7's L_u >= 97.5
@example(replace(FIG_RUN, f0=50.0, dead_ticks=30))
def test_p2_eq32_boundary_separates_wrong_way_firings_uncoupled(c):
    # margin: 2x the resolution of eq32_resolution (the tick and lsb), see its docstring
    assume(abs(eq32_margin(c)) > 2 * eq32_resolution(c))
    assert check_eq32_boundary(c) == []


@given(cases(coupling=1.0, **BOUNDARY_CASES))
def test_p2_eq32_boundary_separates_wrong_way_firings_coupled(c):
    assume(abs(eq32_margin(c)) > 2 * eq32_resolution(c))
    assert check_eq32_boundary(c) == []


# ------------------------------------------------------------------------------------------
# Property 3: thruster lag: eq 41 on its domain, the eq 54 and eq 61 boundaries
# ------------------------------------------------------------------------------------------

def eq41_epsilon(c: Case, band=None):
    """Relative error bound of eq 41 [-]: eq 40 exactly is ``T = T41 + tau l0 (1 -
    exp(-T/tau)) / (l0 - A)``, so ``0 <= T / T41 - 1 <= tau l0 / (Ix band)``, band
    ``pd - pc`` unless given (rad/s, a float or an array of per-cycle bands)."""
    return c.tau * c.l0 / (IX * (c.band if band is None else band))


def switch_time_slack(c: Case) -> float:
    """Timing slack of a measured on time against eq 40 [s]. The on phase starts at the
    first sample past pd - lsb/2, up to one tick's travel ``A dt / Ix`` beyond it, and ends at
    the first sample after p falls past pc + lsb/2 (up to one tick late). T40 is taken over
    the lock-in free band (the band the thrust and aero terms covered), so band errors turn
    into time at the free rate at pc, ``net = 2 rm |F_c| - A``: the start sample's travel
    ``(A + L_lock) dt / Ix`` and the lock-in part of the last tick's travel ``L_lock dt / Ix``
    (``L_lock`` the lock-in torque bound, 0 uncoupled) give ``T - T40`` in ``[-lsb Ix/net,
    dt (1 + (A + 2 L_lock)/net)]``. The residual thrust of the previous decay, ``|f_res| =
    |F_c| exp(-T_off/tau)``, shortens the on phase by up to ``2 rm |f_res| tau / net``."""
    t_on = ra.on_time_lag_exact(IX, 0.0, c.band, c.l0, c.a, c.tau)
    fc = abs(ra.thrust_at_switch_off_exact(c.f0, t_on, c.tau))
    lock = c.lock_torque()
    net = 2 * RM * fc - c.a
    t_off = ra.off_time_lag_exact(IX, 0.0, c.band, 2 * RM * fc, c.a, c.tau)
    f_res = fc * math.exp(-t_off / c.tau)
    return DT * (1 + (c.a + 2 * lock) / net) + LSB * IX / net + 2 * RM * f_res * c.tau / net


def measured_on_times(c: Case, law_factory) -> tuple[np.ndarray, np.ndarray]:
    """(on times s, the band rad/s the thrust and aero terms covered in each) per regular
    cycle: ``pd - pc`` plus the lock-in momentum of the phase (``roll_sim.phase_lockin``,
    exact; 0 uncoupled), so eqs 40-41 apply to it in both couplings."""
    run = c.run(run_length(c, 3), law_factory)
    on, _ = rs.on_off_times(run, 1, c.t_settle())
    lock_on, _ = rs.phase_lockin(run, 1, c.t_settle())
    return on, c.band + lock_on


def check_on_time_eq41(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eq 41 on its domain: measured ``T_on / T41 - 1`` in ``[-slack, eps41 + slack]``, T41
    over the lock-in free band of each cycle (:func:`measured_on_times`)."""
    on, band = measured_on_times(c, law_factory)
    if len(on) < 2:
        return [f"only {len(on)} regular cycles"]
    t41 = np.array([ra.on_time_lag(IX, 0.0, b, c.l0, c.a) for b in band])       # eq 41
    slack = switch_time_slack(c)
    rel = on / t41 - 1
    lo, hi = -slack / t41, eq41_epsilon(c, band) + slack / t41
    if np.any(rel < lo) or np.any(rel > hi):
        return [f"T_on {on.min():.4f}..{on.max():.4f} s vs eq 41 {t41.min():.4f} s: relative "
                f"{rel.min():+.4f}..{rel.max():+.4f} not in [{lo.max():+.4f}, {hi.min():+.4f}]"]
    return []


def check_on_time_eq40(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eq 40 solved exactly (``roll_analysis.on_time_lag_exact``): the tight check beside
    eq 41's domain check, ``|T_on - T40| <= switch_time_slack`` (the timing slack only),
    T40 over the lock-in free band of each cycle."""
    on, band = measured_on_times(c, law_factory)
    if len(on) < 2:
        return [f"only {len(on)} regular cycles"]
    t40 = np.array([ra.on_time_lag_exact(IX, 0.0, b, c.l0, c.a, c.tau) for b in band])
    slack = switch_time_slack(c) + EPS
    err = on - t40
    if np.any(np.abs(err) > slack):
        return [f"T_on {on.min():.4f}..{on.max():.4f} s vs eq 40 {t40.min():.4f}.."
                f"{t40.max():.4f} s: error {err.min():+.5f}..{err.max():+.5f} s beyond "
                f"+-{slack:.5f} s"]
    return []


LAG_RUN = replace(FIG_RUN, tau=0.05)          # Figure 18: eq 41 gives 0.31 s


@st.composite
def lag_cases(draw, coupling: float = 0.0):
    """Cases inside eq 41's domain by construction: tau = eps41 Ix (pd - pc) / l0, and
    tau >= 5 ticks (the plant's RK4 needs dt / tau well inside its stability limit 2.8)."""
    c = draw(cases(coupling=coupling, ratio=st.floats(0.4, 0.8), band=eighths(3.0, 6.0)))
    c = replace(c, tau=draw(st.floats(0.03, 0.15)) * IX * c.band / c.l0)
    assume(c.tau >= 5 * DT)
    return c


def in_eq41_domain(c: Case) -> bool:
    """Eq 41's domain, stated: eps41 = tau l0 / (Ix (pd - pc)) <= 0.15 (eq 41 within 15 %),
    and the off phase long enough for the thrust to decay (T_off >= 3 tau)."""
    t_off = ra.off_time_lag(IX, 0.0, c.band, c.l0, c.a, c.tau)
    return eq41_epsilon(c) <= 0.15 and t_off >= 3 * c.tau


@given(lag_cases())
@example(replace(LAG_RUN, tau=0.01, f0=20.0, pd=26.0))   # eps41 = 0.107
# found by hypothesis: net torque at pc only A/3, so the pd-end tick costs 3 ticks at pc
@example(Case(q=75721.0, y0=0.0078125, alpha=-0.017453292519943295, f0=16.80769894500024,
              tau=0.005020020900903803, pa=8.0, pb=11.0, pc=13.0, pd=16.0))
def test_p3_eq41_on_time_uncoupled(c):
    assume(in_eq41_domain(c))
    assert check_on_time_eq41(c) == []
    assert check_on_time_eq40(c) == []


@given(lag_cases(coupling=1.0))
def test_p3_eq41_on_time_coupled(c):
    assume(in_eq41_domain(c))
    assert check_on_time_eq41(c) == []
    assert check_on_time_eq40(c) == []


def eq54_margin(c: Case) -> float:
    """Signed distance to the eq 53-55 boundary [lb ft s], ``rhs - Ix (pc - pa)`` with the
    rhs of eq 53 at the exact switch-off thrust (eqs 45-46, ``limit_cycle_rhs_exact`` of the
    calculator; eq 54's linearised form is the same for Tc << tau): > 0 predicts wrong-way
    firings. Dead time T_D > 0: eq 61, ``overshoot_momentum(l0) - (Ix (pc - pa) - l0 T_D)``."""
    td = (c.dead_ticks + c.valve_dead_ticks) * DT
    if td:
        return (ra.dead_time_limit_cycle_rhs(c.l0, c.a, c.tau)
                - ra.dead_time_limit_cycle_lhs(IX, 0.0, c.margin_band, c.l0, td))
    t_on = ra.on_time_lag_exact(IX, 0.0, c.band, c.l0, c.a, c.tau)
    fc = ra.thrust_at_switch_off_exact(c.f0, t_on, c.tau)
    return ra.overshoot_momentum(2 * RM * abs(fc), c.a, c.tau) - ra.limit_cycle_lhs(
        IX, 0.0, c.margin_band)


def eq54_resolution(c: Case) -> float:
    """How close to the boundary a run decides [lb ft s]: 10 % of Ix (pc - pa) for the
    residual thrust and the one-tick late switch-off (which raises |F_c| by F0 dt / tau);
    Ix lsb; l0 dt; 2r Ix with coupling 1. With a dead time T_D: eq 60's neglected
    aerodynamic torque A T_D, and eq 57's F_c = -F0: the valve has been open for at least
    the eq 40 on time t_on when the switch-off is decided, so the thrust falls short of F0 by
    at most ``F0 exp(-t_on/tau)`` over T_D and ``F0 exp(-(t_on + T_D)/tau)`` after it."""
    td = (c.dead_ticks + c.valve_dead_ticks) * DT
    t_on = ra.on_time_lag_exact(IX, 0.0, c.band, c.l0, c.a, c.tau)
    short = (c.a * td + c.l0 * td * math.exp(-t_on / c.tau)
             + c.l0 * c.tau * math.exp(-(t_on + td) / c.tau)) if td else 0.0
    return 0.1 * IX * c.margin_band + IX * LSB + short + c.l0 * DT + 2 * c.ripple() * IX


def check_eq54_boundary(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eqs 53-55 (61 with dead time): wrong-way firings iff the margin is positive."""
    run = c.run(run_length(c, 3), law_factory)
    predicted = eq54_margin(c) > 0
    n = rs.wrong_way_firings(run)
    if predicted != (n > 0):
        return [f"eq 54/61 margin {eq54_margin(c):+.3f} lb ft s predicts "
                f"{'wrong-way firings' if predicted else 'none'}, run has {n}"]
    return []


LC = dict(tau=st.floats(0.01, 0.1), ratio=st.floats(0.02, 0.4), gap=eighths(1.0, 8.0))
EX8_RUN = Case(q=60e3, y0=0.005, alpha=-math.radians(0.5), f0=100.0, tau=0.05)


@given(cases(**LC))
@example(replace(EX8_RUN, pa=15.0, pb=17.0))     # Example 8 / Fig 21, 5 rad/s: undesirable
@example(EX8_RUN)                                # analog band 12: exact F_c says no
def test_p3_eq54_boundary_uncoupled(c):
    assume(abs(eq54_margin(c)) > eq54_resolution(c))
    assert check_eq54_boundary(c) == []


@given(cases(coupling=1.0, **LC))
def test_p3_eq54_boundary_coupled(c):
    assume(abs(eq54_margin(c)) > eq54_resolution(c))
    assert check_eq54_boundary(c) == []


@st.composite
def dead_lag_cases(draw, coupling: float = 0.0):
    """Eq 61's domain by construction (eq 57: F_c ~= -F0 at the switch-off): tau at most a
    third of the on time eq 28 gives, and at least 5 ticks (RK4 on the thrust lag)."""
    c = draw(cases(coupling=coupling, dead=st.integers(5, 60), ratio=st.floats(0.05, 0.3),
                   band=eighths(4.0, 6.0), gap=eighths(0.5, 4.0)))
    t2 = ra.time_on_hysteresis(IX, 0.0, c.band, c.l0, c.a)
    assume(t2 / 3 >= 5 * DT)
    return replace(c, tau=draw(st.floats(5 * DT, t2 / 3)))


@given(dead_lag_cases())
@example(replace(EX8_RUN, tau=0.005, dead_ticks=20))     # T_D = 0.02 s
def test_p3_eq61_boundary_with_dead_time_uncoupled(c):
    t_on = ra.on_time_lag_exact(IX, 0.0, c.band, c.l0, c.a, c.tau)
    assume(t_on >= 3 * c.tau)                     # eq 57: F_c ~= -F0 at the switch-off
    assume(abs(eq54_margin(c)) > eq54_resolution(c))
    assert check_eq54_boundary(c) == []


@given(dead_lag_cases(coupling=1.0))
@example(replace(EX8_RUN, tau=0.005, dead_ticks=20, coupling=1.0))
def test_p3_eq61_boundary_with_dead_time_coupled(c):
    # The wrong-way firing is a crossing of pa by p itself, which carries the lock-in ripple
    # (up to r either way of the lock-in free motion): unlike the times and excursions above
    # it cannot be taken out, so eq54_resolution keeps 2 r Ix (as eqs 32 and 54 coupled).
    t_on = ra.on_time_lag_exact(IX, 0.0, c.band, c.l0, c.a, c.tau)
    assume(t_on >= 3 * c.tau)
    assume(abs(eq54_margin(c)) > eq54_resolution(c))
    assert check_eq54_boundary(c) == []


def eq54_printed_margin(c: Case) -> float:
    """Signed distance to the boundary of eq 54 as printed [lb ft s]: eq 53 with eqs 49-52
    (``roll_analysis.limit_cycle_rhs``, F_c linearised and A neglected in T_c, 2.708 for
    Example 8), less ``Ix (pc - pa)``; > 0 predicts the undesirable limit cycle."""
    eps = ra.lag_epsilon(c.tau, c.l0, IX, 0.0, c.band)                  # eq 55
    return ra.limit_cycle_rhs(eps, c.a, c.tau) - ra.limit_cycle_lhs(IX, 0.0, c.margin_band)


def in_eq49_domain(c: Case) -> bool:
    """Eq 49's domain: ``T_c < tau`` (eq 47's thrust still rising, eq 50's linearisation,
    the document's "T_c << tau") and eq 48, ``(2 tau A)^2 << eps`` (A negligible in eq 47),
    taken as ``<= 0.1 eps``: Example 8 itself sits at 0.091, where the document calls eq 48
    "verified". There, ``limit_cycle_rhs_exact - limit_cycle_rhs`` stayed below 0.96
    ``eq54_resolution`` over 4000 draws of ``cases(**LC)`` (beyond it, up to 3.1: eq 49
    under-estimates the on time and so may not be conservative at all)."""
    tc = ra.switch_time_large_thrust(IX, 0.0, c.band, c.l0, c.tau)       # eq 49
    eps = ra.lag_epsilon(c.tau, c.l0, IX, 0.0, c.band)
    return tc < c.tau and (2 * c.tau * c.a) ** 2 <= 0.1 * eps


def check_eq54_printed_conservative(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """Eq 54 as printed is conservative: where it predicts no undesirable limit cycle the
    bench has no wrong-way firing (the converse does not hold: Example 8). "Printed" is eq 54
    as eqs 49-52 give it (``limit_cycle_rhs``); the document's own number for it
    (``limit_cycle_rhs_doc``, 3.676 for Example 8) exceeds that by ``2 A tau ln(sqrt(eps) /
    (A tau)) > 0`` whenever eq 48 holds, so it is conservative a fortiori."""
    run = c.run(run_length(c, 3), law_factory)
    n = rs.wrong_way_firings(run)
    if eq54_printed_margin(c) < 0 and n:
        return [f"printed eq 54 margin {eq54_printed_margin(c):+.3f} lb ft s predicts none, "
                f"run has {n} wrong-way firings"]
    return []


@st.composite
def printed_cases(draw, coupling: float = 0.0):
    """Eq 49's domain by construction: the eq 48 ratio ``(2 tau A)^2 / eps`` drawn in
    [0.03, 0.1] fixes the control torque ``l0 = 4 tau A^2 / (ratio Ix (pd - pc))``; short
    lags and wide margins pc - pa, where the printed form can predict no undesirable cycle
    (l0 grows as tau A^2, and with it the overshoot of eq 53)."""
    c = draw(cases(coupling=coupling, gap=eighths(8.0, 14.0)))
    k = draw(st.floats(0.03, 0.1))
    # T_c < tau  <=>  tau > sqrt(k / 2) Ix (pd - pc) / A: raise a drawn tau that is below
    tau = max(draw(st.floats(0.01, 0.04)), 1.1 * math.sqrt(k / 2) * IX * c.band / c.a)
    l0 = 4 * tau * c.a ** 2 / (k * IX * c.band)
    return replace(c, tau=tau, f0=l0 / (2 * RM))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
@given(data=st.data())
def test_p3_printed_eq54_is_conservative(coupling, data):
    c = data.draw(printed_cases(coupling))
    assume(in_eq49_domain(c))
    # margin: twice eq54_resolution, the bench's resolution of the exact boundary plus up
    # to 0.96 of it for eq 49's own error in its domain (in_eq49_domain)
    assume(eq54_printed_margin(c) < -2 * eq54_resolution(c))
    assert check_eq54_printed_conservative(c) == []


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_example8_printed_form_undesirable_exact_form_and_bench_not(coupling):
    # Example 8 with the analog band (pc - pa = 12): the printed form says 2.7 < 2.708
    # (undesirable, by 0.3 %), the exact F_c of eqs 45-46 says 2.7 > 2.144, and the bench
    # fires no wrong-way thruster: the printed form errs on the safe side here.
    c = replace(EX8_RUN, coupling=coupling)
    out = ra.predict({"q_psf": c.q, "y0_ft": c.y0, "alpha_t_rad": c.alpha, "F0_lbf": c.f0,
                      "tau_s": c.tau})
    assert out["undesirable_limit_cycle"] is True and out["undesirable_limit_cycle_exact"] is False
    # eq 54 as evaluated by roll_analysis (2.708, its docstring), to its printed 3 digits;
    # the property's margin is the same number less Ix (pc - pa) = 0.225 * 12 = 2.7
    assert out["limit_cycle_rhs"] == pytest.approx(2.708, abs=5e-4)
    assert eq54_printed_margin(c) == pytest.approx(out["limit_cycle_rhs"] - 2.7, abs=1e-12)
    assert in_eq49_domain(c)
    assert rs.wrong_way_firings(c.run(run_length(c, 3))) == 0


# ------------------------------------------------------------------------------------------
# Property 4: L_u < A spins up; L_u > A stays bounded
# ------------------------------------------------------------------------------------------

def check_spin_up(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """L_u < A: with coupling 0, ``Ix p' = A_s + 2 rm f >= A - L_u`` (spin-up sign), so over
    T the roll rate gains at least ``(A - L_u) T / Ix`` (exact but for float rounding).
    Like property 5 this half holds for ANY command sequence (momentum conservation: no
    valve state gives more than L_u against A), so no mutated law can violate it; it proves
    the plant and the torque account, the bounded half (:func:`check_bounded`) the law.
    Coupling 1: measured from the end of the pitch transient, the lock-in torque's integral
    moves p by at most 2r more (p kept below psi' / 2 by the run length)."""
    t0 = c.t_settle()
    t = t0 + (c.band + 10.0) * IX / (c.a - c.l0)     # long enough for 10 rad/s past pd
    run = c.run(t, law_factory)
    k0 = round(t0 / DT)
    s = run.aero_sign
    gain = s * (run.p_end - run.p[k0])
    r = rs.lockin_ripple_bound(c.params(), c.q, run.p.min(), run.p.max()) if c.coupling else 0
    need = (c.a - c.l0) * (len(run.t) - k0) * DT / IX - 2 * r - 1e-6
    return [] if gain >= need else [f"gained {gain:.3f} rad/s, eq 12 torque balance needs "
                                    f">= {need:.3f}"]


def check_bounded(c: Case, law_factory=RollSwitchingLaw) -> list[str]:
    """L_u > A, away from the eq 54 boundary: p stays within [pc - fall, pd + rise] (spin-up;
    mirrored for roll reversal), ``rise = lag_rise + A dt / Ix + lsb/2`` past the switch-on
    level and ``fall = overshoot_momentum(l0, A, tau) / Ix + l0 dt / Ix + lsb/2`` (eq 53 with
    |F_c| <= F0) past the switch-off level, the lock-in torque bound in the tick's travel
    (0 uncoupled). Two checks: per regular cycle (at least 2), the excursions lock-in free
    (``roll_sim.overshoots/undershoots(..., lockin_free=True)``, exact) within exactly these
    bounds in both couplings; and p itself, over the whole run from the end of the pitch
    transient, within them + 2r (the lock-in ripple p really has; 0 uncoupled: the free
    pitch oscillation beats with phi at the slow rate p, outside the ripple bound's model,
    hence the settling)."""
    run = c.run(run_length(c, 3), law_factory)
    on_level, off_level = rs.switch_levels(run)
    s = run.aero_sign
    t0 = c.t_settle()
    p = run.p[round(t0 / DT):]                    # coupling 1: after the pitch transient
    lock = c.lock_torque()                        # the tick's travel carries it too
    rise = rs.lag_rise(c.l0, c.a, c.tau, IX) + (c.a + lock) * DT / IX + LSB / 2
    fall = (ra.overshoot_momentum(c.l0, c.a, c.tau) + (c.l0 + lock) * DT) / IX + LSB / 2
    r2 = 2 * c.ripple()
    free = bool(c.coupling)
    bad = []
    for name, meas, bound in (
            ("p went {:.3f} rad/s past the switch-on level", s * (p - on_level), rise + r2),
            ("p went {:.3f} rad/s past the switch-off level", -s * (p - off_level), fall + r2),
            ("lock-in free p went {:.3f} rad/s past the switch-on level",
             rs.overshoots(run, 1, t0, free), rise),
            ("lock-in free p went {:.3f} rad/s past the switch-off level",
             rs.undershoots(run, 1, t0, free), fall)):
        if len(meas) < 2:
            bad.append(f"only {len(meas)} regular cycles")
        elif meas.max() > bound:
            bad.append(name.format(meas.max()) + f" (bound {bound:.3f})")
    return bad


#: tau = 0 (thrust follows u) or at least 5 ticks (RK4 on f needs dt / tau << 2.8)
TAUS = st.one_of(st.just(0.0), st.floats(5 * DT, 0.1))
SPIN = dict(ratio=st.floats(1.2, 3.0), tau=TAUS)


@given(cases(**SPIN))
@example(replace(FIG_RUN, q=76.5e3, y0=0.01, f0=10.0, tau=0.05))   # Figure 24: A = 16.3 > 10
def test_p4_control_below_aero_torque_spins_up_uncoupled(c):
    assert check_spin_up(c) == []


@given(cases(coupling=1.0, **SPIN))
@example(Case(q=69524.0, y0=0.009765625, alpha=0.008726646259971648, f0=3.616912110284579,
              pa=8.0, pb=10.0, pc=12.0, pd=14.0, coupling=1.0))   # hypothesis: pitch transient
def test_p4_control_below_aero_torque_spins_up_coupled(c):
    # keep the spin-up below the half-coning-rate resonance, where lock-in can hold p
    assume(c.pd + 10.0 + 5.0 < 0.5 * rs.coning_rate(c.params(), c.q))
    assert check_spin_up(c) == []


BOUNDED = dict(ratio=st.floats(0.2, 0.8), tau=TAUS)


def away_from_eq54(c: Case) -> bool:
    return c.tau == 0 or eq54_margin(c) < -eq54_resolution(c)


@given(cases(**BOUNDED))
@example(LAG_RUN)
def test_p4_control_above_aero_torque_bounded_uncoupled(c):
    assume(away_from_eq54(c))
    assert check_bounded(c) == []


@given(cases(coupling=1.0, **BOUNDED))
@example(Case(q=40000.0, y0=0.0078125, alpha=-0.015271630954950384, f0=7.7689077412475855,
              tau=0.0625, pa=8.0, pb=12.375, pc=14.375, pd=17.5, coupling=1.0))  # campaign
@example(Case(q=40000.0, y0=0.0078125, alpha=-0.015271630954950384, f0=7.7689077412475855,
              tau=0.0625, pa=8.0, pb=12.5, pc=14.5, pd=17.75, coupling=1.0))    # transient
def test_p4_control_above_aero_torque_bounded_coupled(c):
    assume(away_from_eq54(c))
    assert check_bounded(c) == []


# ------------------------------------------------------------------------------------------
# Property 5: full reentry: total impulse >= eq 23 less what the band absorbs
# ------------------------------------------------------------------------------------------

def entry_run(y0: float, alpha: float, f0: float, coupling: float, law_factory=RollSwitchingLaw):
    """The default ballistic q'(t) from 300 kft to the ground (47.4 s, the whole profile:
    0.4 s of CPU at 8 us a tick), analog band, tau = 0.05 s, p0 = 18.8 rad/s."""
    prof = default_profile()
    prm = RvRollParams(y0_ft=y0, alpha_t_rad=alpha, F0_lbf=f0, pitch_coupling=coupling)
    return rs.run_closed_loop(prm, RollSwitchingConfig(), round(prof.duration_s / DT),
                              profile=prof, law_factory=law_factory)


def check_impulse_bound(run: rs.ClosedLoopRun, impulse_scale: float = 1.0) -> list[str]:
    """Eq 23 over the run's own q' (sum of q_k dt, exactly what the plant holds per step):
    ``I >= CN S y0 |alpha_t| / rm * int q' - Ix |p_end - p_0| / rm``. With coupling 0 this
    is exact (``Ix dp = int (A_s + 2 rm f)`` and ``int 2 |f| >= |int 2 f|``, RK4's weights
    being positive). Coupling 1 adds the lock-in torque: the bound drops by ``|int lockin| /
    rm``, taken from the run (sampled per tick, +2 % for that sampling) and itself required
    below 5 % of eq 23 (measured 1.6 %, 0.1 %, 1.9 % for Figures 22, 23, 25).
    ``impulse_scale`` lets the mutation test break the impulse account."""
    prm = run.params
    i_min = ra.impulse_min(prm.CN_theta_per_rad, prm.S_ft2, abs(prm.y0_ft), prm.alpha_t_rad,
                           prm.rm_ft, run.q_integral)                        # eq 23
    slack = IX * abs(run.p_end - run.p[0]) / prm.rm_ft
    lock = 1.02 * abs(float(np.sum(run.lockin)) * run.dt_s) / prm.rm_ft
    total = run.impulse_end * impulse_scale
    bad = []
    if lock > 0.05 * i_min:
        bad.append(f"lock-in impulse {lock:.1f} lbf s > 5 % of eq 23's {i_min:.1f}")
    if total < (i_min - slack - lock) * (1 - 1e-9):
        bad.append(f"impulse {total:.2f} lbf s < eq 23 {i_min:.2f} - band {slack:.2f} "
                   f"- lock-in {lock:.2f}")
    return bad


FIG22 = (0.002, -0.0087, 10.0)
FIG23 = (0.005, 0.0174, 10.0)


#: full reentries are 47 s of sim time: 2 drawn ones per coupling in the default profile
#: (plus the two figure examples), 30 in the campaign profile
N_ENTRY = 2 if os.environ.get("HIL_HYPOTHESIS_PROFILE", "default") == "default" else 30


@pytest.mark.parametrize("coupling", [0.0, 1.0])
@settings(max_examples=N_ENTRY)
@given(st.tuples(st.floats(0.002, 0.01), st.floats(0.005, 0.02).flatmap(
    lambda a: st.sampled_from((-a, a))), st.floats(5.0, 20.0)))
@example(FIG22)
@example(FIG23)
def test_p5_entry_impulse_at_least_eq23_less_band(coupling, case):
    run = entry_run(*case, coupling)
    assert check_impulse_bound(run) == []


# ------------------------------------------------------------------------------------------
# Mutation proof: the same checks on deliberately broken laws must find violations
# ------------------------------------------------------------------------------------------

class SwappedOffOnLaw(RollSwitchingLaw):
    """Mutant: the two switch-off levels pb and pc swapped in the threshold table (the CW
    pair now stays on down to pb)."""

    __slots__ = ()

    def __init__(self, config: RollSwitchingConfig) -> None:
        super().__init__(config)
        self.pb, self.pc = self.pc, self.pb


def doubled_dead_time(config: RollSwitchingConfig) -> RollSwitchingLaw:
    """Mutant: the delay line twice as long as configured."""
    return RollSwitchingLaw(replace(config, dead_ticks=2 * config.dead_ticks))


class NoHysteresisLaw(RollSwitchingLaw):
    """Mutant: no hysteresis on the wrong-way side, the CCW pair fires just below pc (pa
    raised to pc - 2 lsb), so the thrust overshoot of the lag reaches it."""

    __slots__ = ()

    def __init__(self, config: RollSwitchingConfig) -> None:
        super().__init__(config)
        self.pa = self.pc - 2
        self.pb = self.pc - 1


class InvertedValveLaw(RollSwitchingLaw):
    """Mutant: valve polarity wired backwards (u -> -u)."""

    __slots__ = ()

    def step(self, p_q7: int) -> int:
        return -super().step(p_q7)


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_mutant_thresholds_violate_property_1(coupling):
    c = replace(FIG_RUN, coupling=coupling)
    assert check_times_and_duty(c) == []
    assert check_times_and_duty(c, SwappedOffOnLaw)


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_mutant_doubled_dead_time_violates_property_2(coupling):
    c = replace(DEAD_RUN, coupling=coupling)
    assert check_dead_time_excursions(c) == []
    assert check_dead_time_excursions(c, doubled_dead_time)
    # and eq 32: a case 3.7 rad/s inside the stable side is unstable with the doubled line
    d = replace(FIG_RUN, f0=60.0, dead_ticks=35, coupling=coupling)
    assert eq32_margin(d) < -2 * eq32_resolution(d)
    assert check_eq32_boundary(d) == []
    assert check_eq32_boundary(d, doubled_dead_time)


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_mutants_violate_property_3(coupling):
    c = replace(LAG_RUN, tau=0.01, f0=20.0, pd=26.0, coupling=coupling)
    assert check_on_time_eq41(c) == []
    assert check_on_time_eq41(c, SwappedOffOnLaw)
    ex8 = replace(EX8_RUN, coupling=coupling)
    assert check_eq54_boundary(ex8) == []
    assert check_eq54_boundary(ex8, NoHysteresisLaw)


def shifted(level: str, n_lsb: int):
    """Mutant factory: threshold ``level`` ('pa'..'pd') of the flight law moved by ``n_lsb``
    gyro LSBs (64 LSB = 0.5 rad/s)."""
    def factory(config: RollSwitchingConfig) -> RollSwitchingLaw:
        law = RollSwitchingLaw(config)
        setattr(law, level, getattr(law, level) + n_lsb)
        return law
    return factory


def longer_dead_time(n: int):
    """Mutant factory: the delay line ``n`` ticks longer than configured."""
    return lambda config: RollSwitchingLaw(replace(config, dead_ticks=config.dead_ticks + n))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
@pytest.mark.parametrize("level, n_lsb", [("pd", 64), ("pd", -64), ("pc", 64), ("pc", -64)])
def test_half_rad_s_level_shifts_violate_property_1(coupling, level, n_lsb):
    # 0.5 rad/s on a 5 rad/s band: property 1's band tolerance is -lsb + (L_u + 2 L_lock) dt
    # / Ix wide (0.04 rad/s uncoupled, 0.10 coupled at Figure 18's point), so 0.5 is 5x out
    c = replace(FIG_RUN, coupling=coupling)
    assert check_times_and_duty(c) == []
    assert check_times_and_duty(c, shifted(level, n_lsb))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_lowered_switch_off_violates_property_4(coupling):
    # pc 0.5 rad/s low: p falls 0.5 rad/s further past the configured pc than eq 53 allows
    c = replace(LAG_RUN, coupling=coupling)
    assert check_bounded(c, shifted("pc", -64))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_five_ticks_more_dead_time_violates_property_2(coupling):
    # 5 ticks at Example 6's T_sd = 30 ticks: eq 29's rise grows by A 5 dt / Ix = 0.14 rad/s
    # against a tolerance of (A + L_lock) dt / Ix (0.03 uncoupled, 0.06 coupled)
    c = replace(DEAD_RUN, coupling=coupling)
    assert check_dead_time_excursions(c) == []
    assert check_dead_time_excursions(c, longer_dead_time(5))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_raised_switch_off_violates_eq40_on_time(coupling):
    # pc + 64 LSB shortens the band 5 -> 4.5 rad/s (10 %) at eq 41's example: eq 41's own
    # eps41 slack may hide it, the exact eq 40 with only the timing slack must not
    c = replace(LAG_RUN, tau=0.01, f0=20.0, pd=26.0, coupling=coupling)
    assert check_on_time_eq40(c) == []
    assert check_on_time_eq40(c, shifted("pc", 64))


@pytest.mark.parametrize("coupling", [0.0, 1.0])
def test_mutant_inverted_valve_violates_property_4(coupling):
    c = replace(LAG_RUN, coupling=coupling)
    assert check_bounded(c) == []
    assert check_bounded(c, InvertedValveLaw)


def test_broken_impulse_account_violates_property_5():
    # Eq 23's bound holds for ANY command sequence (it is momentum conservation), so no
    # mutated law can break it; what can break is the impulse account. Counting one nozzle
    # of the pair instead of two (impulse halved) must be caught.
    run = entry_run(*FIG22, 0.0)
    assert check_impulse_bound(run) == []
    assert check_impulse_bound(run, impulse_scale=0.5)
    assert check_impulse_bound(entry_run(*FIG22, 0.0, law_factory=InvertedValveLaw)) == []


@pytest.mark.parametrize("strategy, margin, resolution", [
    (cases(**BOUNDARY_CASES), eq32_margin, lambda c: 2 * eq32_resolution(c)),
    (cases(coupling=1.0, **BOUNDARY_CASES), eq32_margin, lambda c: 2 * eq32_resolution(c)),
    (cases(**LC), eq54_margin, eq54_resolution),
    (cases(coupling=1.0, **LC), eq54_margin, eq54_resolution),
    (dead_lag_cases(), eq54_margin, eq54_resolution),
    (dead_lag_cases(coupling=1.0), eq54_margin, eq54_resolution),
], ids=["eq32", "eq32-coupled", "eq54", "eq54-coupled", "eq61", "eq61-coupled"])
def test_boundary_strategies_reach_both_sides(strategy, margin, resolution):
    # A boundary property is only a proof if its strategy draws cases on both sides of the
    # boundary, beyond the margin (no simulation here: the predictions alone).
    from hypothesis import HealthCheck, find
    from hypothesis import settings as hs
    quick = hs(max_examples=2000, database=None, suppress_health_check=list(HealthCheck))
    for side in (+1, -1):
        c = find(strategy, lambda c: side * margin(c) > resolution(c), settings=quick)
        assert side * margin(c) > 0
