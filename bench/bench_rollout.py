"""Benchmark of the seed 001 roll-out app on the bench: prints figures, asserts nothing.
``python bench/bench_rollout.py``

1. Step cost of the flight software's rate groups (the 1 kHz control group: pressure loops,
   antiskid, three heading axes, steering monitor; the 100 Hz guidance group: ground path),
   and of the plant's 1 ms step (6-DOF vehicle, tyres, two hydraulic brakes), measured over a
   whole rollout_normal run in this process (tools.inprocess: same frames, no bus).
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

from tools import scenario as scenarios  # noqa: E402
from tools.inprocess import InProcessRun  # noqa: E402


def in_process() -> float:
    run = InProcessRun(scenarios.load("rollout_normal"))
    plant_step = run.model.plant.step
    spent = [0.0]

    def timed_step(*args):
        t0 = time.perf_counter()
        plant_step(*args)
        spent[0] += time.perf_counter() - t0

    run.model.plant.step = timed_step
    t0 = time.perf_counter()
    ticks = run.run()
    wall = time.perf_counter() - t0
    groups = run.app.executive.stats()
    print(f"in process: {ticks} ticks ({ticks / 1000:.2f} s simulated) in {wall:.2f} s wall "
          f"= {ticks / 1000 / wall:.2f}x real time")
    for name in ("control", "guidance"):
        g = groups[name]
        print(f"  fsw {name:8s} group (every {g['divisor']:2d} ticks): mean {g['mean_us']:6.1f} us, "
              f"max {g['max_us']:8.1f} us, {g['deadline_misses']} over its {g['budget_us']} us budget")
    print(f"  plant step (vehicle + 2 brakes): mean {spent[0] / ticks * 1e6:6.1f} us")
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
