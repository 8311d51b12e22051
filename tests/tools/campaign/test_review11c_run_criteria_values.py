"""Review 11c: run criteria that no run can meet, or that raise in every worker, are accepted.

Issue 11: bad campaign files refused with one line and exit 2. ``spec._check_run_criteria``
checks only the form (bool, a value, or a two-element list). On 398f724 ``hil campaign --dry-run``
accepts (exit 0):

* ``roll_rate_max_rad_s = ["a", 1]``: every row raises ``TypeError: '<=' not supported between
  instances of 'str' and 'float'`` in ``execute.fly`` (``check_criteria``): the campaign flies
  every row, Dask logs each task's traceback, every row is "lost" and none written, and the
  command ends ``hil: error: DIR: no campaign results there (no results.parquet)``, exit 2
  (not 3, and without its "--resume flies them" line; with one row written it would be exit 3
  and a ``--resume`` that loses them again);
* ``roll_rate_max_rad_s = [30, 1]``: lo above hi, every run fails;
* ``roll_rate_max_rad_s = "fast"``: a text against a number (the probe flight of
  ``runlist.check`` reports it as a number), every run fails.
"""

from __future__ import annotations

import pytest

from tools import cli

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 2
set = {{ "run.duration_s" = 0.2 }}
collect = ["roll_rate_max_rad_s"]
[run_criteria]
roll_rate_max_rad_s = {want}
"""


@pytest.mark.parametrize("want", ['["a", 1]', "[30, 1]", '"fast"'], ids=["text_bound", "lo_above_hi", "text_value"])
def test_a_run_criterion_no_run_can_meet_is_refused(tmp_path, capsys, want):
    path = tmp_path / "c.toml"
    path.write_text(FILE.format(want=want))
    rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err
    assert rc == 2, f"roll_rate_max_rad_s = {want} accepted"
    assert len(err.strip().splitlines()) == 1 and "roll_rate_max_rad_s" in err
