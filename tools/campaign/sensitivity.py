"""Which dispersed settings drive each collected key: Spearman rank correlation, Sobol' indices.

Spearman's rho (scipy.stats.spearmanr) needs no design and is robust to monotone nonlinearity;
it is computed over the runs that have both values, of the setting itself and of its distance
from its median, ``abs(x - median)``, and the larger of the two is ranked: an effect even in the
setting (a touchdown crab to either side) has a signed rho near 0 and would be ranked last
(the roll-out dispersion campaign: signed rho -0.11, ``abs(x - median)`` +0.81, for the touchdown
heading against the nose-wheel excursion). Choosing the larger of two correlations makes the
chosen one's own p-value too small (two tries at a small p), so the p reported is Bonferroni's
for the two: min(1, 2 p) of the form chosen whenever both were computed. A dispersed setting with text values (a ``choice``
of strings) has no order and is not ranked (the report names it). Sobol' first-order (S1) and total (ST)
indices (SALib, Saltelli/Jansen estimators) need the campaign sampled for them
(``[sensitivity] method = "sobol"``: the rows are SALib's design, in its order) and every run of
that design to have a value; otherwise they are not computed, and the report says why.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as sps


def _numeric(values: list) -> np.ndarray | None:
    if not values or any(isinstance(v, str) for v in values if v is not None):
        return None
    return np.array([np.nan if v is None else float(v) for v in values])


def spearman(rows: list[dict], inputs: list[str], outputs: list[str]) -> list[dict]:
    """One entry per (output, input) with rho, its p-value (of rho = 0, two-sided; corrected for
    the choice of form, module docstring), the number of runs used and the form it is of (``x``
    or ``abs(x - median)``, whichever has the larger |rho|), sorted by output and then by |rho|
    descending."""
    out = []
    for key in outputs:
        y = _numeric([r.get(key) for r in rows])
        if y is None:
            continue
        for name in inputs:
            x = _numeric([r.get(f"set.{name}") for r in rows])
            if x is None:
                continue
            ok = ~(np.isnan(x) | np.isnan(y))
            if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
                continue
            xs = x[ok]
            rho, p = sps.spearmanr(xs, y[ok])
            form = "x"
            even = np.abs(xs - np.median(xs))
            if np.ptp(even) > 0:
                rho_even, p_even = sps.spearmanr(even, y[ok])
                if abs(rho_even) > abs(rho):
                    rho, p, form = rho_even, p_even, "abs(x - median)"
                p = min(1.0, 2.0 * p)   # the better of two forms: Bonferroni for the choice
            out.append({"output": key, "input": name, "rho": float(rho), "p": float(p), "n": int(ok.sum()),
                        "form": form})
    out.sort(key=lambda e: (e["output"], -abs(e["rho"])))
    return out


def sobol(rows: list[dict], problem: dict, outputs: list[str]) -> tuple[list[dict], list[str]]:
    """(entries output/input/S1/S1_conf/ST/ST_conf, notes on outputs that could not be done)."""
    from SALib.analyze import sobol as sobol_analyze

    ordered = sorted(rows, key=lambda r: r["index"])
    notes, out = [], []
    if [r["index"] for r in ordered] != list(range(len(ordered))) or len(ordered) % (problem["num_vars"] + 2):
        return [], [f"Sobol' indices need every run of the design; {len(ordered)} runs present"]
    for key in outputs:
        y = _numeric([r.get(key) for r in ordered])
        if y is None:
            continue
        if np.isnan(y).any():
            notes.append(f"{key}: {int(np.isnan(y).sum())} runs without a value, no Sobol' indices")
            continue
        if np.ptp(y) == 0:
            notes.append(f"{key}: constant over the design, no Sobol' indices")
            continue
        si = sobol_analyze.analyze(problem, y, calc_second_order=False, print_to_console=False)
        for i, name in enumerate(problem["names"]):
            out.append({"output": key, "input": name, "S1": _f(si["S1"][i]), "S1_conf": _f(si["S1_conf"][i]),
                        "ST": _f(si["ST"][i]), "ST_conf": _f(si["ST_conf"][i])})
    out.sort(key=lambda e: (e["output"], -e["ST"]))
    return out, notes


def _f(x) -> float:
    x = float(x)
    return x if math.isfinite(x) else float("nan")
