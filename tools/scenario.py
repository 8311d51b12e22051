"""Scenarios: named TOML files in ``plant_sim/<app>/scenarios``, plus ``--set`` overrides, checked.

A scenario file has ``description``, ``app``, tables of settings (``[vehicle]``, ``[thruster]``,
``[env]``, ``[sensor]``, ``[run]``, ``[fault]``, ``[control]``, ``[telemetry]``) whose keys become
dotted keys (``vehicle.y0_ft``), ``[criteria]`` (summary key = required bool, or ``[lo, hi]``)
and ``[document]`` (what the document reports, shown beside the results). Keys of the app's
flight parameters (``control.*``, ``telemetry.*``) go to the flight software; all others to the
plant, and those the app's ``PLANT_KEYS`` names (e.g. a fin limit) to the flight software too.
Every problem is a one-line :class:`tools.errors.UsageError`.

Keyed criteria: ``[criteria.SETTING.VALUE]`` holds criteria for the runs where the named setting
``SETTING`` (one with named values: a plant setting's ``choices`` or a flight parameter's
``ParamDef.choices``; its dotted key, or its last part where that names one setting) has the
value ``VALUE``, after the file and ``--set``. They are merged over the flat ``[criteria]``
(a keyed entry replaces the flat one of the same summary key), in file order. E.g. with
``[criteria.topology.3B]``, ``hil run spin_2hz --set control.topology=3B`` is judged by the
flat criteria and 3B's. A setting without named values, or a value it does not have, is a
usage error whatever the run's settings.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from plant_sim.settings import SettingError, resolve
from tools import apps
from tools.errors import UsageError

PLANT_DIR = Path(__file__).resolve().parent.parent / "plant_sim"


def _paths() -> dict[str, Path]:
    """Scenario name -> its file, over every app's ``plant_sim/<app>/scenarios``."""
    out = {}
    for app in apps.names():
        for path in sorted((PLANT_DIR / app / "scenarios").glob("*.toml")):
            out[path.stem] = path
    return dict(sorted(out.items()))
_META = ("description", "app", "criteria", "document")
#: shortest run (s): ten 1 ms ticks, one period of the slowest input frames (10 ms)
MIN_DURATION_S = 0.01


@dataclass
class Scenario:
    """A resolved scenario: settings for each side, criteria, document figures."""

    name: str
    description: str
    app: str
    plant: dict
    fsw_params: dict
    criteria: dict = field(default_factory=dict)
    document: dict = field(default_factory=dict)
    overrides: dict = field(default_factory=dict)

    def all_settings(self) -> dict:
        keys = apps.get(self.app).fsw.SCENARIO_KEYS
        out = dict(self.plant)
        out.update({k: self.fsw_params[v] for k, v in keys.items()})
        return out


def available() -> dict[str, str]:
    """Scenario name -> one-line description."""
    out = {}
    for name, path in _paths().items():
        with open(path, "rb") as fh:
            out[name] = tomllib.load(fh).get("description", "")
    return out


def _flatten(data: dict) -> dict:
    flat = {}
    for section, table in data.items():
        if section in _META:
            continue
        if not isinstance(table, dict):
            raise UsageError(f"scenario entry {section!r} must be a table like [{section}]")
        for key, value in table.items():
            flat[f"{section}.{key}"] = value
    return flat


