"""The rv_roll truth-log row formatted in two parts (``RvRollIO.prepare_row`` while the fsw runs the
tick, the command added by ``advance``: the lockstep plant node's path) is the same text as the
row formatted whole (``advance`` alone: the in-process path, ``tools.inprocess``), tick for tick.

Oracle: the whole-row format ``_ROW``, the CSV's format before the split, on a second model fed
the same settings and commands. Hypothesis draws the settings that move every column (initial
roll rate, gyro noise and delay, thrust lag and dead time, the constant q' and V) and a command
sequence that includes the 2-bit field's non-command -2 and every mode."""

from __future__ import annotations

import io

from hypothesis import given, settings, strategies as st

from interfaces.can.codec import E2ECodec, dbc_path
from plant_sim.rv_roll import io as rv_io
from plant_sim.settings import resolve

PERIOD_S = 1e-3
CODEC = E2ECodec(dbc_path("rv_roll"), rx_names=rv_io.RX_NAMES)  # (only its scales are read)


def _model(overrides: dict) -> tuple[rv_io.RvRollIO, io.StringIO]:
    values = resolve(rv_io.SETTINGS, overrides)
    csv = io.StringIO()
    return rv_io.build(values, PERIOD_S, csv, CODEC), csv


@settings(max_examples=15, deadline=None)
@given(p0=st.floats(-200.0, 200.0), noise=st.sampled_from([0.0, 0.01, 0.5]),
       delay=st.sampled_from([0.0, 0.003]), tau=st.sampled_from([0.0, 0.01, 0.05, 0.2]), dead=st.sampled_from([0.0, 0.002]),
       q=st.floats(0.0, 2e5), v=st.floats(100.0, 4e4),
       commands=st.lists(st.tuples(st.integers(-2, 1), st.integers(0, 7)), min_size=1, max_size=60))
def test_split_row_is_the_whole_row(p0, noise, delay, tau, dead, q, v, commands):
    overrides = {"vehicle.p0_rad_s": p0, "sensor.noise_rad_s": noise, "sensor.delay_s": delay,
                 "thruster.tau_s": tau, "thruster.dead_time_s": dead, "env.profile": "constant",
                 "env.q_psf": q, "env.V_fps": v, "sensor.seed": 7, "run.duration_s": 0.1}
    split, split_csv = _model(overrides)
    whole, whole_csv = _model(overrides)
    for k, (u, mode) in enumerate(commands):
        for m in (split, whole):
            m.sensor_frames(k)
        split.prepare_row(k)  # before the command, as the lockstep node calls it
        for m in (split, whole):
            m.on_input("VALVE_CMD", {"VALVE": u, "MODE": mode})
            m.advance(k)
    assert split_csv.getvalue() == whole_csv.getvalue()
    assert split_csv.getvalue().count("\n") == len(commands) + 1  # the header and one row a tick


def test_a_row_prepared_for_another_tick_is_not_used():
    # the node prepares tick k; advance(k + 1) without a prepare formats its row whole
    split, split_csv = _model({"env.profile": "constant", "run.duration_s": 0.01})
    whole, whole_csv = _model({"env.profile": "constant", "run.duration_s": 0.01})
    for k in range(3):
        for m in (split, whole):
            m.sensor_frames(k)
        if k == 0:
            split.prepare_row(0)
        for m in (split, whole):
            m.on_input("VALVE_CMD", {"VALVE": 1, "MODE": 2})
            m.advance(k)
    assert split_csv.getvalue() == whole_csv.getvalue()
