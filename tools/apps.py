"""What the tools know about each app: its flight-software module, its plant IO module, and
how a finished run of it is summarized, printed and plotted.

One row per app; the modules are imported when the app is first used, so a broken or absent
app never stops the others from running.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Callable

from tools.errors import UsageError


@dataclass(frozen=True)
class AppTools:
    """The pieces of one app, resolved."""

    name: str
    fsw: ModuleType          #: ``fsw.apps.<name>``: PARAMS, SCENARIO_KEYS, new_param_table(), build()
    plant: ModuleType        #: ``plant_sim.<name>_io``: SETTINGS, build()
    metrics: Callable        #: (timeseries, settings) -> dict of figures of merit
    headline: Callable       #: (summary) -> lines printed after a run
    plots: Callable          #: (timeseries, settings, out_dir, title) -> list of PNG paths


#: app name -> (summary module, metrics, headline, plots module, plots function)
_ROWS = {
    "rv_roll": ("tools.summary", "roll_metrics", "roll_headline", "tools.plots", "roll_run_plots"),
    "rollout": ("tools.rollout_summary", "rollout_metrics", "rollout_headline",
                "tools.rollout_plots", "rollout_run_plots"),
}


def names() -> tuple[str, ...]:
    return tuple(sorted(_ROWS))


def get(name: str) -> AppTools:
    """The tools of app ``name``; an unknown name is a usage error."""
    if name not in _ROWS:
        raise UsageError(f"unknown app {name!r}; known: {', '.join(names())}")
    summary_mod, metrics, headline, plots_mod, plots = _ROWS[name]
    s = importlib.import_module(summary_mod)

    def lazy_plots(*args, **kwargs):
        return getattr(importlib.import_module(plots_mod), plots)(*args, **kwargs)

    return AppTools(name, importlib.import_module(f"fsw.apps.{name}"),
                    importlib.import_module(f"plant_sim.{name}_io"),
                    getattr(s, metrics), getattr(s, headline), lazy_plots)
