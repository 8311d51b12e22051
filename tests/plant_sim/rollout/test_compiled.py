"""The roll-out plant's compiled step (plant_sim/rollout/jit.py) is the interpreter's, bit for bit.

The same closed-loop run (the flight software in the loop, frames encoded and decoded: the
in-process path) is flown twice: once with the numba-compiled kernels and once with
``NUMBA_DISABLE_JIT=1`` (numba's switch: every ``@compiled`` function runs as the plain Python
it is written in). Their plant run digests (every tick's float64 state, both brakes' states and
every frame, interfaces/can/digest.py) must be equal: any reordered or fused floating-point
operation (``fastmath``, a contracted multiply-add), or a libm call that rounds differently,
changes one bit somewhere in 2,500 ticks and the digest with it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
TICKS = 2500  # 2.5 s of rollout_puddle: touchdown, spin-up, braking onto the puddle (x 150 m)

_RUN = f"""
from tools import scenario as scenarios
from tools.inprocess import InProcessRun
run = InProcessRun(scenarios.load("rollout_puddle"))
run.run(max_ticks={TICKS})
print(run.digest_plant.hexdigest, run.digest_plant.states, run.model.plant.p_brake_left_pa)
"""


def _digest(disable_jit: bool) -> list[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_DISABLE_JIT="1" if disable_jit else "0")
    out = subprocess.run([sys.executable, "-c", _RUN], cwd=ROOT, env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.split()


def test_compiled_plant_step_is_the_interpreted_one_bit_for_bit():
    compiled, interpreted = _digest(False), _digest(True)
    assert compiled[1] == str(TICKS)
    assert float(compiled[2]) > 10e5  # the brakes are working (> 10 bar): their code ran
    assert compiled == interpreted
