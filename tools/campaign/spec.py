"""The campaign file (TOML): what to fly, how to vary it, what to collect and what must hold.

```toml
[campaign]
scenario = "rollout_normal"              # any `hil scenarios` name
description = "..."
runs = 1000                              # runs per sweep point (Monte Carlo draws); default 1
seed = 1                                 # campaign seed: every row's seed derives from it
seed_key = "sensor.seed"                 # optional: a setting that receives the row's seed
set = { "run.duration_s" = 30.0 }        # fixed --set values of every run
collect = ["max_nose_wheel_deviation_m"] # summary keys kept as columns of results.parquet
criteria = ["fraction(pass) >= 0.997", "p99(max_nose_wheel_deviation_m) <= 3.05"]
                                         # (fraction: the point estimate; wilson_lo(pass) >= 0.997 the
                                         #  95 % Wilson interval's lower end, which needs >= 1,277 runs
                                         #  even if all pass, refused with fewer: tools/campaign/population.py)

scenario_criteria = true                 # false: judge runs by [run_criteria] alone (the scenario's
                                         # own windows are calibrated on its nominal run)

[run_criteria]                           # per run, on top of the scenario's own [criteria]
within_desired = true                    # same form: bool, [lo, hi] or an exact value

[dispersions]                            # one --set key each
"vehicle.v0_mps" = { dist = "normal", mean = 50.0, sd = 2.0, lo = 44.0, hi = 56.0 }  # lo/hi truncate
"vehicle.psi0_deg" = { dist = "uniform", lo = -2.0, hi = 2.0 }
"runway.condition" = { dist = "choice", values = ["dry", "wet"], weights = [0.8, 0.2] }
"fault.drop_every" = { dist = "list", values = [0, 10, 100] }   # run i takes values[i % 3]

[[sweep]]                                # a grid (all combinations of its axes); one map each
name = "y0_alpha"
grid = { "vehicle.y0_ft" = [0.002, 0.005], "vehicle.alpha_t_rad" = { from = -0.03, to = 0.0, num = 7 } }
set = { "thruster.F0_lbf" = 10.0 }       # fixed for this sweep's runs
derive = { "control.pa" = "control.pc - band" }   # settings from axes (an axis without a dot
                                          # is a plain variable) and fixed settings
boundaries = "rv_roll"                   # analytic curves drawn over its map (optional)
run_criteria = { fault_detected = true }  # this sweep's runs only, on top of [run_criteria]

[classify]                               # first expression that holds names the run's class
spin_up = "spun_up"
limit_cycle = "true"

[sensitivity]                            # Monte Carlo only
method = "spearman"                      # or "sobol" (SALib; the rows are then its design:
sobol_n = 64                             #  sobol_n * (D + 2) runs, normal/uniform only)
```

Every problem is a one-line :class:`tools.errors.UsageError` naming the file (and the row, for
a setting the scenario refuses). A fault set is a ``[[sweep]]`` with ``set = { "fault.kind" = ... }``
and a grid over ``fault.from_s`` and the kind's parameters (``plant_sim/faults.py``), its
required reaction in its own ``run_criteria`` (keys of ``tools/campaign/faults.py``, e.g.
``fault_detect_ms = [0, 10]``); ``campaigns/*_faults.toml`` are examples.
"""

from __future__ import annotations

import ast
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from tools.campaign import expr, population
from tools.errors import UsageError

DIST_PARAMS = {  # dist -> (required, optional)
    "normal": ({"mean", "sd"}, {"lo", "hi"}),
    "uniform": ({"lo", "hi"}, set()),
    "choice": ({"values"}, {"weights"}),
    "list": ({"values"}, set()),
}
_TABLES = {"campaign", "run_criteria", "dispersions", "sweep", "classify", "sensitivity"}
#: most runs one campaign file may ask for (the run list is built in memory)
MAX_RUNS = 1_000_000
_CAMPAIGN_KEYS = {"scenario", "description", "runs", "seed", "seed_key", "set", "collect", "criteria",
                  "scenario_criteria"}
