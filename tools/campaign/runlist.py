"""The run list of a campaign: one row per run, each reproducible from (scenario, settings, seed).

Rows are the sweep points (the cartesian product of each ``[[sweep]]``'s axes, one sweep after
the other; a single empty point without sweeps) times ``runs`` draws of the dispersions. The
draws of a row come from its own generator, ``numpy.random.default_rng(seed)``, with the row's
seed a hash of (campaign seed, sweep, point, draw number): a row never depends on the others,
so a campaign grown from 20 to 1000 runs keeps its first 20 rows (and ``--resume`` finds them).
Seeds have 31 bits, so two draws of one point can get the same one (about n^2 / 2^32 for n
draws: 2e-4 at 1000); the later of the two then takes the hash with a salt counter appended
(``.../draw/1``, then ``/2``...): only a colliding row's seed changes, the others' never.
A row's ``settings`` are every ``--set`` value of its run (fixed, swept, derived, drawn and the
``seed_key``); ``run_id`` is a hash of (scenario, settings, seed), so it names the run itself.
With ``[sensitivity] method = "sobol"`` the draws are instead SALib's Sobol' design (Saltelli's
scheme, without second-order indices: ``sobol_n`` x (D + 2) rows for D dispersions) mapped
through each dispersion's inverse CDF, in SALib's order.
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import math
from dataclasses import dataclass

import numpy as np

from tools.campaign import expr, population
from tools.campaign.faults import LATENCIES
from tools.campaign.population import FRACTIONS
from tools.campaign.spec import POPULATION_KEYS, Campaign
from tools.errors import UsageError

_U_EPS = 1e-9  # keeps u of the Sobol' design inside (0, 1): ppf(0) of a normal is -inf


@dataclass(frozen=True)
class Row:
    """One run of the campaign."""

    index: int
    run_id: str
    scenario: str
    settings: dict
    seed: int
    sweep: str
    point: dict      # the sweep axes' values (plain axes included), for maps

    def as_task(self) -> dict:
        return {"run_id": self.run_id, "scenario": self.scenario, "settings": self.settings}

    @property
    def settings_json(self) -> str:
        return json.dumps(self.settings, sort_keys=True)


def run_id(scenario: str, settings: dict, seed: int) -> str:
    """Stable 16-hex-digit hash of what defines a run."""
    text = json.dumps({"scenario": scenario, "settings": settings, "seed": seed}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def row_seed(campaign_seed: int, sweep: str, point: int, draw: int, salt: int = 0) -> int:
    """The 31-bit seed of a draw (``salt`` > 0: its re-derivation after a collision)."""
    text = f"{campaign_seed}/{sweep}/{point}/{draw}" + (f"/{salt}" if salt else "")
    digest = hashlib.sha256(text.encode()).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF


def point_settings(c: Campaign, sweep, point: dict) -> dict:
    """The settings of one point of ``sweep`` (axis values, plain axes included): its fixed
    settings, its dotted axes and its derived settings."""
    settings = {**sweep.fixed, **{k: v for k, v in point.items() if "." in k}}
    scope = {**c.fixed, **sweep.fixed, **point}
    for key, (text, tree) in sweep.derive.items():
        try:
            value = expr.evaluate(tree, scope)
        except (ArithmeticError, TypeError) as exc:
            raise UsageError(f"campaign {c.path.name}: sweep {sweep.name} derive {key} = {text!r}: "
                             f"{exc}") from None
        settings[key] = float(f"{value:.12g}") if isinstance(value, float) else value
    return settings


def _points(c: Campaign):
    """(sweep name, point number, axis values, settings of the point) over every sweep."""
    if not c.sweeps:
        yield "", 0, {}, {}
        return
    for sweep in c.sweeps:
        names = list(sweep.axes)
        for j, combo in enumerate(itertools.product(*(sweep.axes[n] for n in names))):
            point = dict(zip(names, combo))
            yield sweep.name, j, point, point_settings(c, sweep, point)


def _sobol_units(c: Campaign) -> np.ndarray:
    from SALib.sample import sobol
    problem = sobol_problem(c)
    u = sobol.sample(problem, c.sensitivity["sobol_n"], calc_second_order=False, seed=c.seed)
    return np.clip(u, _U_EPS, 1.0 - _U_EPS)


def sobol_problem(c: Campaign) -> dict:
    """SALib's problem in the unit cube (the dispersions enter through their inverse CDFs;
    Sobol' indices do not change under such one-to-one maps of an input)."""
    return {"num_vars": len(c.dispersions), "names": [d.key for d in c.dispersions],
            "bounds": [[0.0, 1.0]] * len(c.dispersions)}


def _number(v):
    return float(f"{v:.12g}") if isinstance(v, float) else v


def _drawn(d, v):
    """A draw of dispersion ``d`` rounded to 12 significant digits (a short --set text), or
    unrounded where rounding would put it outside the dispersion's [lo, hi]."""
    r = _number(v)
    if isinstance(r, float) and not d.params.get("lo", -math.inf) <= r <= d.params.get("hi", math.inf):
        return v
    return r


