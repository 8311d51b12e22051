"""Fuzzing a campaign's run list against its scenario (issue 14, "Fuzzing every decoder": the
campaign TOML loader is ``spec.load`` *and* what ``hil campaign`` does next,
``runlist.build`` then ``runlist.check``; ``tools/campaign_cmd.py``).

Inputs: the campaign files of ``test_fuzz_campaign.campaign_text`` in its clean mode (well
typed, so most pass ``spec.load`` and reach the run list; their keys are rv_roll and rollout
settings, their values sane or beyond the scenario's ranges) and, a fifth of them, its dirty mode.

Properties: ``build`` returns within the bound or raises a one-line UsageError; the rows it
returns are as many as the format says (sweep points x ``runs``, or SALib's Sobol' design
without second-order indices, ``sobol_n`` x (D + 2)), at most ``spec.MAX_RUNS``, numbered in
order, each with the campaign's fixed settings, every dispersion's key with a value in its
support and the ``seed_key`` holding the row's seed. ``check`` then either accepts, and then
every row is a scenario whose every value is in range (``test_fuzz_cli.check_accepted``),
or refuses in one line; a refusal naming a row names the first row the scenario refuses.

Found and fixed (each pinned: ``SOBOL_HUGE``, ``@example(seed=822681)``): a Sobol' design over
``spec.MAX_RUNS`` passed ``spec.load`` (sobol_n = 2^40: a MemoryError traceback from SALib); a
draw rounded to 12 significant digits for its ``--set`` text fell outside its dispersion's
[lo, hi] (lo = -7.32613824168614, row value -7.32613824169), so a dispersion ending at a
scenario limit could make rows the scenario refuses.
"""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import event, example, given, strategies as st

from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.test_fuzz_campaign import campaign_text
from tests.fuzz.test_fuzz_cli import check_accepted
from tools import scenario as scenarios
from tools.campaign import runlist, spec
from tools.campaign.execute import setting_text
from tools.errors import UsageError

BOUND_S = 5.0
"""[C] chosen: a run list of ``ROW_CAP`` rows builds in ~0.1 s here and a check of
``CHECK_CAP`` rows (a scenario load each, one 50 ms probe flight) in ~0.5 s; 5 s is the
watchdog of every fuzz input (tests/fuzz/budget.py), generous on a shared machine."""
ROW_CAP = 2000
"""[C] chosen: larger (legal, up to ``spec.MAX_RUNS``) run lists cost time in proportion to
their size, not a hang; above this the input checks only that the size is within the bound."""
CHECK_CAP = 40
"""[C] chosen: ``check`` loads the scenario once per row; above this many rows only ``build``
is checked (the per-row load is the same code for row 1 and row 1000)."""

#: found by this fuzzing: sobol_n = 2^40 passed spec.load, then SALib's design raised
#: numpy's MemoryError (16 TiB) out of ``hil campaign --dry-run``: a traceback, not a usage error
SOBOL_HUGE = ('[campaign]\nscenario = "rv_roll_const_q"\n[dispersions]\n'
              '"vehicle.y0_ft" = { dist = "uniform", lo = 0.0, hi = 0.01 }\n'
              '[sensitivity]\nmethod = "sobol"\nsobol_n = 1099511627776\n')


def expected_rows(c: spec.Campaign) -> int:
    """The number of runs the format promises (spec.py's module docstring; SALib's
    ``sobol.sample`` with ``calc_second_order=False`` makes N (D + 2) rows)."""
    if c.sobol:
        return c.sensitivity["sobol_n"] * (len(c.dispersions) + 2)
    points = sum(math.prod(len(v) for v in s.axes.values()) for s in c.sweeps) if c.sweeps else 1
    return points * c.runs


def check_rows(c: spec.Campaign, rows: list) -> None:
    """Oracle of ``build`` (module docstring)."""
    assert [r.index for r in rows] == list(range(len(rows)))
    for r in rows:
        assert r.scenario == c.scenario
        for key, value in c.fixed.items():
            assert key in r.settings
        for d in c.dispersions:
            v = r.settings[d.key]
            if d.dist in ("choice", "list"):
                assert v in d.params["values"], (d, v)
            else:
                assert d.params.get("lo", -math.inf) <= v <= d.params.get("hi", math.inf), (d, v)
        if c.seed_key:
            assert r.settings[c.seed_key] == r.seed
        for key, value in r.point.items():
            if "." in key:
                assert r.settings[key] == value  # an axis is never also derived (spec.load)


def _loads(c: spec.Campaign, row) -> bool:
    try:
        scenarios.load(c.scenario, {k: setting_text(v) for k, v in row.settings.items()})
    except UsageError:
        return False
    return True


@fuzz_settings(250)
@given(seed=st.integers(0, 2**64 - 1), clean=st.integers(0, 4).map(bool))
@example(seed=0, clean=True)
@example(seed=822681, clean=True)  # found: a uniform draw rounded to 12 digits fell below its lo
def test_run_list_is_the_promised_size_and_checked_against_the_scenario(mem_dir, seed, clean):
    path = mem_dir / "fuzzed_runlist.toml"
    path.write_text(campaign_text(seed, clean=clean))
    event(_run_list(path))


def test_found_sobol_design_too_big_is_a_one_line_refusal(tmp_path):
    path = tmp_path / "sobol.toml"
    path.write_text(SOBOL_HUGE)
    with bounded(BOUND_S), pytest.raises(UsageError) as err:
        spec.load(path)
    assert "\n" not in str(err.value) and "runs" in str(err.value), str(err.value)


def _run_list(path) -> str:
    """Load, build and check the campaign at ``path`` under the oracles; the outcome."""
    with bounded(BOUND_S):
        try:
            c = spec.load(path)
        except UsageError:
            return "refused by spec.load"
        n = expected_rows(c)
        assert 1 <= n <= spec.MAX_RUNS, n
        if n > ROW_CAP:
            return f"accepted, over {ROW_CAP} rows: not built"
        try:
            rows = runlist.build(c)
        except UsageError as exc:
            assert "\n" not in str(exc) and str(exc).startswith(f"campaign {path.name}: "), str(exc)
            return "refused by runlist.build"
        assert len(rows) == n
        check_rows(c, rows)
        if n > CHECK_CAP:
            return f"built, over {CHECK_CAP} rows: not checked"
        try:
            runlist.check(c, rows)
        except UsageError as exc:
            text = str(exc)
            assert "\n" not in text and text.startswith(f"campaign {path.name}: "), text
            named = re.match(rf"campaign {re.escape(path.name)}: row (\d+) \(", text)
            if named:
                k = int(named.group(1))
                assert not _loads(c, rows[k]) and all(_loads(c, r) for r in rows[:k]), text
                return "row refused by the scenario"
            return "refused by runlist.check (not a row)"
        for r in rows:
            sc = scenarios.load(c.scenario, {k: setting_text(v) for k, v in r.settings.items()})
            check_accepted(sc.app, sc)
    return "run list accepted"
