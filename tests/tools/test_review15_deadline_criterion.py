"""Review 15 (issue 15, "a deadline miss ... as a scenario criterion (`max_deadline_miss_fraction`)"):
the criterion is only tested as a function (tests/tools/test_realtime_setup.py), never from a
scenario file through `hil run`, and no scenario uses it.

Every other criterion of a scenario is a bool or ``[lo, hi]`` (tools/scenario.py); a user who
writes ``max_deadline_miss_fraction = [0, 0.001]`` gets the whole run flown, then a TypeError
traceback from ``deadline_criterion`` (``f"<= {max_fraction:g}"``) and **no summary.json**: the
run's results are lost. The README's contract: bad values are usage errors (exit 2, one line)
"checked before any directory is made or any process starts". Reproduction: a copy of
rv_roll_const_q.toml with that line under [criteria], `hil run` of it -> traceback, exit 1.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tools import cli, scenario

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


def test_a_range_for_the_deadline_criterion_is_a_usage_error_or_judged(tmp_path, monkeypatch, capsys):
    name = _with_criterion(tmp_path, monkeypatch, "max_deadline_miss_fraction = [0, 0.001]")
    out = tmp_path / "run"
    rc = cli.main(["run", name, "--duration", "0.05", "--no-plots", "--mavlink", "none", "--out", str(out)])
    if rc == 2:   # refused before anything starts
        assert not out.exists() and "max_deadline_miss_fraction" in capsys.readouterr().err
    else:         # or taken as a range and judged: the run's summary is written either way
        assert (out / "summary.json").is_file()


def test_a_fraction_criterion_from_a_scenario_file_is_judged(tmp_path, monkeypatch):
    # the documented form, end to end: a lockstep run's fsw runs its groups within budget or not,
    # either way the criterion is in the summary with the run's fraction (misses / fsw ticks)
    import json

    name = _with_criterion(tmp_path, monkeypatch, "max_deadline_miss_fraction = 1.0")
    out = tmp_path / "run"
    rc = cli.main(["run", name, "--duration", "0.05", "--no-plots", "--mavlink", "none", "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    c = s["criteria"]["max_deadline_miss_fraction"]
    assert rc == 0 and c["ok"] and c["actual"] == pytest.approx(s["deadline_misses"] / 50)
