"""The physics limit of a roll-out from a touchdown heading error: the least nose-wheel excursion.

Seed 001's dispersion campaign touches down with a heading psi0 (``vehicle.psi0_deg``: the plant
starts with its velocity along the heading, so psi0 is a track-angle error of ``V sin psi0`` to
the side, 2.62 m/s at 3 deg and 50 m/s). How far the nose wheel must leave the centre line
whatever the flight software does is set by the plant alone: the main wheels start not turning
(chapter 5), slide until they spin up (about 1.4 s), and a sliding Dugoff tyre pushes along its
wheel plane, so until then only the nose tyre, the rudder and the sliding drag tilted by
the heading can bend the track.

This module flies the plant (:class:`plant_sim.rollout.model.RolloutPlant`, float, no fsw, no
wire, truth state) under a family of *full-authority* controllers and reports the least peak
excursion found (:func:`least_excursion`). Each member aims the heading past the centre line in
proportion to the nose wheel's lateral velocity and offset,

    psi_d = -sat(kv dy_n/dt + ky y_n, psi_max)                 (rad; y_n in m)
    u     = kp (psi_d - psi) - kd r                             (rad)
    delta_s = sat(u, 6 deg),  delta_r = sat(-3 u, 30 deg)      (the plant's travels, Fig 4.18/4.19)

with the brakes released (spools at return) so the main wheels spin up freely: a brake applied
to a main wheel before it has spun up keeps it sliding, a lock by the campaign's rule. This is
what the flight software could do at best with perfect state knowledge and no heading-loop
design constraint (no phase margin, no 1 deg / 3 rad/s reference bound, the actuators'
travels instead of the fsw's command limits): an *upper* bound on the true optimum over all
controls and a *lower* bound on what the designed laws can reach. The search is a grid, not a
proof of optimality; the open-loop two-switch bang-bang family (:func:`bang_bang`) is the
other family tried (worse: 3.70 m at 3 deg).

Units: angles in deg at the interface (rad inside), lengths m, time s.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import itertools
import math
import sys
from dataclasses import dataclass

from plant_sim.rollout.model import IU, IV, RolloutConfig, RolloutPlant

DT_S = 1e-3                    #: the bench's tick (Table 4.1: 1 kHz)
HORIZON_S = 4.0                #: [C] covers the first excursion peak (1.5-2.2 s) and its turn-back
SPOOL_RETURN_M = -0.5e-3       #: brake spool at full return travel (Table 4.3: +-0.5 mm): no torque
RUDDER_PER_STEER = 3.0         #: [C] rudder command per steering command: both saturate together
#: [C] the grid of the full-authority family (psi_max deg, kv rad/(m/s), (kp, kd s)), ky rad/m:
#: around the gains whose heading loop stays stable at the travels (kp 3, kd 1 swung to 18 deg)
GRID_PSI_MAX_DEG = (3.0, 6.0, 8.0, 10.0)
GRID_GAINS = ((1.0, 0.5), (1.5, 0.6), (2.0, 1.5))
GRID_KV = (0.1, 0.2, 0.3)
KY = 0.02


@dataclass(frozen=True)
class Touchdown:
    """The touchdown state: heading ``psi0_deg``, CG offset ``y0_m`` (same sign as psi0: drifting
    outward), speed ``v0_mps``, chapter 5's gust amplitude ``ude_mps`` (at 3 s), and whether the
    velocity is along the heading (``crab=False``, the plant's ``vehicle.psi0_deg``) or along
    the runway (``crab=True``: a true crab, heading off the track)."""

    psi0_deg: float = 3.0
    y0_m: float = 0.0
    v0_mps: float = 50.0
    ude_mps: float = 0.0
    crab: bool = False


def _plant(td: Touchdown) -> RolloutPlant:
    plant = RolloutPlant(RolloutConfig(v0_mps=td.v0_mps, y0_m=td.y0_m, psi0_rad=math.radians(td.psi0_deg),
                                       gust_ude_mps=td.ude_mps))
    if td.crab:
        # inertial velocity along the runway: body velocity rotated back by psi0
        psi = math.radians(td.psi0_deg)
        plant.state[IU] = td.v0_mps * math.cos(psi)
        plant.state[IV] = -td.v0_mps * math.sin(psi)
    return plant


def _clip(x: float, m: float) -> float:
    return -m if x < -m else (m if x > m else x)


def fly_feedback(td: Touchdown, psi_max_deg: float, kv: float, ky: float, kp: float, kd: float,
                 horizon_s: float = HORIZON_S) -> tuple[float, float, float]:
    """One member of the full-authority family: (peak |nose-wheel offset| m, its time s, peak
    |heading| deg) over ``horizon_s``."""
    p = _plant(td)
    smax, rmax = p.prm.steer_max_rad, p.prm.rudder_max_rad
    lim = math.radians(psi_max_deg)
    y_prev = p.nose_y_m
    ydot = td.v0_mps * math.sin(math.radians(td.psi0_deg)) if not td.crab else 0.0
    peak = t_peak = psi_peak = 0.0
    for k in range(int(round(horizon_s / DT_S))):
        yn = p.nose_y_m
        if k:
            ydot = (yn - y_prev) / DT_S
        y_prev = yn
        psi_d = -_clip(kv * ydot + ky * yn, lim)
        u = kp * (psi_d - p.psi_rad) - kd * p.r_rad_s
        p.step(SPOOL_RETURN_M, SPOOL_RETURN_M, _clip(u, smax), _clip(-RUDDER_PER_STEER * u, rmax))
        if abs(p.nose_y_m) > peak:
            peak, t_peak = abs(p.nose_y_m), (k + 1) * DT_S
        psi_peak = max(psi_peak, abs(p.psi_rad))
    return peak, t_peak, math.degrees(psi_peak)


def bang_bang(td: Touchdown, t1_s: float, t2_s: float, horizon_s: float = HORIZON_S) -> float:
    """Open loop: steering and rudder at the plant's travels turning the nose toward the centre
    line over [0, t1), the other way over [t1, t2), neutral after; peak |nose offset| (m)."""
    p = _plant(td)
    sgn = 1.0 if td.psi0_deg >= 0.0 else -1.0
    smax, rmax = p.prm.steer_max_rad, p.prm.rudder_max_rad
    peak = 0.0
    for k in range(int(round(horizon_s / DT_S))):
        t = k * DT_S
        d = -sgn if t < t1_s else (sgn if t < t2_s else 0.0)
        p.step(SPOOL_RETURN_M, SPOOL_RETURN_M, d * smax, -d * rmax)
        peak = max(peak, abs(p.nose_y_m))
    return peak


def _member(args):
    td, psi_max, kv, (kp, kd) = args
    return (psi_max, kv, kp, kd), fly_feedback(td, psi_max, kv, KY, kp, kd)


def least_excursion(td: Touchdown, workers: int = 2) -> dict:
    """The best member of the full-authority grid for ``td``: its peak nose-wheel offset (m),
    time (s), peak heading (deg) and gains, and how many members were flown."""
    members = [(td, pm, kv, g) for pm, kv, g in itertools.product(GRID_PSI_MAX_DEG, GRID_KV, GRID_GAINS)]
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(_member, members))
    (pm, kv, kp, kd), (peak, t_peak, psi_peak) = min(results, key=lambda r: r[1][0])
    return {"peak_nose_m": peak, "t_peak_s": t_peak, "max_heading_deg": psi_peak, "psi_max_deg": pm,
            "kv": kv, "ky": KY, "kp": kp, "kd": kd, "members": len(results)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.rollout.crab_limit",
                                 description="Least nose-wheel excursion (m) from a touchdown heading error "
                                             "under full-authority truth-state controllers in the plant.")
    ap.add_argument("--psi0", type=float, default=3.0, help="touchdown heading, deg (default 3)")
    ap.add_argument("--y0", type=float, default=0.0, help="touchdown CG offset, m, + to the heading's side")
    ap.add_argument("--v0", type=float, default=50.0, help="touchdown speed, m/s (default 50)")
    ap.add_argument("--ude", type=float, default=0.0, help="chapter-5 gust amplitude at 3 s, m/s (default 0)")
    ap.add_argument("--crab", action="store_true", help="velocity along the runway (a true crab)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    if not (0.0 < abs(a.psi0) <= 10.0) or not (20.0 <= a.v0 <= 80.0) or abs(a.y0) > 5.0 or a.workers < 1:
        print("crab_limit: need 0 < |psi0| <= 10 deg, 20 <= v0 <= 80 m/s, |y0| <= 5 m, workers >= 1",
              file=sys.stderr)
        return 2
    y0 = math.copysign(a.y0, a.psi0) if a.y0 else 0.0
    r = least_excursion(Touchdown(a.psi0, y0, a.v0, a.ude, a.crab), a.workers)
    print(f"psi0 {a.psi0:+.2f} deg, y0 {y0:+.2f} m, v0 {a.v0:.1f} m/s, gust {a.ude:.2f} m/s, "
          f"{'crab' if a.crab else 'track = heading'}: least peak nose-wheel offset {r['peak_nose_m']:.3f} m "
          f"at {r['t_peak_s']:.2f} s (heading up to {r['max_heading_deg']:.1f} deg; psi_max {r['psi_max_deg']:g} deg, "
          f"kv {r['kv']:g}, kp {r['kp']:g}, kd {r['kd']:g}; best of {r['members']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
