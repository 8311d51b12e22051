"""Review 15b (issue 15, "a deadline miss ... as a scenario criterion (`max_deadline_miss_fraction`)"):
a campaign judges the criterion as no `hil run` does.

`hil run` judges `max_deadline_miss_fraction = F` as "the summary's `deadline_miss_fraction` <= F"
(``tools/run_cmd.py`` ``deadline_criterion``). A campaign row is judged by
``tools/campaign/execute.py`` ``judge``, which hands every scenario criterion to
``tools.summary.check_criteria``: that looks up a summary key named `max_deadline_miss_fraction`
(none exists) and compares it for equality with F, so the criterion fails on every row, however
few misses the row had (the in-process summary has no `deadline_miss_fraction` at all). The
README (Campaigns, `hil campaign --help`): rows are "judged as hil run judges them".

Reproduced: a copy of rv_roll_const_q with `max_deadline_miss_fraction = 1.0` under [criteria]
(the documented form; `hil run` of it passes the criterion:
tests/tools/test_review15_deadline_criterion.py), flown as one in-process campaign row:
``criteria["max_deadline_miss_fraction"]`` False, the row failed.
"""

from __future__ import annotations

from pathlib import Path

from tools import scenario

ROOT = Path(__file__).resolve().parents[2]


def _with_criterion(tmp_path, monkeypatch, line: str) -> str:
    # the loader takes the app from the file's place: <app>/scenarios/<name>.toml
    src = (ROOT / "plant_sim" / "rv_roll" / "scenarios" / "rv_roll_const_q.toml").read_text()
    assert "[criteria]\n" in src
    path = tmp_path / "rv_roll" / "scenarios" / "rv_roll_dl.toml"
    path.parent.mkdir(parents=True)
    path.write_text(src.replace("[criteria]\n", f"[criteria]\n{line}\n"))
    paths = scenario._paths()
    monkeypatch.setattr(scenario, "_paths", lambda: {**paths, "rv_roll_dl": path})
    return "rv_roll_dl"


def test_campaign_row_judges_the_deadline_criterion_as_hil_run_does(tmp_path, monkeypatch):
    from tools.campaign.execute import fly

    name = _with_criterion(tmp_path, monkeypatch, "max_deadline_miss_fraction = 1.0")
    row = {"run_id": "r15b-0", "scenario": name, "settings": {"run.duration_s": 0.05}}
    result = fly(row, "inprocess", {}, None)
    # 50 ticks in process: at most a few rate groups over budget, a fraction far below 1.0
    assert result["summary"]["deadline_misses"] <= 50
    assert result["criteria"].get("max_deadline_miss_fraction") is True, result["criteria"]
    assert result["passed"], result["criteria"]
