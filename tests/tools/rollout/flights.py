"""Roll-out flights in this process for the tests: a scenario with overrides through
``tools.inprocess`` (the same frames through the same codecs as over the bus, bit-exact with a
two-process run), summarized by ``tools.rollout.summary.metrics`` with the app's own stats."""

from __future__ import annotations

import io

import numpy as np

from tools import scenario as scenarios
from tools.inprocess import InProcessRun
from tools.rollout.summary import metrics


def fly(name: str = "rollout_normal", **overrides) -> dict:
    """The summary metrics of scenario ``name`` with ``overrides`` (setting key -> value)."""
    sc = scenarios.load(name, {k: str(v) for k, v in overrides.items()})
    buf = io.StringIO()
    run = InProcessRun(sc, buf)
    run.run()
    buf.seek(0)
    table = np.genfromtxt(buf, delimiter=",", names=True)
    ts = {n: table[n] for n in table.dtype.names}
    return metrics(ts, sc.all_settings(), {"app": run.app.stats()})
