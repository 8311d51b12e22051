"""What the tools know about each app, found by package name alone.

An app ``NAME`` is three packages and a DBC: ``fsw.apps.NAME`` (module ``app``: PARAMS,
SCENARIO_KEYS, new_param_table(), build()), ``plant_sim.NAME`` (module ``io``: SETTINGS, build(),
and its ``scenarios/*.toml``), ``tools.NAME`` (module ``summary``: ``metrics``, ``headline``;
module ``plots``: ``run_plots``) and ``interfaces/can/NAME.dbc``. Adding an app touches no
shared file. The modules are imported when the app is first used, so a broken or absent app
never stops the others from running.
"""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass
from types import ModuleType
from typing import Callable

from tools.errors import UsageError


@dataclass(frozen=True)
class AppTools:
    """The pieces of one app, resolved."""

    name: str
    fsw: ModuleType          #: ``fsw.apps.<name>.app``: PARAMS, SCENARIO_KEYS, new_param_table(), build()
    plant: ModuleType        #: ``plant_sim.<name>.io``: SETTINGS, build()
    metrics: Callable        #: (timeseries, settings, fsw_stats) -> dict of figures of merit
    headline: Callable       #: (summary) -> lines printed after a run
    plots: Callable          #: (timeseries, settings, out_dir, title) -> list of PNG paths


def _complete(name: str) -> bool:
    return all(importlib.util.find_spec(m) is not None
               for m in (f"fsw.apps.{name}.app", f"plant_sim.{name}.io", f"tools.{name}.summary"))


def names() -> tuple[str, ...]:
    """Every app that has its three packages (an app under construction is left out)."""
    from fsw.main import app_names
    return tuple(n for n in app_names() if _complete(n))


def get(name: str) -> AppTools:
    """The tools of app ``name``; an unknown name is a usage error."""
    if not name.isidentifier() or name not in names():
        raise UsageError(f"unknown app {name!r}; known: {', '.join(names())}")
    summary = importlib.import_module(f"tools.{name}.summary")

    def lazy_plots(*args, **kwargs):
        return importlib.import_module(f"tools.{name}.plots").run_plots(*args, **kwargs)

    return AppTools(name, importlib.import_module(f"fsw.apps.{name}.app"),
                    importlib.import_module(f"plant_sim.{name}.io"),
                    summary.metrics, summary.headline, lazy_plots)
