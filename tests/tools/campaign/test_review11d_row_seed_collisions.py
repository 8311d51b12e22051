"""Review 11d: row seeds of 31 bits collide, so a plain Monte Carlo campaign repeats rows.

``runlist.row_seed`` keeps 31 bits of a hash of (campaign seed, sweep, point, draw), and a row's
dispersions are drawn from ``default_rng(that seed)``: two draws of one sweep point whose seeds
collide get the same values, the same settings and the same run_id. By the birthday bound n
draws collide with probability about n^2 / 2^32: 2e-4 at 1000 runs, 2 % at 10^4, and at 10^5
(a tenth of ``spec.MAX_RUNS``) three pairs are expected. ``runlist.build`` then refuses the
campaign with a message that blames the file ("rows repeat another row exactly (a list/choice
dispersion without a seed_key, or a repeated grid value)"), which has neither.

Reproduced on 440f690: ``runs = 1000``, ``seed = 972``, one uniform dispersion of
``vehicle.y0_ft``: ``hil campaign --dry-run`` refuses it (draws 388 and 897 share a
seed, so their y0 too); campaign seed 1 has 3 colliding pairs among 10^5 draws. The test
builds the 1000-run file and requires every row's draw to differ (continuous dispersion: equal
values only from a repeated seed). Fails on 440f690 with that UsageError.
"""

from __future__ import annotations

from tools.campaign import runlist, spec

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1000
seed = 972
set = { "run.duration_s" = 0.05 }
[dispersions]
"vehicle.y0_ft" = { dist = "uniform", lo = 0.002, hi = 0.008 }
"""


def test_a_thousand_draws_of_a_continuous_dispersion_are_a_thousand_rows(tmp_path):
    path = tmp_path / "mc.toml"
    path.write_text(FILE)
    rows = runlist.build(spec.load(path))
    assert len({r.settings["vehicle.y0_ft"] for r in rows}) == 1000
