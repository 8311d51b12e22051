"""Review 11e: a ``wilson_lo`` criterion that the campaign's own number of runs can never meet is
accepted (and the docs advertise one).

Fix 11d added ``wilson_lo(KEY)``, the lower end of the 95 % Wilson interval, and refuses
"population criteria that can never hold" (README, Campaigns). But the lower end of the Wilson
interval of n passes out of n runs is n / (n + z^2), z = 1.96 (Wilson, JASA 1927; scipy's
``binomtest(...).proportion_ci(method="wilson")`` below is the oracle): below 1 for every n, so
``wilson_lo(pass) >= X`` can never hold unless n >= z^2 X / (1 - X). The docstrings' own example,
``wilson_lo(pass) >= 0.997`` (tools/campaign/population.py, tools/campaign/spec.py), needs
1,277 runs; the 1000-run roll-out dispersion campaign it is written for tops out at 0.99617 if
every run passes. Such a file is flown for an hour and fails its criterion whatever the
controller does. Reproduced on 2329d34 with 100 runs and ``wilson_lo(pass) >= 0.97`` (at most
0.9630 at 100 of 100): ``--dry-run`` lists the 100 runs, exit 0.

``wilson_lo(pass) >= 1`` can never hold for any number of runs (n / (n + z^2) < 1), and is
accepted at load too, where ``fraction(pass) >= 1.5`` is refused (review 11d).

What must hold: the campaign is refused in one line, exit 2 (its runs are known once the run list
is built; the limit 1 at load). Both fail on 2329d34.
"""

from __future__ import annotations

from scipy.stats import binomtest

from tools import cli

RUNS, LIMIT = 100, 0.97
FILE = f"""
[campaign]
scenario = "rv_roll_const_q"
runs = {RUNS}
set = {{ "run.duration_s" = 0.05 }}
criteria = ["wilson_lo(pass) >= {LIMIT}"]
"""


def test_a_wilson_lo_limit_out_of_reach_of_the_campaigns_runs_is_refused(tmp_path, capsys):
    best = binomtest(RUNS, RUNS).proportion_ci(0.95, method="wilson").low   # every run passes
    assert best < LIMIT                                                    # 0.9630: never holds
    path = tmp_path / "c.toml"
    path.write_text(FILE)
    rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, (
        f"exit {rc}: wilson_lo(pass) >= {LIMIT} accepted for {RUNS} runs, whose best is {best:.4f}")


def test_wilson_lo_at_least_1_is_refused_at_load(tmp_path, capsys):
    assert binomtest(10**6, 10**6).proportion_ci(0.95, method="wilson").low < 1.0   # never 1
    path = tmp_path / "c.toml"
    path.write_text(FILE.replace(f">= {LIMIT}", ">= 1.0"))
    rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, f"exit {rc}: wilson_lo(pass) >= 1.0 accepted"
