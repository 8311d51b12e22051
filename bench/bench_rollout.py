"""Benchmark of the seed 001 roll-out app on the bench: prints figures, asserts nothing.
``python bench/bench_rollout.py``

1. Step cost of the flight software's rate groups (the 1 kHz control group: pressure loops,
   antiskid, three heading axes, steering monitor; the 100 Hz guidance group: ground path),
   and of the plant's 1 ms step (6-DOF vehicle, tyres, two hydraulic brakes), split into the
   vehicle's compiled RK4, the two brakes and the rest, measured over a whole rollout_normal
   run in this process (tools.inprocess: same frames, no bus; perf_counter timers around each
   part, their own cost included).
2. Lockstep speed against real time, side by side in this run: the same scenario in process
   (no transport at all) and as two processes over localbus (``hil run``); the ratio of the two
   is what the bus and the process boundary cost.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from timers import timed  # noqa: E402  (bench/, this script's directory)
from tools import scenario as scenarios  # noqa: E402
from tools.inprocess import InProcessRun  # noqa: E402


def in_process() -> float:
    import plant_sim.rollout.model as model_mod
    from plant_sim.rollout.brake import HydraulicBrake

    run = InProcessRun(scenarios.load("rollout_normal"))
    spent = dict.fromkeys(("step", "rk4", "brakes"), 0)

    run.model.plant.step = timed(run.model.plant.step, "step", spent)
    rk4 = model_mod.rk4
    model_mod.rk4 = timed(rk4, "rk4", spent)
    brake_step = HydraulicBrake.step
    HydraulicBrake.step = timed(brake_step, "brakes", spent)
    try:
        t0 = time.perf_counter()
        ticks = run.run()
        wall = time.perf_counter() - t0
    finally:
        model_mod.rk4, HydraulicBrake.step = rk4, brake_step
    groups = run.app.executive.stats()
    print(f"in process: {ticks} ticks ({ticks / 1000:.2f} s simulated) in {wall:.2f} s wall "
          f"= {ticks / 1000 / wall:.2f}x real time (timers in: {wall / ticks * 1e6:.1f} us per tick)")
    for name in ("control", "guidance"):
        g = groups[name]
        print(f"  fsw {name:8s} group (every {g['divisor']:2d} ticks): mean {g['mean_us']:6.1f} us, "
              f"max {g['max_us']:8.1f} us, {g['deadline_misses']} over its {g['budget_us']} us budget")
    us = {k: v / ticks / 1000 for k, v in spent.items()}
    print(f"  plant step: mean {us['step']:6.1f} us = vehicle RK4 (compiled) {us['rk4']:5.1f} us + two brakes "
          f"{us['brakes']:5.1f} us + the rest (actuators, gust, locks, truth) "
          f"{us['step'] - us['rk4'] - us['brakes']:5.1f} us")
    return ticks / 1000 / wall


def two_processes() -> float:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "tools.cli", "run", "rollout_normal", "--out", str(out),
                        "--mavlink", "none", "--no-plots"], cwd=ROOT, capture_output=True, check=True)
        wall = time.perf_counter() - t0
        s = json.loads((out / "summary.json").read_text())
        plant = json.loads((out / "plant_stats.json").read_text())
    loop = plant["ticks"] / plant["ticks_per_s"]
    print(f"two processes over localbus: {s['sim_time_s']:.2f} s simulated, lockstep loop "
          f"{plant['ticks_per_s']:.0f} ticks/s = {s['sim_time_s'] / loop:.2f}x real time "
          f"({wall:.1f} s wall with start-up, plots off)")
    return s["sim_time_s"] / loop


def main() -> None:
    a = in_process()
    b = two_processes()
    print(f"ratio two-process / in-process lockstep speed: {b / a:.2f}")


if __name__ == "__main__":
    main()
