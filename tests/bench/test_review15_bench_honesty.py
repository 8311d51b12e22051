"""Review 15 (issue 15, "in process (`tools/inprocess.py`, the campaign path) >= 50x real time for
rv_roll and >= 20x for rollout"): does `bench/bench_bench.py` measure the campaign path?

The campaign runs each point with its truth log (tools/campaign/execute.py
``in_process_summary``: ``InProcessRun(sc, csv_file)``, then reads the CSV for the metrics);
bench_bench's in-process figure (``_INPROCESS``) runs ``InProcessRun(scenario)`` with no truth
log at all. Its own stage table puts that row at 3.0 of 20.2 us per rv_roll tick (README
Benchmarks), so the README's "in process rv_roll 80x real time (aim 50x: met)" is the figure
of a cheaper path than the campaigns fly. The oracle here is the campaign's own call: both must
give InProcessRun a truth-log file.
"""

from __future__ import annotations

import importlib.util
import io
import sys
from pathlib import Path

import pytest

import tools.inprocess
from tools import scenario

ROOT = Path(__file__).resolve().parents[2]


class _Spy:
    """Stands in for InProcessRun: records the truth-log argument, runs nothing."""

    calls: list = []

    def __init__(self, sc, csv_file=None) -> None:
        _Spy.calls.append(csv_file)
        self.app = type("App", (), {"period_s": 1e-3})()
        self.ticks = 0

    def run(self, max_ticks=None) -> int:
        return 1000


def _bench_module():
    spec = importlib.util.spec_from_file_location("bench_bench_r15", ROOT / "bench" / "bench_bench.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_in_process_figure_writes_the_truth_log_as_the_campaign_does(monkeypatch):
    monkeypatch.setattr(tools.inprocess, "InProcessRun", _Spy)
    _Spy.calls = []
    from tools.campaign.execute import in_process_summary
    try:
        in_process_summary(scenario.load("rv_roll_const_q"), io.StringIO())
    except Exception:   # the spy has no codecs: only its constructor call matters here
        pass
    campaign = _Spy.calls[-1]
    assert campaign is not None, "the campaign path writes a truth log (the premise of this test)"

    bench = _bench_module()
    monkeypatch.setattr(sys, "argv", ["-c", "rv_roll_const_q"])
    _Spy.calls = []
    try:
        exec(compile(bench._INPROCESS, "_INPROCESS", "exec"), {"__name__": "__main__"})
    except AttributeError:  # the whole campaign row after the run: the spy has no codecs
        pass
    assert _Spy.calls and all(c is not None for c in _Spy.calls), \
        "bench_bench's in-process x real time runs without the truth log the campaign path writes"