_SWEEP_KEYS = {"name", "grid", "set", "derive", "boundaries", "run_criteria"}
_SENS_KEYS = {"method", "sobol_n"}
BOUNDARY_SETS = ("rv_roll",)
POPULATION_KEYS = ("pass",)  # keys a population criterion may use besides the collected ones


@dataclass(frozen=True)
class Dispersion:
    """How one ``--set`` key varies from run to run (see the module docstring)."""

    key: str
    dist: str
    params: dict

    def draw(self, rng, index: int):
        """The value for run ``index`` (within its sweep point), drawn from ``rng``."""
        p = self.params
        if self.dist == "list":
            return p["values"][index % len(p["values"])]
        if self.dist == "choice":
            w = p.get("weights")
            i = int(rng.choice(len(p["values"]), p=None if w is None else [x / sum(w) for x in w]))
            return p["values"][i]
        return self.ppf(float(rng.random()))

    def ppf(self, u: float) -> float:
        """Inverse CDF of a continuous dispersion at ``u`` in [0, 1) (truncation included)."""
        p = self.params
        if self.dist == "uniform":
            return p["lo"] + u * (p["hi"] - p["lo"])
        from scipy.stats import norm
        lo = norm.cdf(p["lo"], p["mean"], p["sd"]) if "lo" in p else 0.0
        hi = norm.cdf(p["hi"], p["mean"], p["sd"]) if "hi" in p else 1.0
        return float(norm.ppf(lo + u * (hi - lo), p["mean"], p["sd"]))


@dataclass(frozen=True)
class Sweep:
    """A grid: ``axes`` (name -> values) in file order, fixed ``set``, ``derive`` expressions."""

    name: str
    axes: dict
    fixed: dict
    derive: dict          # setting key -> (text, parsed expression)
    boundaries: str | None
    run_criteria: dict = field(default_factory=dict)  #: per run of this sweep, over the campaign's


@dataclass
class Campaign:
    """A validated campaign file."""

    path: Path
    name: str
    description: str
    scenario: str
    runs: int
    seed: int
    seed_key: str | None
    fixed: dict
    collect: list[str]
    criteria: list[population.Criterion]
    run_criteria: dict
    dispersions: list[Dispersion]
    sweeps: list[Sweep]
    classify: list[tuple[str, str, ast.Expression]]
    sensitivity: dict = field(default_factory=dict)
    scenario_criteria: bool = True    #: also the scenario's own [criteria] (false: [run_criteria] alone)

    @property
    def sobol(self) -> bool:
        return self.sensitivity.get("method") == "sobol"

    def fail(self, what: str) -> UsageError:
        return UsageError(f"campaign {self.path.name}: {what}")


def _number(where: str, value, integer: bool = False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    if integer and value != int(value):
        raise ValueError(f"{where} must be an integer, got {value!r}")
    return int(value) if integer else value


def _scalar(where: str, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"{where}: a --set value must be a number or a string, got {value!r}")
    return value


def _unknown(where: str, keys, known) -> None:
    extra = sorted(set(keys) - set(known))
    if extra:
        raise ValueError(f"unknown key {extra[0]!r} in {where} (known: {', '.join(sorted(known))})")


def _dispersion(key: str, raw) -> Dispersion:
    where = f"[dispersions] {key}"
    if not isinstance(raw, dict) or "dist" not in raw:
        raise ValueError(f"{where}: expected a table with dist = normal | uniform | choice | list")
    dist = raw["dist"]
    if dist not in DIST_PARAMS:
        raise ValueError(f"{where}: unknown distribution {dist!r} (normal, uniform, choice, list)")
    need, optional = DIST_PARAMS[dist]
    given = set(raw) - {"dist"}
    _unknown(where, given, need | optional)
    if need - given:
        raise ValueError(f"{where}: {dist} needs {', '.join(sorted(need - given))}")
    p = {k: v for k, v in raw.items() if k != "dist"}
    if dist in ("normal", "uniform"):
        for k in p:
            _number(f"{where} {k}", p[k])
        if dist == "normal" and not p["sd"] > 0:
            raise ValueError(f"{where}: sd must be > 0, got {p['sd']!r}")
        lo = p.get("lo", -math.inf)
        hi = p.get("hi", math.inf)
        if not lo < hi:
            raise ValueError(f"{where}: lo must be below hi, got {lo!r} .. {hi!r}")
        if dist == "normal" and not lo <= p["mean"] <= hi:
            raise ValueError(f"{where}: mean {p['mean']!r} outside lo .. hi")
    else:
        values = p["values"]
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where}: values must be a non-empty list")
        for v in values:
            _scalar(where, v)
        w = p.get("weights")
        if w is not None:
            if not isinstance(w, list) or len(w) != len(values) \
                    or any(_number(f"{where} weights", x) < 0 for x in w) or not sum(w) > 0:
                raise ValueError(f"{where}: weights must be as many non-negative numbers as values, "
                                 "not all zero")
    return Dispersion(key, dist, p)


