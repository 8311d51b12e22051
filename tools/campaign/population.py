"""Criteria over a campaign's population of runs, and the confidence interval of a fraction.

A criterion is one line ``STAT(KEY) OP NUMBER``, e.g. ``fraction(pass) >= 0.997`` or
``p99(max_nose_wheel_deviation_m) <= 3.05``. STAT is ``fraction`` (of runs where a boolean
key is true; ``pass`` is the run's verdict), ``mean``, ``median``, ``std``, ``min``, ``max`` or
``pNN`` (the NN-th percentile, linear interpolation between order statistics, numpy's
default), or ``wilson_lo`` (of a boolean key: the lower end of the 95 % Wilson interval of its
fraction, e.g. ``wilson_lo(pass) >= 0.99`` holds only when the runs show, at 95 %, a pass
rate of at least 0.99; ``fraction(pass) >= 0.99`` judges the point estimate). The Wilson lower
end of n passes of n runs is n / (n + z^2) (z = 1.96), below 1 for every n: ``wilson_lo(k) >= X``
needs at least z^2 X / (1 - X) runs even when every one passes (:func:`runs_needed`: 0.99 needs
381, 0.997 needs 1,277), and a campaign with fewer is refused when its run list is known
(:func:`out_of_reach`). ``std`` is the population standard deviation (numpy's ``ddof = 0``).
Runs where the key is missing (None, NaN) are left out of a statistic and counted. A criterion
no population can meet or fail (a limit that is not finite, a fraction outside [0, 1],
``fraction(k) >= 0``, ``wilson_lo(k) >= 1``...) is refused.
"""

from __future__ import annotations

import math
import operator
import re
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

_OPS = {">=": operator.ge, "<=": operator.le, ">": operator.gt, "<": operator.lt, "==": operator.eq}
_FORM = re.compile(r"^\s*(fraction|wilson_lo|mean|median|std|min|max|p\d+(?:\.\d+)?)\s*\(\s*([A-Za-z_][\w.]*)\s*\)"
                   r"\s*(>=|<=|==|>|<)\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*$")


#: statistics of a boolean key, within [0, 1]
FRACTIONS = ("fraction", "wilson_lo")


@dataclass(frozen=True)
class Criterion:
    """One parsed population criterion."""

    text: str
    stat: str
    key: str
    op: str
    limit: float

    def value(self, column: list) -> tuple[float | None, int]:
        """(the statistic over ``column``, how many runs were left out for lack of a value)."""
        vals = [x for x in column if x is not None and not (isinstance(x, float) and math.isnan(x))]
        missing = len(column) - len(vals)
        if not vals:
            return None, missing
        if self.stat == "fraction":
            return float(np.mean([bool(x) for x in vals])), missing
        if self.stat == "wilson_lo":
            return wilson_interval(sum(bool(x) for x in vals), len(vals))[0], missing
        a = np.asarray(vals, dtype=float)
        if self.stat.startswith("p"):
            return float(np.percentile(a, float(self.stat[1:]))), missing
        return float({"mean": np.mean, "median": np.median, "std": np.std, "min": np.min,
                      "max": np.max}[self.stat](a)), missing

    def holds(self, value: float | None) -> bool:
        return value is not None and _OPS[self.op](value, self.limit)


def parse(text: str) -> Criterion:
    """A criterion from its text; ValueError (one line) when it does not have the form."""
    m = _FORM.match(str(text))
    if m is None:
        raise ValueError(f"population criterion {text!r}: expected STAT(KEY) OP NUMBER, STAT one of "
                         "fraction, mean, median, std, min, max, pNN (e.g. 'p99(key) <= 3.05')")
    stat, key, op, limit = m.groups()
    if stat.startswith("p") and not 0.0 <= float(stat[1:]) <= 100.0:
        raise ValueError(f"population criterion {text!r}: percentile must be within 0..100")
    value = float(limit)
    if not math.isfinite(value):
        raise ValueError(f"population criterion {text!r}: the limit {limit} is not a finite number")
    if stat in FRACTIONS:  # within [0, 1] (wilson_lo: [0, 1)): the verdict at its ends and the limit says it all
        top = 1.0 if stat == "fraction" else math.nextafter(1.0, 0.0)
        verdicts = {_OPS[op](x, value) for x in (0.0, top, min(max(value, 0.0), top))}
        if len(verdicts) == 1:
            raise ValueError(f"population criterion {text!r}: a {stat} is within [0, 1], so this can never "
                             f"{'fail' if verdicts.pop() else 'hold'}")
    return Criterion(str(text).strip(), stat, key, op, value)


def _z(confidence: float = 0.95) -> float:
    return float(sps.norm.ppf(0.5 + confidence / 2.0))


def runs_needed(limit: float, op: str = ">=", confidence: float = 0.95) -> int:
    """The fewest runs n whose Wilson lower end with every run passing, n / (n + z^2), meets
    ``OP limit`` (``limit`` < 1): about z^2 limit / (1 - limit)."""
    z2 = _z(confidence) ** 2
    n = max(1, math.floor(z2 * limit / (1.0 - limit)))
    while not _OPS[op](wilson_interval(n, n, confidence)[0], limit):
        n += 1
    return n


def out_of_reach(cr: Criterion, runs: int) -> str | None:
    """Why criterion ``cr`` can never hold over ``runs`` runs (a ``wilson_lo(k) >= X`` or ``> X``
    above the best lower end, ``runs`` / (``runs`` + z^2)), None when it can."""
    if cr.stat != "wilson_lo" or cr.op not in (">=", ">"):
        return None
    best = wilson_interval(runs, runs)[0]
    if _OPS[cr.op](best, cr.limit):
        return None
    return (f"criteria {cr.text!r} can never hold over {runs} runs: the Wilson lower end is at most "
            f"{best:.5f} (every run passing); it needs at least {runs_needed(cr.limit, cr.op)} runs")


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial fraction k/n (E. B. Wilson, JASA 1927)."""
    if n == 0:
        return 0.0, 1.0
    z = _z(confidence)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def clopper_pearson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson, Biometrika 1934) interval of k/n from the beta quantiles:
    conservative, it covers the true fraction with at least ``confidence``."""
    if n == 0:
        return 0.0, 1.0
    alpha = 1.0 - confidence
    lo = 0.0 if k == 0 else float(sps.beta.ppf(alpha / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(sps.beta.ppf(1 - alpha / 2, k + 1, n - k))
    return lo, hi
