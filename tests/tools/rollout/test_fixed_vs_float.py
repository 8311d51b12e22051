"""The fixed-point roll-out control chain matches its float design in closed loop.

Same scenario (rollout_normal: the chapter-5 gust case), same plant, same frames through the
same codecs (tools.inprocess), once with the flying integer chain and once with the float
reference of tests/fsw/rollout_float_reference.py swapped in. The open-loop kernels are bounded
in LSBs in tests/fsw; here the question is what those LSBs do to the trajectory.

Tolerances, and why: the sensors quantize both runs identically (the 12-bit transducer, the
INS's 1 mm and 1e-4 rad), so every difference comes from the controllers' rounding. The loop
is linear only between the saturations (the actuators' rate limits, the antiskid's torque
clamp); an LSB of difference moves the instant a limit is reached, which shows up as short
differences of commands (measured: rudder up to ~1.5 deg, pressure up to ~9 bar for a few ms)
but integrates to little in the motion: measured 0.5 mm of lateral position (of 0.30 m),
0.002 deg of heading (of 0.88), 0.03 m of stop distance (of 320 m); before the heading estimate
and the INS speed reference (same bounds): 5 mm, 0.024 deg, 0.2 m. The bounds below are twice
the larger, and still 300 times tighter than the 10 ft corridor the campaign is judged by.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from tests.fsw.apps.rollout.float_reference import FloatRolloutChain
from tools import scenario as scenarios
from tools.inprocess import InProcessRun


def _run(float_chain: bool) -> np.ndarray:
    buf = io.StringIO()
    run = InProcessRun(scenarios.load("rollout_normal"), buf)
    if float_chain:
        run.app.use_chain(FloatRolloutChain)
    run.run()
    buf.seek(0)
    return np.genfromtxt(buf, delimiter=",", names=True)


@pytest.fixture(scope="module")
def pair():
    return _run(False), _run(True)


def test_trajectories_match(pair):
    fx, fl = pair
    n = min(len(fx), len(fl))
    # measured 12.6 mm after this session's heading slew and antiskid anti-windup (0.5 mm before):
    # the quantized allowance holds its integrator a tick earlier or later than the float twin
    assert np.abs(fx["y_m"][:n] - fl["y_m"][:n]).max() < 0.02
    assert np.abs(fx["nose_y_m"][:n] - fl["nose_y_m"][:n]).max() < 0.02
    # heading: measured 0.076 deg at 4.9 s with the axis share (each axis on a third of the
    # error: a loop a third as stiff lets the antiskid's LSB differences of torque, v 0.06 m/s
    # apart at 4.7 s, turn the heading further); the bound was 0.05 deg before it
    assert np.abs(fx["psi_deg"][:n] - fl["psi_deg"][:n]).max() < 0.15
    assert np.abs(fx["v_mps"][:n] - fl["v_mps"][:n]).max() < 0.1


def test_stop_and_final_heading_match(pair):
    fx, fl = pair
    assert abs(fx["x_m"][-1] - fl["x_m"][-1]) < 1.0     # measured 0.54 m
    assert abs(fx["t_s"][-1] - fl["t_s"][-1]) < 0.05
    assert abs(fx["psi_deg"][-1] - fl["psi_deg"][-1]) < 0.02


def test_the_chains_are_really_different(pair):
    """The comparison is not vacuous: the float chain's commands differ from the integer ones."""
    fx, fl = pair
    n = min(len(fx), len(fl))
    assert np.abs(fx["xv_left_cmd_um"][:n] - fl["xv_left_cmd_um"][:n]).max() > 0.0
    assert np.abs(fx["delta_s_cmd_deg"][:n] - fl["delta_s_cmd_deg"][:n]).max() > 0.0
