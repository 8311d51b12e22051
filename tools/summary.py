"""What every app's run summary shares: the truth log loader and the criteria check."""

from __future__ import annotations

import numpy as np


def load_timeseries(path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}


def check_criteria(summary: dict, criteria: dict) -> dict[str, dict]:
    """Each criterion with its required and actual value and whether it holds."""
    out = {}
    for key, want in criteria.items():
        have = summary.get(key)
        if isinstance(want, bool):
            ok = have is want
        elif isinstance(want, list) and len(want) == 2:
            ok = have is not None and want[0] <= have <= want[1]
        else:
            ok = have == want
        out[key] = {"required": want, "actual": have, "ok": bool(ok)}
    return out