def _axis(where: str, raw) -> list:
    if isinstance(raw, list):
        if not raw:
            raise ValueError(f"{where}: empty list")
        return [_scalar(where, v) for v in raw]
    if isinstance(raw, dict):
        _unknown(where, raw, {"from", "to", "num"})
        if set(raw) != {"from", "to", "num"}:
            raise ValueError(f"{where}: expected a list of values or {{ from, to, num }}")
        a, b = _number(f"{where} from", raw["from"]), _number(f"{where} to", raw["to"])
        n = _number(f"{where} num", raw["num"], integer=True)
        if not 1 <= n <= MAX_RUNS:
            raise ValueError(f"{where}: num must be 1 to {MAX_RUNS}")
        if n == 1:
            return [float(a)]
        return [float(f"{a + (b - a) * i / (n - 1):.12g}") for i in range(n)]
    raise ValueError(f"{where}: expected a list of values or {{ from, to, num }}")


def _sweep(i: int, raw, campaign_fixed: dict) -> Sweep:
    where = f"[[sweep]] #{i + 1}"
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: must be a table")
    _unknown(where, raw, _SWEEP_KEYS)
    name = str(raw.get("name", f"sweep{i + 1}"))
    grid = raw.get("grid")
    if not isinstance(grid, dict) or not grid:
        raise ValueError(f"{where} ({name}): needs grid = {{ KEY = [values] | {{ from, to, num }}, ... }}")
    axes = {k: _axis(f"{where} grid {k}", v) for k, v in grid.items()}
    fixed = raw.get("set", {})
    if not isinstance(fixed, dict):
        raise ValueError(f"{where}: set must be a table")
    fixed = {k: _scalar(f"{where} set {k}", v) for k, v in fixed.items()}
    derive = {}
    raw_derive = raw.get("derive", {})
    if not isinstance(raw_derive, dict):
        raise ValueError(f"{where}: derive must be a table of KEY = \"expression\"")
    for key, text in raw_derive.items():
        if "." not in key:
            raise ValueError(f"{where}: derive {key!r} must name a setting (a dotted key)")
        tree = expr.parse(text)
        unknown = expr.names(tree) - set(axes) - set(fixed) - set(campaign_fixed)
        if unknown:
            raise ValueError(f"{where}: derive {key} = {text!r} reads {sorted(unknown)[0]!r}, which is "
                             "neither an axis nor a fixed setting (campaign or sweep set)")
        derive[key] = (str(text), tree)
    for axis in axes:
        if "." not in axis and not any(axis in expr.names(t) for _, t in derive.values()):
            raise ValueError(f"{where}: axis {axis!r} is not a setting (no dot) and no derive uses it")
    boundaries = raw.get("boundaries")
    if boundaries is not None and boundaries not in BOUNDARY_SETS:
        raise ValueError(f"{where}: boundaries {boundaries!r}: known {', '.join(BOUNDARY_SETS)}")
    run_criteria = raw.get("run_criteria", {})
    if not isinstance(run_criteria, dict):
        raise ValueError(f"{where}: run_criteria must be a table")
    _check_run_criteria(f"{where} run_criteria", run_criteria)
    return Sweep(name, axes, fixed, derive, boundaries, dict(run_criteria))


