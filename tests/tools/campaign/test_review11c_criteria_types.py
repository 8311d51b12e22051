"""Review 11c: a population criterion whose statistic cannot apply to its key's values.

Issue 11: bad campaign files refused with one line and exit 2. ``p50(scenario) <= 1`` (a
statistic over a text key) passes ``hil campaign --dry-run`` and the whole campaign flies; then
the report raises ``ValueError: could not convert string to float: 'rv_roll_const_q'`` as a
traceback, after every run (reproduced on 398f724: ``hil campaign FILE --workers 1`` exit 1,
traceback from ``population.Criterion.value``). ``fraction(KEY)`` is "of runs where a boolean
key is true" (tools/campaign/population.py) but takes a number too: ``fraction(roll_rate_max_rad_s)``
is the fraction of runs with a non-zero roll rate, silently. The probe flight of
``runlist.check`` knows each key's type; both must be refused there.
"""

from __future__ import annotations

import pytest

from tools import cli

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 2
seed = 3
set = {{ "run.duration_s" = 0.2 }}
collect = ["roll_rate_max_rad_s"]
criteria = ["{criterion}"]
[dispersions]
"vehicle.y0_ft" = {{ dist = "uniform", lo = 0.002, hi = 0.008 }}
"""


@pytest.mark.parametrize("criterion", ["p50(scenario) <= 1.0", "max(fault_safe_state) <= 1.0",
                                       "fraction(roll_rate_max_rad_s) >= 0.5"])
def test_a_statistic_that_does_not_fit_its_key_is_refused_in_one_line(tmp_path, capsys, criterion):
    path = tmp_path / "c.toml"
    path.write_text(FILE.format(criterion=criterion))
    rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err
    assert rc == 2, f"{criterion!r} accepted"
    assert len(err.strip().splitlines()) == 1 and criterion.split("(")[1].split(")")[0] in err
