"""Seed 003 closed loop (float reference controller + 6-DOF plant): the level-flight roll and
sideslip manoeuvres of section 7 against the ideal second-order model and the design notes'
section 4 thresholds (recalibrated on these 6-DOF runs where stated)."""

import math

import numpy as np
import pytest

from plant_sim.mrv.settings import MrvSettings
from tools.mrv import sim


@pytest.fixture(scope="module")
def roll():
    return sim.run("roll90")


@pytest.fixture(scope="module")
def sideslip():
    return sim.run("sideslip")


def test_ideal_model_is_the_critically_damped_second_order():
    # unit step, zeta = 1: x = 1 - (1 + wn t) e^{-wn t}; t90 = 3.8897 / wn
    t = np.arange(0.0, 3.0, 0.005)
    wn = 4.0
    x = sim.ideal_model(t, np.ones((t.size, 1)), np.full(t.size, wn), np.zeros(1))[:, 0]
    np.testing.assert_allclose(x, 1 - (1 + wn * t) * np.exp(-wn * t), atol=1e-9)
    assert t[np.argmax(x >= 0.9)] == pytest.approx(3.8897 / wn, abs=0.005)


def test_roll_90_then_minus_45(roll):
    # notes section 4, Figure 7-10 "clean": t90 within 0.8-1.3 x the model's 3.89 / wn,
    # overshoot <= 3 deg; no saturation; altitude held within 600 ft
    m = roll.metrics
    for step in m["steps"]:
        assert 0.8 <= step["t90_s"] / step["t90_model_s"] <= 1.3
        assert step["overshoot_deg"] <= 3.0
    assert [s["to_deg"] for s in m["steps"]] == [90.0, -45.0]
    assert m["saturated_frac"] == 0.0
    assert m["h_excursion_ft"] < 600.0
    # alpha and beta follow their (guidance) commands through the rolls: the lift moves
    # from alpha to beta as the cruciform body rolls (at phi = 90 deg alpha -> 0, beta -> the
    # level-flight angle), so the notes' "excursion <= 1 deg" is read as tracking vs model
    assert max(m["tracking_max_deg"][1:]) < 0.5
    k90 = int(round(4.0 / sim.TICK_S))
    assert abs(math.degrees(roll.x[k90, 1])) < 0.2
    assert math.degrees(roll.x[k90, 2]) == pytest.approx(math.degrees(roll.x[0, 1]), abs=0.3)
    # roll itself leads the critically damped model (the inner-loop lag makes the closed
    # loop's poles a slightly underdamped pair): max 6.6 deg at 185 deg/s, 7 % of the step
    assert m["tracking_max_deg"][0] < 0.1 * 135.0


def test_sideslip_plus_10_then_minus_15(sideslip):
    # notes section 4: t90 within 0.8-1.3 x model; overshoot <= 1.5 deg; roll excursion
    # <= 2 deg ("no undesirable coupling between the lateral and roll axes", section 8);
    # elevons saturated <= 1 % of the time
    m = sideslip.metrics
    for step in m["steps"]:
        assert 0.8 <= step["t90_s"] / step["t90_model_s"] <= 1.3
        assert step["overshoot_deg"] <= 1.5
        assert step["excursion_deg"]["phi"] <= 2.0
    assert m["saturated_frac"] <= 0.01
    assert m["tracking_max_deg"][1] < 0.2  # alpha undisturbed
    assert m["h_excursion_ft"] < 600.0


def test_sideslip_with_10_hz_actuators(sideslip):
    # Figure 7-14 "impressive": alpha error <= nominal + 0.2 deg; same step response
    slow = sim.run("sideslip", MrvSettings.from_overrides({"actuator.wn_hz": 10.0}))
    assert slow.metrics["tracking_rms_deg"][1] <= sideslip.metrics["tracking_rms_deg"][1] + 0.2
    for a, b in zip(slow.metrics["steps"], sideslip.metrics["steps"]):
        assert a["t90_s"] == pytest.approx(b["t90_s"], rel=0.1)
        assert a["overshoot_deg"] <= 1.5


@pytest.mark.parametrize("item, says", [
    ("abc", "expected KEY=VALUE"),
    ("nope.x=1", "unknown key 'nope.x'"),
    ("entry.gamma_deg=nan", "is not finite"),
])
def test_main_refuses_a_bad_set_in_one_line(item, says, capsys):
    # a developer tool, but a user mistake is still one line and exit 2 (it raised ValueError)
    from tools.mrv.sim import main

    assert main(["roll90", "--set", item]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1