def parse_sets(items: list[str]) -> dict[str, str]:
    """``["a.b=1", ...]`` -> ``{"a.b": "1"}``; malformed items are usage errors."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise UsageError(f"--set {item!r}: expected KEY=VALUE, e.g. --set vehicle.y0_ft=0.002")
        out[key.strip()] = value.strip()
    return out


def load(name: str, overrides: dict | None = None) -> Scenario:
    path = _paths().get(name)
    if path is None:
        names = ", ".join(available())
        raise UsageError(f"unknown scenario {name!r}; available: {names}")
    with open(path, "rb") as fh:
        try:
            data = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise UsageError(f"scenario file {path.name}: {exc}") from None
    app = path.parent.parent.name
    if data.get("app", app) != app:
        raise UsageError(f"scenario {name}: says app {data['app']!r} but lives in plant_sim/{app}/scenarios")
    tools_row = apps.get(app)
    fsw_module, plant_module = tools_row.fsw, tools_row.plant
    flat = _flatten(data)
    flat.update(overrides or {})
    fsw_changes = {}
    plant_changes = {}
    for key, value in flat.items():
        if key in fsw_module.SCENARIO_KEYS:
            fsw_changes[fsw_module.SCENARIO_KEYS[key]] = value
        else:
            plant_changes[key] = value
    try:
        plant = resolve(plant_module.SETTINGS, plant_changes)
    except SettingError as exc:
        known = sorted([s.key for s in plant_module.SETTINGS] + list(fsw_module.SCENARIO_KEYS))
        hint = f" (known keys: {', '.join(known)})" if str(exc).startswith("unknown key") else ""
        raise UsageError(f"{exc}{hint}") from None
    duration = plant.get("run.duration_s", 0.0)
    if 0.0 < duration < MIN_DURATION_S:   # (rv_roll: 0 = to the end of the q' profile)
        raise UsageError(f"run.duration_s={duration:g}: too short, a run is at least {MIN_DURATION_S:g} s "
                         f"(the slowest input frames come every 10 ms)")
    check = getattr(plant_module, "check_settings", None)
    why = check(plant) if check is not None else None
    if why:
        raise UsageError(why)
    for key, pid in getattr(fsw_module, "PLANT_KEYS", {}).items():
        fsw_changes[pid] = plant[key]   # a plant setting the flight software is given too
    table = fsw_module.new_param_table()
    reason = table.update(fsw_changes) if fsw_changes else None
    if reason:
        inverse = {v: k for k, v in fsw_module.SCENARIO_KEYS.items()}
        for pid, key in inverse.items():
            reason = reason.replace(pid, key)
        raise UsageError(reason)
    named = {s.key: (s.choices, plant[s.key]) for s in plant_module.SETTINGS if s.choices}
    for key, pid in fsw_module.SCENARIO_KEYS.items():
        if table.definition(pid).choices:
            named[key] = (table.definition(pid).choices, table.choice(pid))
    criteria = _criteria(name, data.get("criteria", {}), named)
    return Scenario(name, data.get("description", ""), app, plant, table.values(),
                    criteria, dict(data.get("document", {})), dict(overrides or {}))


def _criteria(name: str, raw: dict, named: dict[str, tuple[tuple[str, ...], str]]) -> dict:
    """The flat criteria of ``raw`` with the keyed tables (``[criteria.SETTING.VALUE]``) that
    match the run merged over them; ``named``: setting key -> (its value names, the run's)."""
    if not isinstance(raw, dict):
        raise UsageError(f"scenario {name}: criteria must be a table like [criteria]")
    out = {k: v for k, v in raw.items() if not isinstance(v, dict)}
    for setting, by_value in raw.items():
        if not isinstance(by_value, dict):
            continue
        keys = [k for k in named if k == setting] or [k for k in named if k.rsplit(".", 1)[-1] == setting]
        if len(keys) != 1:
            raise UsageError(f"scenario {name}: [criteria.{setting}.VALUE] must name one setting with named "
                             f"values ({', '.join(sorted(named)) or 'this app has none'})")
        choices, now = named[keys[0]]
        for value, table in by_value.items():
            if value not in choices:
                raise UsageError(f"scenario {name}: [criteria.{setting}.{value}]: {keys[0]} has no value "
                                 f"{value!r} (choose one of {', '.join(choices)})")
            if not isinstance(table, dict) or any(isinstance(v, dict) for v in table.values()):
                raise UsageError(f"scenario {name}: [criteria.{setting}.{value}] must be a table of "
                                 f"summary key = bool, number or [lo, hi]")
        out.update(by_value.get(now, {}))
    return out
