"""Fuzzing the scenario loader and every ``--set`` / ``--param`` parser.

* ``tools.scenario.parse_sets`` and ``tools.scenario.load``: random ``--set`` items and random
  scenario TOML text (real sections and keys with values of every TOML type, NaN and infinities
  included, unknown sections and keys, tables where values belong and the reverse, and plain
  garbage) loaded as a scenario file of each app. Properties: a :class:`UsageError` (one line)
  or a scenario; never another exception; an accepted scenario has every plant setting inside
  its declared range or choices and every flight parameter inside its ``ParamDef`` range.
* ``python -m fsw.main --param``: exit status 2 with one line in every case here (the bus spec
  given is refused after the parameters), and the parameters pass exactly when the oracle
  (ParamDef range, integer, the app's cross-check, the checked-in coefficient tables' design
  values; a repeated id: the last one counts) says they are valid.
* ``hil`` through :func:`tools.cli.main` (``run``, ``design``, ``monitor``, ``analyze``,
  ``replay``, ``export``, random words): never a traceback; bad input ends as exit status 2
  with one line ``hil: error: ...`` on stderr. Input that passes every check stops at a
  sentinel put where the command would start working (a run, a design, a connection).
"""

from __future__ import annotations

import contextlib
import functools
import io
import math
import random

import pytest
from hypothesis import HealthCheck, event, example, given, strategies as st

from fsw import main as fsw_main
from tests.fuzz.budget import bounded, fuzz_settings
# analyze_cmd: imported here, not inside the per-input time bound
from tools import analyze_cmd, apps, cli, design_cmd, monitor_cmd, run_cmd, scenario  # noqa: F401
from tools.errors import UsageError
from tools.spin import analysis as spin_analysis

APPS = apps.names()
NUMBERS = st.one_of(st.integers(-10**6, 10**6), st.floats(), st.sampled_from([0, 1, -1, 0.5, 1e300]))


