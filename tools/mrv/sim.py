"""In-process closed loop of the seed 003 float reference controller and the 6-DOF plant.

Level-flight manoeuvres of section 7 ("after the vehicle is in level flight a 90 deg roll
command is executed followed by a -45 deg roll command. The vehicle is then commanded to
execute a +10 deg sideslip command followed by a -15 deg command"), flown from a trimmed
level start at 80 kft (the commanded altitude) so that a test needs seconds, not the whole
entry. Rates [C] (notes section 3): 5 ms tick, fast loop every tick, slow loop every 2nd,
guidance every 10th; the plant integrates 5 RK4 substeps of 1 ms per tick with the elevon
command of the tick held (as the lockstep bench applies it).

Tracking is measured against the ideal model the inversion substitutes for the vehicle, the
desired dynamics of ``outer_order``: second order ``x'' = -2 zeta wn x' + wn^2 (x_c - x)`` per
axis (first order ``x' = wn / (2 zeta) (x_c - x)``), driven by the logged commands and wn (RK4
at the tick), from the measured initial state. Step metrics: t90 (time to 90 % of a step,
against the model's, :func:`model_t90_s`: 3.89 / wn for the second order with zeta = 1),
overshoot past the command and the other axes' excursions during the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from plant_sim.mrv.level import level_flight_state
from plant_sim.mrv.model import MrvPlant
from plant_sim.mrv.params import ENTRY
from plant_sim.mrv.settings import MrvSettings
from tools.mrv.reference import ControllerConfig, DIReference, Measurement, euler_alpha_beta

TICK_S = 0.005
SUBSTEPS = 5
SLOW_EVERY = 2
GUIDANCE_EVERY = 10
DEG = math.pi / 180.0


@dataclass(frozen=True)
class Step:
    """A command step at ``t_s``: axis 0 = roll phi, 1 = angle of attack alpha (the guidance's
    alpha_c overridden from then on), 2 = sideslip beta; value in deg."""

    t_s: float
    axis: int
    value_deg: float


@dataclass(frozen=True)
class Scenario:
    """A level-flight manoeuvre sequence."""

    name: str
    steps: tuple[Step, ...]
    duration_s: float
    h_ft: float = 80_000.0  # section 7: level at 80 kft
    v_fps: float = 9_000.0  # [C] speed after the pull-out (sketch: ~9-10 kft/s)


SCENARIOS = {
    "roll90": Scenario("roll90", (Step(0.5, 0, 90.0), Step(4.5, 0, -45.0)), 8.5),
    "sideslip": Scenario("sideslip", (Step(0.5, 2, 10.0), Step(4.5, 2, -15.0)), 8.5),
}


@dataclass
class RunResult:
    """Logs (one row per tick) and metrics of a closed-loop run."""

    t: np.ndarray
    x: np.ndarray  # (n, 3) phi, alpha, beta, rad
    x_cmd: np.ndarray  # (n, 3)
    x_model: np.ndarray  # (n, 3) ideal second-order model
    wn: np.ndarray
    h_ft: np.ndarray
    qbar_psf: np.ndarray
    elevons: np.ndarray  # (n, 4) actual, rad
    saturated: np.ndarray  # command beyond the limit
    metrics: dict = field(default_factory=dict)


T90_MODEL = 3.8897       #: 90 % rise time of wn^2/(s + wn)^2 (order 2, zeta = 1), in units of 1/wn


def model_t90_s(wn: float, zeta: float = 1.0, order: int = 2) -> float:
    """90 % rise time (s) of :func:`ideal_model`'s step response at wn (rad/s): order 1
    ln(10) 2 zeta / wn (exact); order 2 ``T90_MODEL`` / wn (exact for zeta = 1, the nominal)."""
    return math.log(10.0) * 2.0 * zeta / wn if order == 1 else T90_MODEL / wn


def ideal_model(t: np.ndarray, x_cmd: np.ndarray, wn: np.ndarray, x0: np.ndarray,
                zeta: float = 1.0, order: int = 2) -> np.ndarray:
    """The desired dynamics of ``control.outer_order``, commands and wn held per sample:
    order 2 (3-18) x'' = -2 zeta wn x' + wn^2 (x_c - x) by RK4; order 1 (Figure 7-15, the fsw's
    ``[x']_des = wn / (2 zeta) e``) x' = wn / (2 zeta) (x_c - x), exact per sample."""
    out = np.empty_like(x_cmd)
    x, xd = x0.astype(float).copy(), np.zeros_like(x0, dtype=float)
    out[0] = x
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        c, w = x_cmd[k], wn[k]
        if order == 1:
            x = c + (x - c) * np.exp(-w / (2.0 * zeta) * h)
            out[k + 1] = x
            continue

        def f(x_, xd_):
            return xd_, -2.0 * zeta * w * xd_ + w * w * (c - x_)

        k1 = f(x, xd)
        k2 = f(x + 0.5 * h * k1[0], xd + 0.5 * h * k1[1])
        k3 = f(x + 0.5 * h * k2[0], xd + 0.5 * h * k2[1])
        k4 = f(x + h * k3[0], xd + h * k3[1])
        x = x + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        xd = xd + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        out[k + 1] = x
    return out


def run(scenario: Scenario | str, settings: MrvSettings | None = None,
        config: ControllerConfig = ControllerConfig(), damping: bool = True) -> RunResult:
    """Fly a level-flight scenario closed loop; returns logs and metrics. ``damping=False``
    flies the plant without its rotary damping, which the flight model (4-4) and its tables
    omit: with the CG, Mach and scale settings at their defaults the plant's aero is then the
    model the tables were generated from (a model-matched plant)."""
    sc = SCENARIOS[scenario] if isinstance(scenario, str) else scenario
    plant = MrvPlant(settings, dt_s=TICK_S / SUBSTEPS)
    plant.aero.damping = damping
    y, d_trim = level_flight_state(plant, sc.h_ft, sc.v_fps)
    plant.state = y
    for i in range(4):
        plant.servos.angle[i] = d_trim[i]
    ctrl = DIReference(config)
    n = round(sc.duration_s / TICK_S) + 1
    t = np.arange(n) * TICK_S
    log_x, log_c, log_wn = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    log_h, log_q, log_d, log_sat = np.zeros(n), np.zeros(n), np.zeros((n, 4)), np.zeros(n, bool)
    phi_c, alpha_c, beta_c = 0.0, None, None
    m0 = Measurement.from_truth(plant.truth())
    ctrl.set_commands(0.0, euler_alpha_beta(m0)[1], 0.0)
    for k in range(n):
        truth = plant.truth()
        m = Measurement.from_truth(truth)
        for st in sc.steps:
            if abs(t[k] - st.t_s) < 0.5 * TICK_S:
                if st.axis == 0:
                    phi_c = st.value_deg * DEG
                elif st.axis == 1:
                    alpha_c = st.value_deg * DEG
                else:
                    beta_c = st.value_deg * DEG
        if k % GUIDANCE_EVERY == 0:
            ctrl.guidance(m, phi_c, beta_c)
            if alpha_c is not None:
                ctrl.x_cmd[1] = alpha_c
        if k % SLOW_EVERY == 0:
            ctrl.slow(m, SLOW_EVERY * TICK_S)
        cmd = ctrl.fast(m)
        log_x[k] = euler_alpha_beta(m)
        log_c[k] = ctrl.x_cmd
        log_wn[k] = ctrl.wn
        log_h[k], log_q[k] = truth.h_ft, truth.qbar_psf
        log_d[k] = truth.elevon_rad
        log_sat[k] = ctrl.saturated
        if k < n - 1:
            for _ in range(SUBSTEPS):
                plant.step(cmd)
    model = ideal_model(t, log_c, log_wn, log_x[0], config.zeta, config.outer_order)
    res = RunResult(t, log_x, log_c, model, log_wn, log_h, log_q, log_d, log_sat)
    res.metrics = metrics(res, sc, config)
    return res


def metrics(res: RunResult, sc: Scenario, config: ControllerConfig = ControllerConfig()) -> dict:
    """Tracking against the ideal model (rms, max, deg), per-step t90 / overshoot / cross-axis
    excursion (deg), elevon saturation and altitude excursion."""
    err = np.degrees(res.x - res.x_model)
    out = {"tracking_rms_deg": [float(np.sqrt(np.mean(e * e))) for e in err.T],
           "tracking_max_deg": [float(np.max(np.abs(e))) for e in err.T],
           "saturated_frac": float(np.mean(res.saturated)),
           "max_abs_elevon_deg": float(np.degrees(np.max(np.abs(res.elevons)))),
           "h_excursion_ft": float(np.max(np.abs(res.h_ft - sc.h_ft))),
           "steps": []}
    times = [s.t_s for s in sc.steps] + [sc.duration_s]
    for s, t_end in zip(sc.steps, times[1:]):
        k0 = int(round(s.t_s / TICK_S))
        k1 = int(round(t_end / TICK_S))
        x = np.degrees(res.x[k0:k1 + 1, s.axis])
        start, target = x[0], s.value_deg
        span = target - start
        frac = (x - start) / span
        reach = np.nonzero(frac >= 0.9)[0]
        t90 = float(reach[0] * TICK_S) if reach.size else float("nan")
        wn = float(np.mean(res.wn[k0:k1 + 1]))
        others = [a for a in range(3) if a != s.axis]
        excursion = {a: float(np.max(np.abs(np.degrees(res.x[k0:k1 + 1, a] - res.x[k0, a]))))
                     for a in others}
        out["steps"].append({
            "t_s": s.t_s, "axis": ("phi", "alpha", "beta")[s.axis], "from_deg": float(start),
            "to_deg": target, "t90_s": t90, "t90_model_s": model_t90_s(wn, config.zeta, config.outer_order),
            "wn_rad_s": wn,
            "overshoot_deg": float(max(0.0, np.max((x - target) * math.copysign(1.0, span)))),
            "excursion_deg": {("phi", "alpha", "beta")[a]: v for a, v in excursion.items()}})
    return out


#: The section 7 entry [D] with manoeuvre times [C]: level by ~115 s (notes' sketch: 97 s),
#: then roll to 90 and -45 deg, back to 0, sideslip +10 and -15 deg, back to guidance.
ENTRY_STEPS = (Step(130.0, 0, 90.0), Step(145.0, 0, -45.0), Step(160.0, 0, 0.0),
               Step(175.0, 2, 10.0), Step(190.0, 2, -15.0))
ENTRY_BETA_RELEASE_S = 205.0


def run_entry(settings: MrvSettings | None = None, config: ControllerConfig = ControllerConfig(),
              steps: tuple[Step, ...] = ENTRY_STEPS, duration_s: float = 230.0,
              slow_roll_deg_s: float = 0.0, log_every: int = 10) -> dict:
    """Fly the section 7 entry: elevons at zero from 300 kft, inner loop (rates to zero) from
    250 kft, outer loop and guidance (h_c = 80 kft, |alpha_c| <= 10 deg, beta_c = 0, phi_c
    preset at 0, or rolling at ``slow_roll_deg_s`` through one turn with beta_c then from the
    guidance so that the lift keeps pointing up, Figure 7-17) from 125 kft,
    then the level-flight ``steps``. Returns figures of merit and a decimated log (columns:
    t, h, V, qbar, phi, alpha, beta, phi_c, alpha_c, beta_c, aT, 4 elevons, wn). Tracking is
    against the ideal model driven by the logged commands (``log_every`` ticks apart) from the
    outer loop's start; "pullout" figures stop at the first manoeuvre."""
    plant = MrvPlant(settings, dt_s=TICK_S / SUBSTEPS)
    ctrl = DIReference(config)
    n = round(duration_s / TICK_S) + 1
    inner_on = outer_on = False
    t_inner = t_outer = float("nan")
    phi_c, beta_c = 0.0, None
    roll_t0 = None
    rows = []
    sat = 0
    for k in range(n):
        t = k * TICK_S
        truth = plant.truth()
        m = Measurement.from_truth(truth)
        if not inner_on and truth.h_ft <= ENTRY.inner_on_h_ft:
            inner_on, t_inner = True, t
        if not outer_on and truth.h_ft <= ENTRY.outer_on_h_ft:
            outer_on, t_outer = True, t
            roll_t0 = t
        for st in steps:
            if abs(t - st.t_s) < 0.5 * TICK_S:
                if st.axis == 0:
                    phi_c = st.value_deg * DEG
                else:
                    beta_c = st.value_deg * DEG
        if abs(t - ENTRY_BETA_RELEASE_S) < 0.5 * TICK_S:
            beta_c = None
        if outer_on and slow_roll_deg_s > 0.0:
            turned = slow_roll_deg_s * (t - roll_t0)
            phi_c = math.remainder(min(turned, 360.0) * DEG, 2 * math.pi)
        if outer_on:
            if k % GUIDANCE_EVERY == 0:
                pull_out = beta_c is None and slow_roll_deg_s == 0.0 and t < steps[0].t_s
                ctrl.guidance(m, phi_c, 0.0 if pull_out else beta_c)
            if k % SLOW_EVERY == 0:
                ctrl.slow(m, SLOW_EVERY * TICK_S)
        else:
            ctrl.w_cmd[:] = 0.0
        cmd = ctrl.fast(m) if inner_on else (0.0, 0.0, 0.0, 0.0)
        sat += bool(inner_on and ctrl.saturated)
        if k % log_every == 0:
            x = euler_alpha_beta(m)
            rows.append((t, truth.h_ft, truth.speed_fps, truth.qbar_psf, *x, *ctrl.x_cmd,
                         truth.alpha_t_rad, *truth.elevon_rad, ctrl.wn))
        if k < n - 1:
            for _ in range(SUBSTEPS):
                plant.step(cmd)
    log = np.array(rows)
    t, h, q = log[:, 0], log[:, 1], log[:, 3]
    after = t >= t_outer
    before_steps = t < (steps[0].t_s if steps else duration_s)
    off = np.nonzero(before_steps & (np.abs(h - config.h_cmd_ft) >= 600.0))[0]
    t_level = float(t[off[-1] + 1]) if off.size and off[-1] + 1 < t.size else float("nan")
    # tracking against the ideal second-order model from the outer loop's start
    k0 = int(np.argmax(after))
    xm = np.full((t.size, 3), np.nan)
    x_meas, x_cmd = log[:, 4:7].copy(), log[:, 7:10].copy()
    x_meas[:, 0], x_cmd[:, 0] = np.unwrap(x_meas[:, 0]), np.unwrap(x_cmd[:, 0])
    xm[k0:] = ideal_model(t[k0:], x_cmd[k0:], log[k0:, 15], x_meas[k0], config.zeta,
                          config.outer_order)
    err = np.degrees((x_meas - xm)[k0:])
    pull = before_steps[k0:]
    return {
        "tracking_rms_deg": [float(np.sqrt(np.mean(e * e))) for e in err.T],
        "tracking_max_deg": [float(np.max(np.abs(e))) for e in err.T],
        "pullout_tracking_rms_deg": [float(np.sqrt(np.mean(e[pull] ** 2))) for e in err.T],
        "pullout_tracking_max_deg": [float(np.max(np.abs(e[pull]))) for e in err.T],
        "pullout_beta_max_deg": float(np.degrees(np.max(np.abs(log[k0:][pull, 6])))),
        "pullout_alpha_t_max_deg": float(np.degrees(np.max(log[k0:][pull, 10]))),
        "t_inner_on_s": t_inner, "t_outer_on_s": t_outer,
        "h_min_ft": float(np.min(h[after])), "qbar_max_psf": float(np.max(q)),
        "alpha_max_deg": float(np.degrees(np.max(np.abs(log[after, 5])))),
        "alpha_t_max_deg": float(np.degrees(np.max(log[after, 10]))),
        "t_level_s": t_level,  # from here to the first manoeuvre |h - h_c| < 600 ft
        "h_final_ft": float(h[-1]), "v_final_fps": float(log[-1, 2]),
        "max_abs_elevon_deg": float(np.degrees(np.max(np.abs(log[:, 11:15])))),
        "saturated_frac": sat / n, "log": log,
    }


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.mrv.sim {roll90,sideslip,entry} [--set key=value ...]
    [--outer-order 1] [--constant-wn 3] [--slow-roll-deg-s 18]``: fly and print the metrics
    as JSON."""
    import argparse
    import sys
    import json

    ap = argparse.ArgumentParser(prog="python -m tools.mrv.sim")
    ap.add_argument("scenario", choices=sorted(SCENARIOS) + ["entry"])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--outer-order", type=int, default=2, choices=(1, 2))
    ap.add_argument("--constant-wn", type=float, default=0.0)
    ap.add_argument("--slow-roll-deg-s", type=float, default=0.0)
    args = ap.parse_args(argv)
    from tools.errors import UsageError
    from tools.scenario import parse_sets

    try:
        settings = MrvSettings.from_overrides(parse_sets(args.set))
    except (UsageError, ValueError) as exc:
        print(f"python -m tools.mrv.sim: error: {exc}", file=sys.stderr)
        return 2
    config = ControllerConfig(outer_order=args.outer_order, constant_wn=args.constant_wn)
    if args.scenario == "entry":
        out = run_entry(settings, config, slow_roll_deg_s=args.slow_roll_deg_s)
        out.pop("log")
    else:
        out = run(args.scenario, settings, config).metrics
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
