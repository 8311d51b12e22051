"""Review 11e: ``--resume`` with edited run criteria reports the earlier rows by their old verdicts.

Rows are matched by run_id, a hash of (scenario, settings, seed) (tools/campaign/runlist.py),
which the run criteria do not enter. Review 11c's fix leaves out of the report the rows "the
file as it is now" does not fly, and the README says "after a --resume with an edited file the
earlier version's rows are left out"; but a row whose run criteria changed keeps its run_id, so
it stays in, with the ``passed`` judged by the criteria it was flown under. The population then
mixes two sets of run criteria and the report calls the mixture the file's. Reproduced on
2329d34 (seed 000, 50 ms runs, whose ``roll_rate_max_rad_s`` is 19.35 rad/s): 2 rows flown with
``roll_rate_max_rad_s = [0, 25]`` (both pass), then the file tightened to ``[0, 15]`` (no run of
it can pass) and grown to 3 runs, ``--resume``: the third row fails, the two old ones still
pass, and ``fraction(pass) >= 0.5`` "ok (actual 0.666667)", exit 0. Only the CLI's stderr note
"differs ...; rows are matched by run_id" says anything.

What must hold: after that ``--resume`` the report does not judge the population by verdicts of
the old criteria: the resume is refused (exit 2, one line), or the criterion fails on rows judged
by the current file (exit 1, actual 0). Fails on 2329d34.
"""

from __future__ import annotations

from tools import cli
from tools.campaign import engine

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = {runs}
set = {{ "run.duration_s" = 0.05 }}
criteria = ["fraction(pass) >= 0.5"]
[run_criteria]
roll_rate_max_rad_s = [0.0, {top}]
"""


def _in_process_cluster(workers, scheduler):
    from distributed import Client
    return Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None), None


def test_a_resume_with_tightened_run_criteria_does_not_keep_the_old_verdicts(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(engine, "open_client", _in_process_cluster)   # no worker processes to start
    path = tmp_path / "c.toml"
    out = tmp_path / "out"
    path.write_text(FILE.format(runs=2, top=25.0))
    assert cli.main(["campaign", str(path), "--out", str(out)]) == 0     # 19.35 rad/s <= 25: both pass
    capsys.readouterr()
    path.write_text(FILE.format(runs=3, top=15.0))                       # no run can pass this file
    rc = cli.main(["campaign", str(path), "--out", str(out), "--resume"])
    text = capsys.readouterr()
    if rc == 2:
        assert len(text.err.strip().splitlines()) == 1
        return
    assert rc == 1 and "FAILED (actual 0)" in text.out, (
        f"exit {rc}: the report judged the edited file's population by the old verdicts:\n{text.out}")