def toml_value(v) -> str:
    """``v`` written as TOML (floats with TOML's own nan/inf spellings, dicts as inline tables)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{toml_value(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)




@functools.cache  # one strategy per app, built once (not per input)
def app_keys(app: str) -> list[str]:
    row = apps.get(app)
    return sorted([s.key for s in row.plant.SETTINGS] + list(row.fsw.SCENARIO_KEYS))


FLOATS = [0.0, -0.0, 0.5, 1e300, -1e300, 5e-324, 1.7976931348623157e308, math.nan, math.inf, -math.inf]
TEXTS = ["", "a", "dry", "x" * 12, "\u00e9", "\u65e5\u672c", "1e3", "nan", "true", " ", "a=b", "\\", '"']
LETTERS = "abcdefghijklmnopqrstuvwxyz_"


def _number(r: random.Random):
    """Any number: an integer within 10^6, any float (NaN, infinities, subnormal), or a few."""
    pick = r.randrange(3)
    if pick == 0:
        return r.randint(-10**6, 10**6)
    if pick == 1:
        return r.choice(FLOATS) if r.random() < 0.5 else r.uniform(-1.0, 1.0) * 10.0 ** r.randint(-300, 300)
    return r.choice([0, 1, -1, 0.5, 1e300])


def _scalar(r: random.Random):
    pick = r.randrange(3)
    if pick == 0:
        return _number(r)
    if pick == 1:
        return r.random() < 0.5
    return r.choice(TEXTS) if r.random() < 0.5 else "".join(
        chr(r.choice([r.randint(32, 126), r.randint(160, 0xD7FF)])) for _ in range(r.randint(0, 12)))


def _value(r: random.Random):
    """Any TOML value: a scalar, or a list of up to 3."""
    return _scalar(r) if r.random() < 0.5 else [_scalar(r) for _ in range(r.randint(0, 3))]


@functools.cache  # once per app, not per input
def value_specs(app: str) -> dict:
    """Per key of the app: ("choices", choices) or (kind, lo, hi, edges) with kind "int" or
    "float" and edges the values a file may well hold (the plant setting's default and limits;
    the flight parameter's default, twice as likely)."""
    row = apps.get(app)
    out = {}
    for s in row.plant.SETTINGS:
        if s.choices:
            out[s.key] = ("choices", tuple(s.choices))
        else:
            lo, hi = max(s.lo, -1e9), min(s.hi, 1e9)
            lo, hi = (math.ceil(lo), math.floor(hi)) if s.integer else (lo, hi)
            out[s.key] = ("int" if s.integer else "float", lo, hi, (s.default, s.lo, s.hi))
    for key, pid in row.fsw.SCENARIO_KEYS.items():
        d = row.fsw.new_param_table().definition(pid)
        lo, hi = (math.ceil(d.lo), math.floor(d.hi)) if d.integer else (d.lo, d.hi)
        out[key] = ("int" if d.integer else "float", lo, hi, (d.default, d.default))
    return out


def _setting(r: random.Random, spec: tuple, clean: bool):
    """A value for one key: inside its range or choices (an end of the range one time in ten),
    else (not ``clean``) one of its edges or anything."""
    if spec[0] == "choices":
        return r.choice(spec[1]) if clean or r.random() < 2 / 3 else _value(r)
    kind, lo, hi, edges = spec
    pick = r.random()
    if not clean and pick < 0.4:
        return r.choice(edges) if pick < 0.2 else _value(r)
    if r.random() < 0.1:
        return r.choice((lo, hi))
    return r.randint(lo, hi) if kind == "int" else r.uniform(lo, hi)


def scenario_text(app: str, seed: int) -> str:
    """The scenario file of ``seed``: mostly the app's sections and keys, sometimes anything, or
    garbage. One drawn seed per file, not ~20 drawn values: the drawing was most of an input's
    cost (issue 14: thousands of inputs per target by default)."""
    r = random.Random(seed)
    if r.randrange(10) == 0:
        return "".join(chr(r.randint(1, 0xD7FF)) if r.random() < 0.3 else r.choice("[]=\"\n .a1#{},")
                       for _ in range(r.randint(0, 200)))
    clean = r.random() < 0.5  # half the files: known keys, in-range values, nothing else wrong
    specs = value_specs(app)
    keys = app_keys(app)
    chosen: list[str] = []
    for _ in range(r.randint(0, 6)):
        key = r.choice(keys) if clean or r.random() < 0.75 else (
            "".join(r.choice(LETTERS[:-1]) for _ in range(r.randint(1, 6))) + "."
            + "".join(r.choice(LETTERS) for _ in range(r.randint(1, 8))))
        if key not in chosen:
            chosen.append(key)
    tables: dict[str, list[str]] = {}
    for key in chosen:
        section, _, name = key.partition(".")
        value = _setting(r, specs[key], clean) if key in specs else _value(r)
        tables.setdefault(section, []).append(f"{name} = {toml_value(value)}")
    lines = [f"description = {toml_value(r.choice(TEXTS))}"]
    if r.random() < 0.5:
        lines.append(f"app = {toml_value(app if clean else r.choice(APPS + ('nosuch',)))}")
    if not clean and r.randrange(5) == 0:
        lines.append(f"run = {toml_value(_value(r))}")          # a value where a table belongs
    for section, body in tables.items():
        lines.append(f"[{section}]")
        lines.extend(body)
    if r.random() < 0.5:
        lines += ["[criteria]", f"k = {toml_value(_value(r))}"]
    return "\n".join(lines) + "\n"


def check_accepted(app: str, sc: scenario.Scenario) -> None:
    """Oracle: every resolved value within what the app declares."""
    row = apps.get(app)
    for s in row.plant.SETTINGS:
        v = sc.plant[s.key]
        if s.choices:
            assert v in s.choices
        else:
            assert isinstance(v, (int, float)) and not isinstance(v, bool)
            assert math.isfinite(v) and s.lo <= v <= s.hi, (s.key, v)
            assert not s.integer or v == int(v)
    table = row.fsw.new_param_table()
    for pid, v in sc.fsw_params.items():
        d = table.definition(pid)
        assert math.isfinite(v) and d.lo <= v <= d.hi, (pid, v)
        assert not d.integer or v == int(v)


def one_line(text: str) -> bool:
    return text.count("\n") <= 1 and bool(text.strip())


@pytest.fixture(scope="module")
def scenario_dirs(mem_dir):
    """Per app, a fake ``plant_sim/<app>/scenarios`` directory holding ``fuzzed.toml``."""
    root = mem_dir / "plant_sim"
    out = {}
    for app in APPS:
        d = root / app / "scenarios"
        d.mkdir(parents=True, exist_ok=True)
        out[app] = d / "fuzzed.toml"
    return out


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(500, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_scenario_loader_takes_any_toml_and_sets(scenario_dirs, monkeypatch, app, data):
    path = scenario_dirs[app]
    path.write_text(scenario_text(app, data.draw(st.integers(0, 2**64 - 1), label="seed")))
    sets = data.draw(st.just([]) | st.lists(st.one_of(
        st.tuples(st.sampled_from(app_keys(app)), st.text(max_size=10) | NUMBERS.map(str)).map("=".join),
        st.text(max_size=20)), max_size=3), label="sets")
    monkeypatch.setattr(scenario, "_paths", lambda: {"fuzzed": path})
    with bounded():
        try:
            sc = scenario.load("fuzzed", scenario.parse_sets(sets))
        except UsageError as exc:
            assert one_line(str(exc)), str(exc)
            event("scenario refused")
            return
    event("scenario accepted")
    check_accepted(app, sc)


@fuzz_settings(200)
@given(items=st.lists(st.text(max_size=20) | st.from_regex(r"\s*[a-z.]*\s*=\s*\S*\s*", fullmatch=True), max_size=4))
@example(items=["a.b==1"])
@example(items=[" = 1"])
def test_parse_sets_splits_at_the_first_equals_or_refuses(items):
    with bounded():
        check_parse_sets(items)


def check_parse_sets(items: list[str]) -> None:
    """The ``parse_sets`` property (also the atheris ``parse_sets`` target's): split at the first
    '=' (both sides stripped, the last of a repeated key wins), or a one-line UsageError exactly
    when an item has no '=', or an empty key or value."""
    try:
        out = scenario.parse_sets(items)
    except UsageError as exc:
        assert one_line(str(exc)), str(exc)
        assert any(not k.strip() or not sep or not v.strip() for k, sep, v in (i.partition("=") for i in items))
        return
    expected = {}
    for item in items:
        k, _, v = item.partition("=")
        expected[k.strip()] = v.strip()
    assert out == expected, (items, out)


# -- python -m fsw.main --param ----------------------------------------------------------------

@functools.cache  # one strategy per app, built once (not per input)
def fsw_param_items(app: str):
    module = fsw_main.app_module(app)
    defs = module.PARAMS

    def item(d):
        value = st.one_of(st.floats(d.lo, d.hi).map(repr), st.sampled_from([repr(d.lo), repr(d.hi), repr(d.default)]),
                          st.integers(math.floor(d.lo) - 2, math.ceil(d.hi) + 2).map(str),
                          st.sampled_from(["nan", "inf", "-inf", "", "1e999", "0x10", " 5 ", "1_0"]), st.text(max_size=6))
        name = st.sampled_from([d.name, d.name, d.name.lower(), " " + d.name + " ", d.name + "X"])
        return st.tuples(name, value).map("=".join)

    return st.lists(st.sampled_from(defs).flatmap(item) | st.text(max_size=12), max_size=3)


def fsw_params_valid(app: str, items: list[str]) -> bool:
    """Oracle for ``--param`` items: all well formed, known, in range, integral where declared,
    passing the app's cross-check and matching the coefficient tables' design values."""
    module = fsw_main.app_module(app)
    defs = {d.name: d for d in module.PARAMS}
    values = {d.name: float(d.default) for d in module.PARAMS}
    last = {}  # a repeated id: the last item wins (as with hil run --set)
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            return False
        last[name.strip()] = text
    for name, text in last.items():
        d = defs.get(name)
        if d is None:
            return False
        try:
            v = float(text)
        except ValueError:
            return False
        if not math.isfinite(v) or not d.lo <= v <= d.hi or (d.integer and v != int(v)):
            return False
        values[d.name] = v
    if module.check_params(values):
        return False
    tables = fsw_main.load_coefficients(app)
    design = getattr(tables, "DESIGN", {})
    return all(values[d.name] == design.get(d.name) for d in defs.values() if d.apply == "design")


_FSW_PARSER = functools.cache(fsw_main._parser)
_FSW_TABLES = functools.cache(fsw_main.load_coefficients)


@pytest.mark.parametrize("app", APPS)
@fuzz_settings(500, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fsw_main_param_accepts_exactly_the_valid_ones(monkeypatch, app, data):
    items = data.draw(fsw_param_items(app), label="params")
    monkeypatch.setattr(fsw_main, "die_with_parent", lambda: None)
    # made once, not per input (argparse builds its parser in ~5 ms; the tables are a module):
    # the same parser and tables fsw.main would make, so --param takes the same path
    monkeypatch.setattr(fsw_main, "_parser", _FSW_PARSER)
    monkeypatch.setattr(fsw_main, "load_coefficients", _FSW_TABLES)
    err = io.StringIO()
    argv = ["--app", app, "--can", "nosuchbus:x", "--mavlink", "none"] + [f"--param={i}" for i in items]
    with bounded(), contextlib.redirect_stderr(err):
        status = fsw_main.main(argv)
    text = err.getvalue()
    assert status == 2 and one_line(text), text
    accepted = "unknown CAN interface" in text   # the parameters passed; the bus was refused
    event(f"--param {'accepted' if accepted else 'refused'}")
    assert accepted == fsw_params_valid(app, items), (items, text)


# -- hil -------------------------------------------------------------------------------------

class Accepted(Exception):
    """Raised where a command that passed every check would start its work."""


def _stop(*args, **kwargs):
    raise Accepted()


def _after(real):
    def wrapper(*args, **kwargs):
        real(*args, **kwargs)
        raise Accepted()
    return wrapper


WORDS = st.sampled_from(["run", "design", "monitor", "analyze", "replay", "export", "scenarios", "filter",
                         "roll", "rollout", "--set", "--param", "--can", "--mode", "--duration", "--out",
                         "--timeout", "--set-param", "--url", "--json", "--check", "realtime", "=", "-", "--"])


@st.composite
def hil_argv(draw, out_dir: str):
    names = sorted(scenario.available())
    value = st.text(max_size=12).filter(lambda t: not t.startswith("-") and "\0" not in t)
    sets = st.lists(st.tuples(st.sampled_from(sorted({k for a in APPS for k in app_keys(a)})), value)
                    .map(lambda t: "--set=" + "=".join(t)) | value.map(lambda t: "--set=" + t), max_size=3)
    pick = draw(st.integers(0, 6))
    if pick == 0:
        return ["run", draw(st.sampled_from(names) | value)] + draw(sets) + draw(st.lists(st.sampled_from(
            ["--duration=0", "--duration=-1", "--duration=nan", "--duration=1", "--can=nosuch", "--can=localbus:a/b",
             "--mode=fast", f"--out={out_dir}/run"]), max_size=2))
    if pick == 1:
        return ["design", draw(st.sampled_from(APPS) | value)] + draw(sets) + [f"--out={out_dir}/coeffs.py"]
    if pick == 2:
        return ["monitor", "--set-param=" + draw(value), "--url=" + draw(st.sampled_from(["udpin:127.0.0.1:0", "x"]))]
    if pick == 3:
        what = draw(st.sampled_from(["roll", "spin"]))
        keys = ["q_psf", "y0_ft", "alpha_t_deg", "F0_lbf", "nosuch"] if what == "roll" else \
            ["U_mps", "actuator_hz", "M_delta_nm_rad", "roll_hz", "gains", "nosuch"]
        return ["analyze", what] + draw(st.lists(st.tuples(st.sampled_from(keys), value | NUMBERS.map(str)
                                                            | st.lists(NUMBERS.map(str), min_size=1, max_size=3).map(",".join))
                                                  .map(lambda t: "--set=" + "=".join(t)), max_size=3))
    if pick == 4:
        return [draw(st.sampled_from(["replay", "export"])), f"{out_dir}/{draw(value)}"]
    return draw(st.lists(WORDS | value, max_size=5))


@fuzz_settings(80, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
@example(data=None)
@example(data="newline")  # found: a RUN_DIR holding a newline gave a two-line error
def test_hil_never_tracebacks(tmp_path, monkeypatch, data):
    monkeypatch.setattr(run_cmd, "parse_spec", _after(run_cmd.parse_spec))
    monkeypatch.setattr(design_cmd, "_design_values", _after(design_cmd._design_values))
    monkeypatch.setattr(monitor_cmd, "open_connection", _stop)
    monkeypatch.setattr(spin_analysis, "analyze", _after(spin_analysis.analyze))
    if data is None:
        argv = ["run", "rv_roll_fig22", "--set=control.pa=nan"]
    elif data == "newline":
        argv = ["replay", f"{tmp_path}/\n"]
    else:
        argv = data.draw(hil_argv(str(tmp_path)))
    out, err = io.StringIO(), io.StringIO()
    with bounded(20.0), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except Accepted:
            event(f"hil {argv[0]}: accepted")
            return
        except SystemExit as exc:  # argparse's own --help / --version
            assert exc.code == 0, (argv, err.getvalue())
            return
    text = err.getvalue()
    event(f"hil: exit {status}")
    if status == 2:
        assert one_line(text) and text.startswith("hil: error: "), (argv, text)
    else:
        assert status in (0, 1), (argv, status, text)
