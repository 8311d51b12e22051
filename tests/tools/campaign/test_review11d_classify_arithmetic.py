"""Review 11d: a ``[classify]`` rule whose arithmetic fails on one run aborts the campaign.

``engine.classify`` skips a rule that reads a key the run lacks (KeyError) or compares values
of different types (TypeError), but not one whose arithmetic fails: a ratio such as
``total_impulse_lbf_s / wrong_way_firings > 1`` (a natural "wasteful cycle" class) divides by
zero in every run without a wrong-way firing. Reproduced on 440f690 with 3 runs of
rv_roll_const_q: the first finished run's record raises ``ZeroDivisionError: float division by
zero`` in the client (a traceback; no row is written, ``--resume`` meets it again), after the
run was flown. ``2 ** wrong_way_firings`` overflows the same way for a large count.

A run for which a rule cannot be evaluated must be classified by the next rule (as for a
missing key), never stop the campaign. Fails on 440f690 with ZeroDivisionError.
"""

from __future__ import annotations

import pytest

from tools.campaign import engine, spec

FILE = """
[campaign]
scenario = "rv_roll_const_q"
[classify]
wasteful = "total_impulse_lbf_s / wrong_way_firings > 1"
huge = "10.0 ** wrong_way_firings > 1"
ok = "true"
"""


@pytest.mark.parametrize("summary, want", [
    ({"total_impulse_lbf_s": 48.0, "wrong_way_firings": 0}, "ok"),       # 48 / 0: no class from the ratio
    ({"total_impulse_lbf_s": 48.0, "wrong_way_firings": 4}, "wasteful"),  # 48 / 4 = 12 > 1
    ({"total_impulse_lbf_s": 0.0, "wrong_way_firings": 400}, "ok"),      # 10.0 ** 400 overflows a float
])
def test_a_rule_that_cannot_be_evaluated_for_a_run_falls_through(tmp_path, summary, want):
    path = tmp_path / "c.toml"
    path.write_text(FILE)
    assert engine.classify(spec.load(path), summary) == want
