"""The campaign's in-process truth log as numbers (plant_sim.truth_log.TruthLog) against the text
log it replaces: the same timeseries.csv bytes, the same columns read back, the same metrics.

The oracle is the text path every ``hil run`` takes (the model IO's printf row, parsed back by
``tools.summary.load_timeseries``), flown alongside in this process."""

from __future__ import annotations

import io

from plant_sim.truth_log import TruthLog
from tools import scenario
from tools.campaign.execute import in_process_summary
from tools.inprocess import InProcessRun
from tools.summary import load_timeseries

#: 2.5 s of the chapter-5 roll-out: touchdown, spin-up, brake-on at 2 s, antiskid braking
SETTINGS = {"run.duration_s": "2.5"}


def test_a_numeric_roll_out_log_is_the_text_log_and_reads_back_the_same():
    sc = scenario.load("rollout_normal", SETTINGS)
    text, numbers = io.StringIO(), TruthLog()
    InProcessRun(sc, text).run()
    InProcessRun(sc, numbers).run()
    assert numbers.columns, "the roll-out model stores its rows as numbers"
    assert numbers.csv_text() == text.getvalue()
    want = load_timeseries(io.StringIO(text.getvalue()))
    have = numbers.timeseries()
    assert list(have) == list(want)
    for name in want:  # bit for bit, -0.0 told from 0.0
        assert have[name].tobytes() == want[name].tobytes(), name


def test_the_campaign_row_has_the_text_logs_metrics():
    sc = scenario.load("rollout_normal", SETTINGS)
    a = in_process_summary(sc, io.StringIO())
    b = in_process_summary(sc, TruthLog())
    assert "max_nose_wheel_deviation_m" in a  # the metrics were computed (not only counters)
    for s in (a, b):
        s.pop("deadline_misses")  # rate groups over their wall-clock budget: timing, not computed
    assert a == b  # every other key, every value


def test_a_roll_out_row_in_process_equals_its_row_over_the_bus():
    # the numeric log's row against hil run's (two processes over localbus, its timeseries.csv
    # written as text and parsed back): the same truth-log bytes and the same figures
    from tools.campaign.execute import fly

    row = {"run_id": "truthlog", "scenario": "rollout_normal", "settings": {"run.duration_s": 2.5}}
    inproc, bus = fly(row, "inprocess", {}, None), fly(row, "bus", {}, None)
    assert (inproc["how"], bus["how"]) == ("inprocess", "bus")
    assert inproc["timeseries_sha256"] == bus["timeseries_sha256"]
    # not compared: the wall-clock deadline counts (failures_declared is: the in-process row reads
    # the fsw's events from its app as the bus row reads them from fsw_stats.json)
    skip = {"deadline_misses", "deadline_miss_fraction"}
    common = (set(inproc["summary"]) & set(bus["summary"])) - skip
    assert {"max_nose_wheel_deviation_m", "stop_distance_m", "wheel_lock_events", "failures_declared"} <= common
    assert {k: inproc["summary"][k] for k in common} == {k: bus["summary"][k] for k in common}
    # and so the same verdict on every criterion of the scenario (failures_declared = [0, 0] failed
    # in process before: the row had no fsw events, None)
    # (a 2.5 s row does not stop: it fails `stopped` both ways)
    assert inproc["criteria"] == bus["criteria"] and inproc["passed"] == bus["passed"]
    assert inproc["criteria"]["failures_declared"] and inproc["summary"]["failures_declared"] == 0
