"""Review 11d: ``hil campaign FILE --runs N`` escapes the campaign size limit.

``spec.load`` refuses a file asking for more than ``spec.MAX_RUNS`` runs in one line (review 14:
``test_review14_campaign_size.py``), but ``--runs N`` replaces ``c.runs`` after that check
(tools/campaign_cmd.py), so ``--runs 100000000`` (a typo of a few zeros) makes even
``--dry-run`` build its run list in memory: reproduced on 440f690 with a 2-run file,
``hil campaign one.toml --dry-run --runs 100000000``: 12 GB resident after a few minutes on the
shared machine, killed. A user expects the file's refusal: one line, exit 2, at once.

Fails on 440f690 with ``InputHung`` (the watchdog of tests/fuzz/budget.py; kept short so the
failing run stays small in memory).
"""

from __future__ import annotations

from tests.fuzz.budget import bounded
from tools import cli
from tools.campaign import spec

BOUND_S = 3.0
"""[C] chosen: refusing a size needs no work at all (review 14's bound for the file's own limit)."""


def test_runs_option_beyond_the_campaign_limit_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "two_runs.toml"
    path.write_text('[campaign]\nscenario = "rv_roll_const_q"\nruns = 2\n')
    with bounded(BOUND_S):
        rc = cli.main(["campaign", str(path), "--dry-run", "--runs", str(spec.MAX_RUNS * 1000)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, (rc, err)
