"""``fsw/param_schedule.py`` and the record ``hil replay`` re-flies: an in-flight parameter change
is recorded with the tick after whose rate groups the app applied it (``FlightApp.param_changes``,
``fsw_stats.json`` ``param_changes``), and ``--param-at TICK:ID=VALUE`` applies it at that same
point, so a replayed run flies the recorded values tick by tick."""

from __future__ import annotations

import pytest

from fsw import param_schedule
from fsw.apps.rv_roll import app as rv
from fsw.main import app_module, app_names, build
from interfaces.can.codec import E2ECodec, dbc_path


def _app():
    return rv.build(rv.new_param_table(), None, E2ECodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES))


@pytest.mark.parametrize("name", app_names())
def test_the_record_names_the_executives_tick_in_every_app(name):
    # mrv's own tick is set by its 200 Hz group (every 5th base tick): the record must still say
    # the base tick the change was applied after, here 7, not the group's last tick 5
    params = app_module(name).new_param_table()
    app, _ = build(name, params, None)
    for k in range(7):
        app.executive.run_tick(k)
    assert app.params.set("TLM_HZ", 25.0) is None  # TLM_HZ: every app's telemetry rate, a flight parameter
    app.executive.run_tick(7)
    assert app.param_changes == [(7, {"TLM_HZ": 25.0})]


def test_parse_groups_changes_by_tick_and_refuses_bad_items():
    assert param_schedule.parse(["245:CTRL_PD=27", "245:CTRL_PC=21", "7:TLM_HZ=10"]) == \
        {245: {"CTRL_PD": "27", "CTRL_PC": "21"}, 7: {"TLM_HZ": "10"}}
    for bad in ("CTRL_PD=27", "x:CTRL_PD=27", "-1:CTRL_PD=27", "5:CTRL_PD", "5:=3"):
        with pytest.raises(ValueError, match="TICK:ID=VALUE"):
            param_schedule.parse([bad])


def test_a_change_in_flight_is_recorded_with_its_tick():
    app = _app()
    start = app.params_start
    assert start["CTRL_PD"] == 25.0  # rv_roll's default pd (seed 000: 25 rad/s)
    for k in range(3):
        app.executive.run_tick(k)
    assert app.params.set("CTRL_PD", 27.0) is None  # as a PARAM_SET read during tick 3
    for k in range(3, 6):
        app.executive.run_tick(k)
    assert app.param_changes == [(3, {"CTRL_PD": 27.0})]
    assert app.params_start == start  # the start values stay what the first tick flew


def test_the_schedule_applies_the_change_at_the_recorded_tick():
    app = _app()
    param_schedule.install(app, {4: {"CTRL_PD": "27"}})
    for k in range(4):
        app.executive.run_tick(k)
    assert app.params.get("CTRL_PD") == 25.0 and app.param_changes == []
    app.executive.run_tick(4)
    assert app.params.get("CTRL_PD") == 27.0
    assert app.param_changes == [(4, {"CTRL_PD": 27.0})]  # the same record as the original run


def test_a_refused_scheduled_change_stops_with_the_reason():
    app = _app()
    param_schedule.install(app, {1: {"CTRL_PD": "5"}})  # pd below pc: the app's cross-check refuses
    app.executive.run_tick(0)
    with pytest.raises(ValueError, match="--param-at 1: "):
        app.executive.run_tick(1)