def build(c: Campaign) -> list[Row]:
    """Every row of campaign ``c`` (not yet checked against the scenario: see :func:`check`)."""
    rows: list[Row] = []
    units = _sobol_units(c) if c.sobol else None
    for sweep, j, point, point_settings in _points(c):
        n = len(units) if units is not None else c.runs
        used: set[int] = set()
        for i in range(n):
            seed, salt = row_seed(c.seed, sweep, j, i), 0
            while seed in used:  # a collision (module docstring): the later row re-derives its seed
                salt += 1
                seed = row_seed(c.seed, sweep, j, i, salt)
            used.add(seed)
            if units is not None:
                drawn = {d.key: _drawn(d, d.ppf(float(units[i, k]))) for k, d in enumerate(c.dispersions)}
            else:
                rng = np.random.default_rng(seed)
                drawn = {d.key: _drawn(d, d.draw(rng, i)) for d in c.dispersions}
            settings = {**c.fixed, **point_settings, **drawn}
            if c.seed_key:
                settings[c.seed_key] = seed
            rows.append(Row(len(rows), run_id(c.scenario, settings, seed), c.scenario, settings, seed,
                            sweep, point))
    ids = {r.run_id for r in rows}
    if len(ids) != len(rows):
        raise UsageError(f"campaign {c.path.name}: {len(rows) - len(ids)} rows repeat another row exactly "
                         "(a repeated grid value)")
    return rows


def out_of_reach(c: Campaign, rows: list[Row]) -> str | None:
    """Why a population criterion of ``c`` can never hold over ``rows`` (a ``wilson_lo`` limit
    above what that many runs can show: :func:`tools.campaign.population.out_of_reach`), None
    when each can."""
    for cr in c.criteria:
        why = population.out_of_reach(cr, len(rows))
        if why:
            return f"campaign {c.path.name}: {why}"
    return None


def check(c: Campaign, rows: list[Row]) -> set[str]:
    """Check every row's settings against the scenario (a refused value is a one-line usage
    error naming the row) and return the summary keys the scenario reports, from a short probe
    flight in this process. Then check that every key the campaign reads is one of them."""
    from tools import scenario as scenarios
    from tools.campaign.execute import in_process_summary, setting_text
    from tools.campaign.faults import KEYS as FAULT_KEYS, KINDS as FAULT_KINDS, outside_the_run

    sc = None
    for row in rows:
        try:
            sc = scenarios.load(c.scenario, {k: setting_text(v) for k, v in row.settings.items()})
            why = outside_the_run(sc.plant)
            if why:
                raise UsageError(why)
        except UsageError as exc:
            raise UsageError(f"campaign {c.path.name}: row {row.index} ({row.run_id}): {exc}") from None
    # the probe: 50 ms of the first row without its faults (which change values, not keys)
    probe_settings = {k: setting_text(v) for k, v in rows[0].settings.items() if not k.startswith("fault.")}
    probe = scenarios.load(c.scenario, {**probe_settings, "run.duration_s": "0.05"})
    summary = in_process_summary(probe, io.StringIO())
    injected = [f"injected_{k}" for k in summary.get("faults_injected", {})]
    reported = set(summary) | set(sc.criteria) | set(FAULT_KEYS) | set(injected)
    wanted = [("criteria", cr.key) for cr in c.criteria if cr.key not in POPULATION_KEYS]
    wanted += [("collect", k) for k in c.collect] + [("run_criteria", k) for k in c.run_criteria]
    wanted += [(f"sweep {s.name} run_criteria", k) for s in c.sweeps for k in s.run_criteria]
    wanted += [(f"classify {name}", k) for name, _, tree in c.classify for k in expr.names(tree)]
    for where, key in wanted:
        if key not in reported:
            raise UsageError(f"campaign {c.path.name}: {where}: scenario {c.scenario} does not report "
                             f"{key!r} (it reports: {', '.join(sorted(reported))})")
    kinds = {k: kind(v) for k, v in summary.items()}
    kinds.update({**dict.fromkeys(injected, "number"), **FAULT_KINDS, "pass": "bool"})
    _check_kinds(c, kinds)
    return reported


def kind(value) -> str | None:
    """'bool', 'number' or 'text': the kind of a summary value (None: not known from it)."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, (int, float)):
        return "number"
    return "text" if isinstance(value, str) else None


def _check_kinds(c: Campaign, kinds: dict) -> None:
    """Every criterion fits its key's kind of value (``kinds``: key -> kind, from the probe):
    ``fraction`` over a bool, the other statistics over a number; a run criterion true/false on
    a bool, [lo, hi] or a number on a number, a text on a text. A UsageError (one line) else."""
    for cr in c.criteria:
        have = kinds.get(cr.key)
        need = "bool" if cr.stat in FRACTIONS else "number"
        if have is not None and have != need:
            raise UsageError(f"campaign {c.path.name}: criteria {cr.text!r}: {cr.key!r} is a {have} key; "
                             f"{cr.stat}() needs a {need} one")
    tables = [("[run_criteria]", c.run_criteria)] + [(f"sweep {s.name} run_criteria", s.run_criteria)
                                                    for s in c.sweeps]
    for where, table in tables:
        for key, want in table.items():
            have = kinds.get(key)
            need = "number" if isinstance(want, list) else kind(want)
            if have is not None and have != need:
                raise UsageError(f"campaign {c.path.name}: {where} {key} = {want!r}: {key!r} is a {have} key, "
                                 f"no run can meet a {need} requirement on it")
            top = max(want) if isinstance(want, list) else want
            if key in LATENCIES and isinstance(top, (int, float)) and top < 0:
                hint = " (a latched safe state: fault_recovered = false)" if key == "fault_recover_ms" else ""
                raise UsageError(f"campaign {c.path.name}: {where} {key} = {want!r}: a latency is never "
                                 f"negative (missing when there is none), no run can meet it{hint}")
