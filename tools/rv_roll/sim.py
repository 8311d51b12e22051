"""In-process closed loop of seed 000's roll control, for the property tests and analysis runs.

Runs THE flight law (:class:`fsw.apps.rv_roll.switching.RollSwitchingLaw`, fixed point, input in
``RATE_Q``) against THE bench plant (:class:`plant_sim.rv_roll.model.RvRollPlant`), tick for tick
in the order the bench uses (``plant_sim/rv_roll_io.py`` with ``plant_sim/node.py`` in
lockstep): at tick k the gyro is sampled (``measure``), the law steps on that word, and the
plant integrates from t_k to t_k+1 with that command (``step(u, q', V)``, q' and V of tick k).
No bus, no processes: the same numbers as a lockstep run without frame faults.

Units are the document's: s, rad/s, lbf, lbf s, lb/ft^2, ft/s. Arrays hold one entry per tick,
sampled at t_k *before* the step of tick k (as the bench's ``timeseries.csv``), except
``u_applied`` which is the valve state at the nozzle *during* step k (after the thruster dead
time; the bench's csv logs the previous step's).

The helpers measure what the document's equations predict: cycle times (eqs 27-28, 40-44),
duty cycle (torque balance), overshoot beyond the switch-on level and undershoot below the
switch-off level (eqs 29-30, 53), and wrong-way firings (a pair firing in the direction of the
aerodynamic torque, the undesirable limit cycles of eqs 31-32, 54, 61).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from fsw.apps.rv_roll.switching import RATE_Q, RollSwitchingConfig, RollSwitchingLaw
from plant_sim.rv_roll.entry_trajectory import TICK_DT_S, ConstantProfile, QProfile
from plant_sim.rv_roll.model import RvRollParams, RvRollPlant


class SwitchingLaw(Protocol):
    """What the loop needs of a law: ``step(p_q7) -> u`` with u in {-1, 0, +1}."""

    def step(self, p_q7: int) -> int: ...


LawFactory = Callable[[RollSwitchingConfig], SwitchingLaw]


@dataclass(frozen=True, eq=False)
class ClosedLoopRun:
    """One closed-loop run (see the module docstring for the sampling convention).

    ``t`` s, ``p`` truth roll rate rad/s, ``p_meas`` gyro output rad/s, ``u_cmd`` law output,
    ``u_applied`` valve state at the nozzle, ``f`` thrust per nozzle lbf, ``q`` q' lb/ft^2,
    ``theta`` pitch rad, ``phi`` roll angle from the coning plane rad, ``lockin`` the lock-in
    torque ``-c N_th y0 theta sin(phi)`` lb ft, ``impulse`` total impulse lbf s, all at t_k;
    ``switches`` the ticks k >= 1 where ``u_cmd[k] != u_cmd[k-1]``; ``p_end``, ``f_end``,
    ``impulse_end`` the state after the last step; ``q_integral`` = sum of q_k dt (lb s/ft^2),
    the integral of q' exactly as the plant holds it over each step.
    """

    params: RvRollParams
    config: RollSwitchingConfig
    dt_s: float
    t: np.ndarray
    p: np.ndarray
    p_meas: np.ndarray
    u_cmd: np.ndarray
    u_applied: np.ndarray
    f: np.ndarray
    q: np.ndarray
    theta: np.ndarray
    phi: np.ndarray
    lockin: np.ndarray
    impulse: np.ndarray
    switches: np.ndarray
    p_end: float
    f_end: float
    impulse_end: float
    q_integral: float

    @property
    def aero_sign(self) -> int:
        """Sign of the steady aerodynamic roll torque -N_th y0 alpha_t (eq 12): +1 spin-up."""
        return int(np.sign(-self.params.y0_ft * self.params.alpha_t_rad))

    @property
    def on_command(self) -> int:
        """The valve command that opposes the aerodynamic torque (-1 for spin-up)."""
        return -self.aero_sign


def run_closed_loop(params: RvRollParams, config: RollSwitchingConfig, n_ticks: int, *,
                    q_psf: float | None = None, V_fps: float = 20e3,
                    profile: QProfile | None = None, start_tick: int = 0,
                    law_factory: LawFactory = RollSwitchingLaw,
                    dt_s: float = TICK_DT_S) -> ClosedLoopRun:
    """Run ``n_ticks`` ticks of law + plant; q' from ``q_psf`` (constant, lb/ft^2, with speed
    ``V_fps`` ft/s) or from ``profile`` starting at its tick ``start_tick``.

    ``law_factory(config)`` builds the law (default: the flight law); the property tests pass
    deliberately broken laws through it. Raises ValueError when the gyro word is not the law's
    ``RATE_Q`` or when neither (or both) of ``q_psf`` and ``profile`` are given.
    """
    if params.sensor_lsb_rad_s != RATE_Q.lsb:
        raise ValueError(f"gyro LSB {params.sensor_lsb_rad_s} differs from the law's {RATE_Q.lsb}")
    if (q_psf is None) == (profile is None):
        raise ValueError("give q_psf or profile")
    if profile is None:
        profile = ConstantProfile(float(q_psf), V_fps, math.inf, dt_s)
    plant = RvRollPlant(params, dt_s)
    law = law_factory(config)
    lsb = RATE_Q.lsb
    cols = [[] for _ in range(10)]
    p_, pm_, uc_, ua_, f_, q_, th_, ph_, imp_ = cols[:9]
    q_sum = 0.0
    for k in range(start_tick, start_tick + n_ticks):
        q, v = profile.at_tick(k)
        p_.append(plant.p)
        f_.append(plant.f)
        th_.append(plant.theta)
        ph_.append(plant.phi)
        imp_.append(plant.impulse)
        q_.append(q)
        word = plant.measure()
        u = law.step(word)
        pm_.append(word * lsb)
        uc_.append(u)
        plant.step(u, q, v)
        ua_.append(plant.u_applied)
        q_sum += q * dt_s
    u_cmd = np.array(uc_, dtype=int)
    theta, phi, q_arr = np.array(th_), np.array(ph_), np.array(q_)
    n_y0 = params.CN_theta_per_rad * params.S_ft2 * q_arr * params.y0_ft
    return ClosedLoopRun(
        params=params, config=config, dt_s=dt_s,
        t=(start_tick + np.arange(n_ticks)) * dt_s, p=np.array(p_), p_meas=np.array(pm_),
        u_cmd=u_cmd, u_applied=np.array(ua_, dtype=int), f=np.array(f_), q=q_arr,
        theta=theta, phi=phi, lockin=-params.pitch_coupling * n_y0 * theta * np.sin(phi),
        impulse=np.array(imp_), switches=np.flatnonzero(np.diff(u_cmd)) + 1,
        p_end=plant.p, f_end=plant.f, impulse_end=plant.impulse, q_integral=q_sum)


@dataclass(frozen=True)
class Cycle:
    """One regular limit cycle, as tick indices: the pair opposing the aero torque comes on
    at ``k_on``, goes off at ``k_off`` and comes on again at ``k_next`` (law output ``u_cmd``)."""

    k_on: int
    k_off: int
    k_next: int


def cycles(run: ClosedLoopRun, skip: int = 1, t_min_s: float = 0.0) -> list[Cycle]:
    """The regular cycles of ``run`` (0 -> on -> 0 -> on, no other command between) that
    start at or after ``t_min_s`` (s, on the run's clock), less the first ``skip`` of those
    (the start-up transient). Empty when the aero torque is 0."""
    on = run.on_command
    if on == 0:
        return []
    sw = run.switches
    u = run.u_cmd
    out = []
    for i in range(len(sw) - 2):
        a, b, c = sw[i], sw[i + 1], sw[i + 2]
        if u[a] == on and u[b] == 0 and u[c] == on and u[a - 1] == 0 and run.t[a] >= t_min_s:
            out.append(Cycle(int(a), int(b), int(c)))
    return out[skip:]


def on_off_times(run: ClosedLoopRun, skip: int = 1,
                 t_min_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(on times, off times) in s of each regular cycle, command to command (eqs 27-28,
    40-44 as measured at the valve command)."""
    cs = cycles(run, skip, t_min_s)
    dt = run.dt_s
    return (np.array([(c.k_off - c.k_on) * dt for c in cs]),
            np.array([(c.k_next - c.k_off) * dt for c in cs]))


def duty_cycle(run: ClosedLoopRun, skip: int = 1, t_min_s: float = 0.0) -> float:
    """Fraction of time the opposing pair is commanded on over a whole number of regular
    cycles (first ``k_on`` after the skipped ones to the last ``k_next``); nan if none."""
    cs = cycles(run, skip, t_min_s)
    if not cs:
        return math.nan
    k0, k1 = cs[0].k_on, cs[-1].k_next
    return float(np.mean(run.u_cmd[k0:k1] == run.on_command))


def switch_levels(run: ClosedLoopRun) -> tuple[float, float]:
    """(switch-on level, switch-off level) in rad/s of the opposing pair: (pd, pc) for
    spin-up, (pa, pb) for roll reversal."""
    c = run.config
    return (c.pd, c.pc) if run.on_command == -1 else (c.pa, c.pb)


def lockin_momentum(run: ClosedLoopRun) -> np.ndarray:
    """The part of p [rad/s] the lock-in torque put there since tick 0, per tick: ``p_k - p_0``
    less the plant's own RK4 increments of the thrust and steady aero terms (eq 6 without
    ``c theta sin(phi)``), so ``p - lockin_momentum(run)`` is the roll rate of the uncoupled
    plant under the same valve sequence (exact but for float rounding: the thrust stages of
    RK4 do not depend on the rest of the state, and p enters no derivative).

    With tau > 0 the thrust integral over a step is RK4's ``h/6 (f1 + 2 f2 + 2 f3 + f4)`` of
    eq 35 from the logged f at t_k and the applied valve state; with tau = 0 it is
    ``h F0 u``. Zero (to rounding) with ``pitch_coupling = 0``."""
    prm, h = run.params, run.dt_s
    fc = prm.F0_lbf * run.u_applied
    if prm.tau_s > 0:
        f1 = run.f
        f2 = f1 + 0.5 * h * (fc - f1) / prm.tau_s
        f3 = f1 + 0.5 * h * (fc - f2) / prm.tau_s
        f4 = f1 + h * (fc - f3) / prm.tau_s
        f_int = h / 6.0 * (f1 + 2.0 * (f2 + f3) + f4)
    else:
        f_int = h * fc
    n_y0 = prm.CN_theta_per_rad * prm.S_ft2 * run.q * prm.y0_ft
    free = (2.0 * prm.rm_ft * f_int - n_y0 * prm.alpha_t_rad * h) / prm.Ix_slugft2
    p_free = run.p[0] + np.concatenate(([0.0], np.cumsum(free[:-1])))
    return run.p - p_free


def phase_lockin(run: ClosedLoopRun, skip: int = 1,
                 t_min_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(on, off) per regular cycle: the lock-in momentum [rad/s] gained over each phase,
    signed positive in the direction of the aero torque, between the law's *decisions*
    (the command ticks less ``config.dead_ticks``, where p_meas crossed the levels).

    Over an on phase the thrust and aero terms moved p by ``band + on`` (the lock-in pushed
    the other ``-on``), over an off phase by ``band - off``: the bands eqs 27-28 and 40-44
    see once the lock-in term is taken out of the measured motion."""
    s, n = run.aero_sign, run.config.dead_ticks
    lm = lockin_momentum(run)
    cs = cycles(run, skip, t_min_s)
    on = np.array([s * (lm[c.k_off - n] - lm[c.k_on - n]) for c in cs])
    off = np.array([s * (lm[c.k_next - n] - lm[c.k_off - n]) for c in cs])
    return on, off


def _excursions(run: ClosedLoopRun, skip: int, t_min_s: float, lockin_free: bool,
                past_on: bool) -> np.ndarray:
    s, n = run.aero_sign, run.config.dead_ticks
    on_level, off_level = switch_levels(run)
    lm = lockin_momentum(run) if lockin_free else None
    out = []
    for c in cycles(run, skip, t_min_s):
        k0, k1 = (c.k_on, c.k_off) if past_on else (c.k_off, c.k_next)
        p = run.p[k0:k1 + 1]
        if lm is not None:        # re-referenced at the decision tick k0 - n
            p = p - (lm[k0:k1 + 1] - lm[k0 - n])
        out.append(np.max(s * (p - on_level)) if past_on else np.max(-s * (p - off_level)))
    return np.array(out)


def overshoots(run: ClosedLoopRun, skip: int = 1, t_min_s: float = 0.0,
               lockin_free: bool = False) -> np.ndarray:
    """Per regular cycle, how far p goes past the switch-on level in the direction of the
    aero torque (rad/s; pd for spin-up): the peak over [k_on, k_off] (eq 29 with dead time;
    the lag rise with tau > 0). ``lockin_free``: of p less the lock-in momentum gained since
    the law decided to switch on (:func:`lockin_momentum`, tick ``k_on - dead_ticks``)."""
    return _excursions(run, skip, t_min_s, lockin_free, past_on=True)


def undershoots(run: ClosedLoopRun, skip: int = 1, t_min_s: float = 0.0,
                lockin_free: bool = False) -> np.ndarray:
    """Per regular cycle, how far p goes past the switch-off level against the aero torque
    (rad/s; below pc for spin-up): the extreme over [k_off, k_next] (eq 30; eq 53 with lag).
    ``lockin_free``: as :func:`overshoots`, from the switch-off decision ``k_off - dead_ticks``."""
    return _excursions(run, skip, t_min_s, lockin_free, past_on=False)


def wrong_way_firings(run: ClosedLoopRun) -> int:
    """Number of times the law commands the pair that pushes the same way as the aero torque
    (u_cmd turns to the aero sign): the undesirable limit cycle of eqs 31-32, 54 and 61."""
    s = run.aero_sign
    if s == 0:
        return 0
    u = run.u_cmd
    onsets = (u == s) & (np.concatenate(([0], u[:-1])) != s)
    return int(np.count_nonzero(onsets))


def lag_rise(l0: float, a: float, tau: float, ix: float) -> float:
    """Rise of p past the switch-on level with thruster lag [rad/s]: the thrust builds as
    ``l0 (1 - exp(-t/tau))`` from 0 against the aero torque ``a`` (eq 39), so p keeps rising
    until ``t* = tau ln(l0 / (l0 - a))``; the rise is ``(a t* - l0 (t* - tau (1 -
    exp(-t*/tau)))) / ix = (a t* - l0 t* + a tau) / ix``. ``inf`` when l0 <= a (spin-up)."""
    if l0 <= a:
        return math.inf
    if tau <= 0 or a <= 0:
        return 0.0
    ts = tau * math.log(l0 / (l0 - a))
    return ((a - l0) * ts + a * tau) / ix


def coning_rate(params: RvRollParams, q_psf: float) -> float:
    """Eq 10: coning (yaw) rate ``psi' = sqrt(-M_th / I)`` [rad/s] at q' [lb/ft^2]."""
    m_th = params.CM_theta_per_rad * params.S_ft2 * params.l_ft * q_psf / params.I_slugft2
    return math.sqrt(-m_th) if m_th < 0 else 0.0


def pitch_settle_s(params: RvRollParams, q_psf: float, V_fps: float, n_tc: float = 4.0) -> float:
    """Time [s] for the free pitch oscillation to decay by ``e^-n_tc``: ``n_tc / (zeta psi')``
    with ``zeta psi' = -M_q / (2 I)`` (eq 8, M_q = CM_q S l^2 q' / (2V))."""
    zeta_w = -params.CM_q_per_rad * params.S_ft2 * params.l_ft ** 2 * q_psf / (
        2.0 * V_fps) / params.I_slugft2 / 2.0
    return n_tc / zeta_w if zeta_w > 0 else math.inf


def lockin_torque_bound(params: RvRollParams, q_psf: float, p_hi: float) -> float:
    """Bound [lb ft] on the lock-in torque ``|c N_th y0 theta sin(phi)|`` while |p| <= p_hi,
    pitch settled: ``|c N_th y0| theta0`` with the steady pitch amplitude ``theta0 <= |alpha_t|
    w^2 / (w^2 - p_hi^2)`` (eq 8 forced at the body roll rate, w = psi', damping neglected,
    which only lowers it). ``inf`` when p_hi >= psi'."""
    w = coning_rate(params, q_psf)
    if not abs(p_hi) < w:
        return math.inf
    theta0 = abs(params.alpha_t_rad) * w * w / (w * w - p_hi * p_hi)
    return abs(params.pitch_coupling * params.CN_theta_per_rad * params.S_ft2 * q_psf
               * params.y0_ft) * theta0


def lockin_ripple_bound(params: RvRollParams, q_psf: float, p_lo: float, p_hi: float) -> float:
    """Bound [rad/s] on the roll-rate ripple the lock-in torque ``-c N_th y0 theta sin(phi)``
    adds while |p| stays in [p_lo, p_hi], after the free pitch transient has decayed: the
    integral of that torque over Ix oscillates within +-r of its mean, so p between any two
    instants differs from the uncoupled motion by at most 2r plus the mean's drift.

    With ``theta = theta0 cos(Phi - delta)`` (:func:`lockin_torque_bound`) and ``phi' ~= p - w``
    (eq 7, cos(theta) ~= 1), ``theta sin(phi)`` is two sinusoids of amplitude theta0 / 2 at
    the rates ``|2p - w|`` and ``w``; each integrates to torque / (Ix rate). ``inf`` when the
    band reaches the roll resonances p = w / 2 or p = w.
    """
    w = coning_rate(params, q_psf)
    lo, hi = min(abs(p_lo), abs(p_hi)), max(abs(p_lo), abs(p_hi))
    if p_lo * p_hi <= 0:
        lo = 0.0                       # the range passes through p = 0
    if not hi < w or lo <= 0.5 * w <= hi:
        return math.inf
    beat = min(abs(2.0 * lo - w), abs(2.0 * hi - w))
    return (lockin_torque_bound(params, q_psf, hi) / (2.0 * params.Ix_slugft2)
            * (1.0 / beat + 1.0 / w))
