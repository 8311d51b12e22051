"""Fuzzing the campaign TOML loader (``tools/campaign/spec.py``, ``hil campaign FILE``).

Each input is a campaign file made from one drawn seed: mostly the documented tables and keys
(``[campaign]``, ``[run_criteria]``, ``[dispersions]``, ``[[sweep]]`` with list and
``{ from, to, num }`` axes, ``derive``, ``[classify]``, ``[sensitivity]``) with values of every
TOML type at and beyond their limits (huge, negative, fractional, NaN and infinite numbers,
billions of runs or grid points, empty lists, tables where values belong and the reverse,
unknown keys, broken expressions and criteria), sometimes TOML garbage. One seed per input,
not a structure of drawn values: drawing was the cost of an input in the other fuzz targets
(issue 14 asks a few thousand inputs per target by default).

Properties (issue 14, "Fuzzing every decoder"): ``spec.load`` returns within the bound or
raises :class:`UsageError` with one line; nothing else escapes. An accepted campaign is valid
by the format's own rules (the module docstring of ``tools/campaign/spec.py``): 1 to
``MAX_RUNS`` runs in all, every dispersion a known distribution with sane parameters whose
draw lies in its declared support, every grid axis a non-empty list of numbers or strings.
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from hypothesis import event, example, given, strategies as st

from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.test_fuzz_cli import toml_value as toml
from tools.campaign import spec
from tools.errors import UsageError

BOUND_S = 3.0
"""[C] chosen: a file of the generator below loads in milliseconds here (its largest grid axis
has 1000 points); refusing a size needs no work at all."""

KEYS = ["vehicle.y0_ft", "vehicle.alpha_t_rad", "thruster.F0_lbf", "control.pa", "control.pc",
        "run.duration_s", "sensor.seed", "runway.condition", "band"]
NUMBERS = [0, 1, -1, 2, 7, 0.5, -0.03, 1e300, -1e300, 1e-300, 10**6, 10**6 + 1, 10**9, 10**12,
           2**63 - 1, math.nan, math.inf, -math.inf]


def _number(r: Rand):
    pick = r.random()
    if r.clean:
        return r.choice([0, 1, 2, 5, 0.5, 10.0]) if pick < 0.5 else r.uniform(-100.0, 100.0)
    if pick < 0.4:
        return r.choice(NUMBERS)
    if pick < 0.7:
        return r.randint(-5, 50)
    return r.uniform(-100.0, 100.0)


def _scalar(r: random.Random):
    pick = r.randrange(6)
    if pick == 0:
        return r.choice([True, False])
    if pick == 1:
        return r.choice(["dry", "wet", "", "x" * 40, "\u00e9\u00df", "a\\tb"])
    return _number(r)


def _value(r: random.Random, depth: int = 0):
    """Any TOML value: mostly scalars, sometimes a list or an inline table."""
    pick = r.randrange(8)
    if pick == 0 and depth < 2:
        return [_value(r, depth + 1) for _ in range(r.randrange(4))]
    if pick == 1 and depth < 2:
        return {r.choice(KEYS + ["x"]): _value(r, depth + 1) for _ in range(r.randrange(3))}
    return _scalar(r)


class Rand(random.Random):
    """A seeded generator that is ``clean`` for about a third of the files: then every value
    is of the right type and mostly sane, so that files also pass and reach the later checks."""

    clean = False


def _maybe(r: Rand, value):
    """``value`` mostly, sometimes any value (a wrong type); always ``value`` when clean."""
    return value if r.clean or r.random() < 0.85 else _value(r)


def _dispersion(r: Rand) -> dict:
    if r.clean:
        lo = r.uniform(-10.0, 10.0)
        hi = lo + r.choice([1e-9, 0.5, 3.0, 1e3])
        return r.choice([{"dist": "uniform", "lo": lo, "hi": hi},
                         {"dist": "normal", "mean": lo, "sd": r.choice([1e-9, 0.1, 2.0, 1e6])},
                         {"dist": "normal", "mean": lo, "sd": r.choice([1e-3, 1.0, 1e3]), "lo": lo - 1.0, "hi": hi},
                         {"dist": "normal", "mean": lo, "sd": 1e-3, "lo": lo, "hi": lo + 1e-300},
                         {"dist": "choice", "values": ["dry", "wet"], "weights": [r.random(), 1.0]},
                         {"dist": "list", "values": [1, 2.5, "x"][: r.randint(1, 3)]}])
    dist = r.choice(["normal", "uniform", "choice", "list", "normal", "uniform", "beta"])
    if dist == "normal":
        d = {"mean": _number(r), "sd": _number(r)}
        if r.random() < 0.6:
            d["lo"], d["hi"] = _number(r), _number(r)
    elif dist in ("uniform", "beta"):
        d = {"lo": _number(r), "hi": _number(r)}
    else:
        d = {"values": [_scalar(r) for _ in range(r.randrange(4))]}
        if dist == "choice" and r.random() < 0.5:
            d["weights"] = [_number(r) for _ in range(r.randrange(5))]
    if r.random() < 0.1:
        d[r.choice(["sd", "mode", "values"])] = _value(r)
    return {"dist": dist, **d} if r.random() < 0.95 else d


def _axis(r: Rand):
    if r.clean:
        return r.choice([[0.002, 0.005], {"from": -1.0, "to": 1.0, "num": r.randint(1, 7)}, ["a", 2]])
    if r.random() < 0.5:
        return [_scalar(r) for _ in range(r.randrange(5))]
    # num: small, just over MAX_RUNS, far over; not MAX_RUNS itself, a legal grid the loader
    # builds in 1.5 s (that is work in proportion to a legal size, not a hang; drawn in a few
    # per cent of the inputs it would be most of this target's time)
    axis = {"from": _number(r), "to": _number(r), "num": r.choice([1, 2, 3, 5, 0, -1, 2.5, 1000, 10**6 + 1, 10**9, 10**12])}
    if r.random() < 0.1:
        axis.pop(r.choice(list(axis)))
    return axis


EXPRESSIONS = ["control.pc - band", "control.pc - band / 2", "band", "1 / 0", "control.pc -", "__import__('os')",
               "band ** 99999999", "x.y", "", "(((((((((((band)))))))))))", "true"]
CRITERIA = ["fraction(pass) >= 0.997", "p99(max_nose_wheel_deviation_m) <= 3.05", "p101(x) < 1", "mean(x) = ",
            "median(stop_time_s) < nan", "std(x) >= 1e999", "fraction(pass)", ""]


def campaign_text(seed: int, clean: bool | None = None) -> str:
    """The campaign file of ``seed`` (module docstring); ``clean`` forces the generator's
    clean (well-typed, mostly sane) or dirty mode instead of drawing it."""
    r = Rand(seed)
    r.clean = r.random() < 0.35 if clean is None else clean
    if not r.clean and r.random() < 0.1:
        return r.choice(["", "[campaign", "x = = 1", "[[sweep]]\n[[sweep]]\n", "[campaign]\nruns = 1\nruns = 2\n",
                         "\x00", "[campaign]\nscenario = \"rv_roll_const_q\"\n[sweep]\nname = 1\n"])
    head: dict = {"scenario": _maybe(r, r.choice(["rv_roll_const_q", "rollout_normal", "nosuch"]))}
    runs = [1, 3, 20, 1000] if r.clean else [1, 3, 20, 1000, 10**6, 10**6 + 1, 10**12, 0, -3, 2.5, True]
    for key, make in [("runs", lambda: r.choice(runs)),
                      ("seed", lambda: r.randint(0, 99) if r.clean else _number(r)), ("seed_key", lambda: r.choice(KEYS[5:7])),
                      ("description", lambda: _scalar(r)),
                      ("set", lambda: {r.choice(KEYS): _scalar(r) for _ in range(r.randrange(3))}),
                      ("collect", lambda: [r.choice(["max_x", "stop_time_s"] + ([] if r.clean else [3])) for _ in range(r.randrange(3))]),
                      ("criteria", lambda: [r.choice(CRITERIA[:2] if r.clean else CRITERIA) for _ in range(r.randrange(3))]),
                      ("scenario_criteria", lambda: r.choice([True, False] if r.clean else [True, False, 1, "no"]))]:
        if r.random() < 0.4:
            head[key] = _maybe(r, make())
    if not r.clean and r.random() < 0.05:
        head[r.choice(["sweeps", "run", "Seed"])] = _value(r)
    lines = ["[campaign]"] + [f"{toml(k)} = {toml(v)}" for k, v in head.items()] \
        if r.clean or r.random() < 0.95 else []
    if r.random() < 0.3:
        lines += ["[run_criteria]"] + [f"{k} = {toml(_maybe(r, r.choice([True, [0, 10], 3.05] + ([] if r.clean else [[1, 2, 3]]))))}"
                                       for k in r.sample(["completed", "pass", "within_desired"], r.randrange(3))]
    if r.random() < 0.5:
        lines.append("[dispersions]")
        for key in r.sample(KEYS, r.randrange(1, 4)):
            lines.append(f"{toml(key)} = {toml(_maybe(r, _dispersion(r)))}")
    for _ in range(r.choice([0, 0, 1, 1, 2, 3])):
        sweep = {"name": _maybe(r, r.choice(["a", "b", "y0_alpha"])),
                 "grid": _maybe(r, {key: _axis(r) for key in r.sample(KEYS[:-1] if r.clean else KEYS, r.randrange(1, 4))})}
        if r.random() < 0.4:
            sweep["set"] = _maybe(r, {r.choice(KEYS): _scalar(r)})
        if r.random() < 0.4:
            sweep["derive"] = _maybe(r, {r.choice(KEYS[:6]): r.choice(EXPRESSIONS[:3] if r.clean else EXPRESSIONS)})
        if r.random() < 0.2:
            sweep["boundaries"] = _maybe(r, r.choice(["rv_roll"] if r.clean else ["rv_roll", "spin"]))
        if r.random() < 0.2:
            sweep["run_criteria"] = _maybe(r, {"completed": True})
        lines += ["[[sweep]]"] + [f"{k} = {toml(v)}" for k, v in sweep.items()]
    if r.random() < 0.2:
        lines += ["[classify]"] + [f"{n} = {toml(r.choice(EXPRESSIONS))}" for n in r.sample(["a", "b", "c"], 2)]
    if r.random() < 0.2:
        sens = {"method": _maybe(r, r.choice(["spearman", "sobol", "morris"]))}
        if r.random() < 0.7:
            sens["sobol_n"] = _maybe(r, r.choice([2, 8, 64, 3, 0, -4, 2**40]))
        lines += ["[sensitivity]"] + [f"{k} = {toml(v)}" for k, v in sens.items()]
    return "\n".join(lines) + "\n"


def check_valid(c: spec.Campaign) -> None:
    """Oracle: the accepted campaign obeys the documented format."""
    assert isinstance(c.runs, int) and 1 <= c.runs <= spec.MAX_RUNS
    points = sum(math.prod(len(v) for v in s.axes.values()) for s in c.sweeps) if c.sweeps else 1
    assert 1 <= points * c.runs <= spec.MAX_RUNS
    rng = np.random.default_rng(0)
    for d in c.dispersions:
        assert d.dist in spec.DIST_PARAMS
        p = d.params
        value = d.draw(rng, 3)
        if d.dist in ("choice", "list"):
            assert p["values"] and value in p["values"]
            continue
        assert all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                   for x in p.values()), p
        lo, hi = p.get("lo", -math.inf), p.get("hi", math.inf)
        assert lo < hi and (d.dist == "uniform" or p["sd"] > 0)
        # the draw lies in the support (a normal truncated to [lo, hi] far in one tail may
        # come out as the truncation point itself, or inf / nan: that is a finding)
        assert lo <= value <= hi, (d, value)
    for s in c.sweeps:
        for values in s.axes.values():
            assert values and all(isinstance(v, (int, float, str)) and not isinstance(v, bool) for v in values)
        assert all("." in key for key in s.derive)


@fuzz_settings(2000)
@given(seed=st.integers(0, 2**64 - 1))
@example(seed=0)
def test_campaign_loader_refuses_in_one_line_or_gives_a_valid_campaign(mem_dir, seed):
    path = mem_dir / "fuzzed.toml"
    path.write_text(campaign_text(seed))
    with bounded(BOUND_S):
        try:
            c = spec.load(path)
        except UsageError as exc:
            assert "\n" not in str(exc) and str(exc).startswith("campaign "), str(exc)
            event("campaign refused")
            return
    event("campaign accepted")
    check_valid(c)


def test_the_fuzzed_files_reach_acceptance_and_every_kind_of_refusal(mem_dir):
    """The generator is not a garbage source only: of 300 seeds some files are accepted, with
    dispersions and sweeps, and the refusals cover the loader's checks."""
    accepted = with_both = 0
    reasons = set()
    for seed in range(300):
        path = mem_dir / "c.toml"
        path.write_text(campaign_text(seed))
        try:
            c = spec.load(path)
        except UsageError as exc:
            reasons.add(str(exc).split(": ", 1)[1].split(" ")[0])
            continue
        accepted += 1
        with_both += bool(c.dispersions and c.sweeps)
    assert accepted >= 10 and with_both >= 1, (accepted, with_both)
    assert len(reasons) >= 8, reasons


#: found by this fuzzing (seeds 10033 and 6484 of the first run): both raised out of spec.load
#: (TypeError, AttributeError) instead of a one-line usage error
FOUND = ['[campaign]\nscenario = "x"\nseed_key = { a = 1 }\n',
         '[campaign]\nscenario = "x"\n[[sweep]]\ngrid = { "a.b" = [1, 2] }\nderive = 0.5\n']


@pytest.mark.parametrize("text", FOUND)
def test_found_crashes_are_one_line_usage_errors(tmp_path, text):
    path = tmp_path / "found.toml"
    path.write_text(text)
    with pytest.raises(UsageError) as err:
        spec.load(path)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("text", [
    '[campaign]\nscenario = "x"\n[[sweep]]\ngrid = { "a.b" = { from = 0, to = 1, num = 1000000000 } }\n',
    '[campaign]\nscenario = "x"\nruns = 1000000000000\n',
])
def test_huge_sizes_are_refused_within_the_bound(tmp_path, text):
    path = tmp_path / "big.toml"
    path.write_text(text)
    with bounded(BOUND_S), pytest.raises(UsageError):
        spec.load(path)
