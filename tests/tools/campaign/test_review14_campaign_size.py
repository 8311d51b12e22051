"""Review of issue 14 ("Fuzzing every decoder": the campaign TOML loader, no hang, bounded time
per input). The campaign loader is not among the fuzz targets (tests/fuzz/test_fuzz_cli.py
fuzzes the scenario loader, --set, --param and hil argv only), and a campaign file with a
few extra zeros hangs it: a grid axis ``{ from, to, num = 1000000000 }`` makes ``spec.load``
build a list of 10^9 floats, and ``runs = 10^12`` makes ``hil campaign --dry-run`` build its
run list for minutes while its memory grows (measured: > 20 s and > 350 MB, killed). A user
expects a one-line refusal (exit 2) naming the size, as for every other bad campaign value
(tools/campaign/spec.py: "Every problem is a one-line UsageError").

Both tests fail on the code of 4e7521d with ``InputHung`` (the watchdog of tests/fuzz/budget.py,
kept short here so that the failing run stays small in memory: ~100 MB at most).
"""

from __future__ import annotations

import pytest

from tests.fuzz.budget import bounded
from tools import cli
from tools.campaign import spec
from tools.errors import UsageError

BOUND_S = 3.0
"""[C] chosen: a good 3-run campaign lists in ~2 s wall here (hil campaign --dry-run, mostly
start-up); refusing a size needs no work at all, so 3 s in-process is generous."""

HEAD = '[campaign]\nscenario = "rv_roll_const_q"\n'


def test_a_grid_axis_of_a_billion_points_is_refused_not_built(tmp_path):
    path = tmp_path / "big_grid.toml"
    path.write_text(HEAD + '[[sweep]]\nname = "big"\n'
                    'grid = { "vehicle.y0_ft" = { from = 0.002, to = 0.01, num = 1000000000 } }\n')
    with bounded(BOUND_S), pytest.raises(UsageError) as err:
        spec.load(path)
    assert "\n" not in str(err.value)


def test_dry_run_of_a_trillion_runs_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "many_runs.toml"
    path.write_text(HEAD + "runs = 1000000000000\n")
    with bounded(BOUND_S):
        rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, (rc, err)
