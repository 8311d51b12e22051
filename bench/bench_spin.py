"""Benchmark of the spin app (seed 002): prints figures, asserts nothing. ``python bench/bench_spin.py``.

1. Step cost of each autopilot (2B, 2R, 3B, 3R: ``law.step`` with the trig kernel's sin/cos)
   and of the whole 1 kHz control group of the app.
2. The plant's step (RK4, 4 substeps per 1 ms tick).
3. Lockstep speed of ``spin_2hz``: in this process (``tools.inprocess``, codecs but no bus),
   with ``--can virtual`` and over localbus (two processes).
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fsw.apps.spin import app as sp  # noqa: E402
from fsw.apps.spin import coefficients as C  # noqa: E402
from fsw.apps.spin.laws import LAWS, three_loop_table, two_loop_table  # noqa: E402
from fsw.trig import cos_q30, sin_q30  # noqa: E402
from interfaces.can.codec import E2ECodec, dbc_path  # noqa: E402
from plant_sim.spin.model import SpinPlant  # noqa: E402
from tools import scenario as scenarios  # noqa: E402
from tools.inprocess import InProcessRun  # noqa: E402


def per_call_us(fn, n: int = 20_000) -> float:
    return min(timeit.repeat(fn, number=n, repeat=3)) / n * 1e6


def law_costs() -> None:
    print("1. autopilot step (best of 3, us per call)")
    two, three = two_loop_table(C), three_loop_table(C)
    for name, cls in LAWS.items():
        law = cls(two if name[0] == "2" else three)
        box = [0]

        def step(law=law, box=box) -> None:
            phi = box[0] = (box[0] + 75_000_000) & 0xFFFFFFFF
            law.step(1 << 18, -(1 << 19), 1 << 16, 1 << 15, 0, 1 << 19, sin_q30(phi), cos_q30(phi))
        print(f"   {name}: {per_call_us(step):6.2f}")
    codec = E2ECodec(dbc_path(sp.APP), rx_names=sp.RX_NAMES)
    table = sp.new_param_table()
    app = sp.build(table, None, codec, C)
    k = [0]

    def group() -> None:
        t = k[0] = k[0] + 1
        app.on_input("IMU_ACC", {"STATUS": 1, "AY": 10, "AZ": 20, "SAMPLE_TICK": t & 0xFFFF})
        app.on_input("IMU_RATE", {"STATUS": 1, "Q": 3, "R": 4, "SAMPLE_TICK": t & 0xFFFF})
        app.on_input("ROLL", {"STATUS": 1, "PHI": (t * 8_589_934) & 0xFFFFFFFF, "P": 400})
        app._control(t)
    print(f"   control group with its three frames' on_input (3R): {per_call_us(group):6.2f}")


def plant_cost() -> None:
    plant = SpinPlant()
    print(f"2. plant step (RK4, 4 substeps): {per_call_us(lambda: plant.step(0.01, -0.02), 5_000):7.1f} us")


def lockstep() -> None:
    print("3. lockstep speed, spin_2hz (2 s = 2000 ticks), 3R")
    sc = scenarios.load("spin_2hz", {"control.topology": "3R"})
    t0 = time.perf_counter()
    InProcessRun(sc, io.StringIO()).run()
    wall = time.perf_counter() - t0
    print(f"   in process (codecs, no bus): {2000 / wall:8.0f} ticks/s")
    for can in ("virtual", "localbus"):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            subprocess.run([sys.executable, "-m", "tools.cli", "run", "spin_2hz", "--out", str(out),
                            "--mavlink", "none", "--can", can, "--set", "control.topology=3R"],
                           cwd=ROOT, capture_output=True, text=True, check=False)
            s = json.loads((out / "summary.json").read_text())
            print(f"   hil run --can {can:8s} ({s['transport']}): {s['ticks_per_s']:8.0f} ticks/s, "
                  f"wall {s['wall_time_s']:.2f} s")


if __name__ == "__main__":
    law_costs()
    plant_cost()
    lockstep()