def sweep_points(sweeps: list[Sweep]) -> int:
    """Points of every sweep together (1 without sweeps: the campaign's one point)."""
    return sum(math.prod(len(v) for v in s.axes.values()) for s in sweeps) if sweeps else 1


def _check_run_criteria(where: str, table: dict) -> None:
    """The form of run criteria (their type against the key's: :func:`tools.campaign.runlist.check`)."""
    for key, want in table.items():
        if not (isinstance(want, (bool, int, float, str)) or (isinstance(want, list) and len(want) == 2)):
            raise ValueError(f"{where} {key}: expected true/false, [lo, hi] or a value")
        if isinstance(want, list):
            lo, hi = want
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in want):
                raise ValueError(f"{where} {key} = {want!r}: [lo, hi] must be two numbers")
            if not lo <= hi:
                raise ValueError(f"{where} {key} = {want!r}: lo is above hi (no run can be within)")


def _parse(path: Path, data: dict) -> Campaign:
    _unknown("the file", data, _TABLES)
    head = data.get("campaign")
    if not isinstance(head, dict):
        raise ValueError("needs a [campaign] table with scenario = NAME")
    _unknown("[campaign]", head, _CAMPAIGN_KEYS)
    if "scenario" not in head:
        raise ValueError("[campaign] needs scenario = NAME (see `hil scenarios`)")
    runs = _number("[campaign] runs", head.get("runs", 1), integer=True)
    if not 1 <= runs <= MAX_RUNS:
        raise ValueError(f"[campaign] runs must be 1 to {MAX_RUNS}")
    seed = _number("[campaign] seed", head.get("seed", 0), integer=True)
    fixed = head.get("set", {})
    if not isinstance(fixed, dict):
        raise ValueError("[campaign] set must be a table of --set values")
    fixed = {k: _scalar(f"[campaign] set {k}", v) for k, v in fixed.items()}
    collect = head.get("collect", [])
    if not isinstance(collect, list) or not all(isinstance(k, str) for k in collect):
        raise ValueError("[campaign] collect must be a list of summary keys")
    crit = head.get("criteria", [])
    if not isinstance(crit, list):
        raise ValueError("[campaign] criteria must be a list of strings like 'fraction(pass) >= 0.99'")
    criteria = [population.parse(c) for c in crit]
    collect = list(collect) + [cr.key for cr in criteria if cr.key not in POPULATION_KEYS and cr.key not in collect]
    scenario_criteria = head.get("scenario_criteria", True)
    if not isinstance(scenario_criteria, bool):
        raise ValueError("[campaign] scenario_criteria must be true or false")
    run_criteria = data.get("run_criteria", {})
    _check_run_criteria("[run_criteria]", run_criteria)
    dispersions = [_dispersion(k, v) for k, v in (data.get("dispersions") or {}).items()]
    raw_sweeps = data.get("sweep", [])
    if not isinstance(raw_sweeps, list):
        raise ValueError("sweeps are written [[sweep]] (an array of tables)")
    sweeps = [_sweep(i, s, fixed) for i, s in enumerate(raw_sweeps)]
    names = [s.name for s in sweeps]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:  # rows, their run criteria, maps and the fault table are matched by sweep name
        raise ValueError(f"two [[sweep]] tables are named {twice[0]!r}: give each sweep its own name")
    total = sweep_points(sweeps) * runs
    if total > MAX_RUNS:
        raise ValueError(f"the campaign has {total:.3g} runs, more than {MAX_RUNS} (split it, or "
                         f"fly fewer points: a week of runs on a large cluster)")
    classify = []
    for name, text in (data.get("classify") or {}).items():
        classify.append((name, str(text), expr.parse(text)))
    sens = data.get("sensitivity") or {}
    _unknown("[sensitivity]", sens, _SENS_KEYS)
    method = sens.get("method", "spearman")
    if method not in ("spearman", "sobol"):
        raise ValueError(f"[sensitivity] method {method!r}: spearman or sobol")
    if method == "sobol":
        n = _number("[sensitivity] sobol_n", sens.get("sobol_n", 0), integer=True)
        if n < 2 or n & (n - 1):
            raise ValueError("[sensitivity] sobol_n must be a power of two >= 2 (Saltelli/Sobol' design)")
        if sweeps or "runs" in head:
            raise ValueError("[sensitivity] sobol: the runs are SALib's design; give no runs and no sweeps")
        bad = [d.key for d in dispersions if d.dist not in ("normal", "uniform")]
        if bad or not dispersions:
            raise ValueError("[sensitivity] sobol needs only normal/uniform dispersions"
                             + (f" ({bad[0]} is not)" if bad else ""))
        total = n * (len(dispersions) + 2)  # SALib's design without second-order indices
        if total > MAX_RUNS:
            raise ValueError(f"[sensitivity] sobol_n = {n} makes {total:.3g} runs (sobol_n x (D + 2)), "
                             f"more than {MAX_RUNS}")
    disp_keys = {d.key for d in dispersions}
    both = sorted(set(fixed) & disp_keys)
    if both:
        raise ValueError(f"key {both[0]!r} is both fixed ([campaign] set) and dispersed: give it in one place")
    for s in sweeps:
        both = sorted(set(s.fixed) & (set(s.axes) | set(s.derive)))
        if both:
            raise ValueError(f"key {both[0]!r} is both fixed (sweep {s.name} set) and varied by it (grid or "
                             "derive): give it in one place")
        twice = (set(s.axes) & set(s.derive)) | ((set(s.axes) | set(s.derive)) & disp_keys)
        if twice:
            raise ValueError(f"key {sorted(twice)[0]!r} is varied twice (by sweep {s.name} and a "
                             "dispersion, or as an axis and a derive)")
    varied = disp_keys | {k for s in sweeps for k in (*s.axes, *s.derive)}
    if head.get("seed_key") is not None and not isinstance(head["seed_key"], str):
        raise ValueError(f"[campaign] seed_key must be a setting's name, got {head['seed_key']!r}")
    if head.get("seed_key") is not None and head["seed_key"] in varied | set(fixed):
        raise ValueError(f"[campaign] seed_key {head['seed_key']!r} is also set or varied")
    return Campaign(path, path.stem, str(head.get("description", "")), str(head["scenario"]), runs, seed,
                    head.get("seed_key"), fixed, list(collect), criteria, dict(run_criteria), dispersions,
                    sweeps, classify, {"method": method, **({"sobol_n": sens["sobol_n"]} if method == "sobol" else {})},
                    scenario_criteria)


COPY_SUFFIX = ".campaign.toml"


def load_from_dir(out: Path) -> Campaign:
    """The campaign whose results are in ``out`` (its file is copied there as NAME.campaign.toml)."""
    found = sorted(Path(out).glob("*" + COPY_SUFFIX))
    if not found:
        raise UsageError(f"{out}: no campaign there (no *{COPY_SUFFIX} beside results.parquet)")
    return load(found[0], name=found[0].name[: -len(COPY_SUFFIX)])


def load(path: Path, name: str | None = None) -> Campaign:
    """Read and check a campaign file (structure only; :func:`tools.campaign.runlist.build` then
    checks every row against the scenario)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise UsageError(f"campaign {path}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"campaign {path.name}: {exc}") from None
    try:
        c = _parse(path, data)
    except (ValueError, expr.ExprError) as exc:
        raise UsageError(f"campaign {path.name}: {exc}") from None
    if name is not None:
        c.name = name
    return c
