"""README "Replay and export": what ``hil replay`` compares, and what the stored reference runs
are. The comparison is checked on frames built with the bench's E2E codec (a fresh codec per
side, so alive counters agree), one signal changed at a time.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from interfaces.can.codec import E2ECodec, dbc_path
from tools.replay_cmd import _differences

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"
ACK = {"HEALTH": 0, "TICK": 7, "EXEC_US": 120}
VALVE = {"MODE": 1, "VALVE": 0}


def _pair(name: str, want: dict, got: dict) -> list[str]:
    a = E2ECodec(dbc_path("rv_roll")).encode(name, dict(want))
    b = E2ECodec(dbc_path("rv_roll")).encode(name, dict(got))
    return _differences(E2ECodec(dbc_path("rv_roll")), a, b)


def test_identical_frames_agree():
    assert _pair("VALVE_CMD", VALVE, VALVE) == [] and _pair("FSW_ACK", ACK, ACK) == []


@pytest.mark.parametrize("signal, value", [("VALVE", -1), ("VALVE", 1), ("MODE", 2)])
def test_every_actuator_signal_is_compared(signal, value):
    diff = _pair("VALVE_CMD", VALVE, {**VALVE, signal: value})
    assert any(d.startswith(f"VALVE_CMD.{signal}: recorded {VALVE[signal]}, replayed {value}") for d in diff), diff


@pytest.mark.parametrize("bit", [0, 1, 2])
def test_ack_health_bits_0_to_2_and_tick_are_compared(bit):
    assert _pair("FSW_ACK", ACK, {**ACK, "HEALTH": 1 << bit}) == [f"FSW_ACK.HEALTH: recorded 0, replayed {1 << bit}"]
    assert _pair("FSW_ACK", ACK, {**ACK, "TICK": 8}) == ["FSW_ACK.TICK: recorded 7, replayed 8"]


def test_ack_exec_time_and_deadline_bit_are_not_compared():
    # README: "its EXEC_US and the deadline bit are wall-clock facts"
    assert _pair("FSW_ACK", ACK, {**ACK, "EXEC_US": 4000, "HEALTH": 0x8}) == []


@pytest.mark.parametrize("app, scenario, seconds", [("rv_roll", "rv_roll_const_q", 0.4),
                                                    ("rollout", "rollout_normal", 2.3)])
def test_stored_reference_runs_are_what_the_readme_says(app, scenario, seconds):
    # README: "0.4 s of rv_roll_const_q, 2.3 s of rollout_normal through touchdown and brake-on"
    s = json.loads((FIXTURES / app / "summary.json").read_text())
    assert s["scenario"] == scenario and s["completed"] and s["mode"] == "lockstep"
    assert s["ticks"] == round(seconds * 1000) and s["sim_time_s"] == pytest.approx(seconds)
    if app == "rollout":
        assert s["max_brake_pressure_bar"] > 100  # the brakes came on (at 2 s) within the run
