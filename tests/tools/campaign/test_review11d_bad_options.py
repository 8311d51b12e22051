"""Review 11d: bad ``hil campaign`` input that is not refused in one line with exit 2.

Common standard: "clear one-line errors for bad input (exit 2, no traceback)". Reproduced on
440f690:

* ``--out FILE`` (an existing file, not a directory): after the run list and the probe flight,
  a traceback ending ``FileExistsError: [Errno 17] File exists``;
* ``--resume`` without ``--out``: nothing to resume, yet accepted: the whole campaign is flown
  again into a new ``runs/campaign-NAME-<time>`` directory (the user meant the earlier one);
* population criteria no population can meet, or that always hold, accepted at load:
  ``fraction(pass) >= 1.5`` (a fraction is within [0, 1]) and ``p99(KEY) <= 1e999`` (the limit
  parses to inf). Review 11c refused their run-criteria counterparts (a [lo, hi] no run can be
  within: ``test_review11c_run_criteria_values.py``), not these.
"""

from __future__ import annotations

import pytest

from tools import cli
from tools.campaign import spec
from tools.errors import UsageError

GOOD = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def _one_line_exit_2(capsys, argv) -> None:
    rc = cli.main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, (rc, err)


def test_out_that_is_a_file_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(GOOD)
    target = tmp_path / "not_a_dir"
    target.write_text("x")
    _one_line_exit_2(capsys, ["campaign", str(path), "--out", str(target)])


def test_resume_without_out_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)   # on the faulty code the campaign is flown here, into runs/
    path = tmp_path / "c.toml"
    path.write_text(GOOD)
    _one_line_exit_2(capsys, ["campaign", str(path), "--resume"])


@pytest.mark.parametrize("criterion", ["fraction(pass) >= 1.5", "fraction(pass) < 0",
                                       "p99(roll_rate_max_rad_s) <= 1e999"])
def test_a_population_criterion_that_cannot_fail_or_cannot_hold_is_refused(tmp_path, criterion):
    path = tmp_path / "c.toml"
    path.write_text(GOOD + f"criteria = [{criterion!r}]\n".replace("'", '"'))
    with pytest.raises(UsageError) as err:
        spec.load(path)
    assert "\n" not in str(err.value)
