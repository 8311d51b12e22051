"""Where the time of a seed 003 entry goes in process: prints figures, asserts nothing.
``python bench/bench_mrv.py [--sim-s 30] [--scenario mrv_nominal]``.

Runs the scenario's first ``--sim-s`` seconds with :class:`tools.inprocess.InProcessRun` (the
fixed-point app, the 6-DOF plant, both codecs with E2E, the run digests; no bus) and charges
each call of the per-tick path to a stage, in CPU time of this process (``time.process_time``: the figures
hold on a machine shared with other work; the wall time is printed beside): the rate groups
of the app (fast, slow, guidance, telemetry/heartbeat), the app's frame glue
(``on_input``, ``tx_frames``), the plant (sensor frames, step and log, elevon input), the
codecs (encode + decode of every frame) and the plant's digest state; what is left is the
loop itself with the digests' updates (``RunDigest`` has slots: not wrapped).
The wrappers' own cost (about 0.2 us per call) is charged to the stage they wrap.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tools import scenario as scenarios  # noqa: E402
from tools.inprocess import InProcessRun  # noqa: E402


def _timed(fn, acc: dict, key: str):
    clock = time.process_time

    def wrapper(*args):
        t0 = clock()
        out = fn(*args)
        acc[key] += clock() - t0
        return out
    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser(prog="python bench/bench_mrv.py")
    ap.add_argument("--sim-s", type=float, default=30.0)
    ap.add_argument("--scenario", default="mrv_nominal")
    args = ap.parse_args()
    run = InProcessRun(scenarios.load(args.scenario))
    acc = dict.fromkeys(("app glue", "plant: sensor frames", "plant: step + log", "plant: input",
                         "codec", "digest"), 0.0)  # digest: the plant's state
    app, model = run.app, run.model
    app.on_input = _timed(app.on_input, acc, "app glue")
    app.tx_frames = _timed(app.tx_frames, acc, "app glue")
    model.sensor_frames = _timed(model.sensor_frames, acc, "plant: sensor frames")
    model.advance = _timed(model.advance, acc, "plant: step + log")
    model.on_input = _timed(model.on_input, acc, "plant: input")
    for codec in (run.plant_codec, run.fsw_codec):
        codec.encode = _timed(codec.encode, acc, "codec")
        codec.decode = _timed(codec.decode, acc, "codec")
    model.digest_state = _timed(model.digest_state, acc, "digest")
    for g in app.executive.groups:
        acc["app group " + g.name] = 0.0
        g.task = _timed(g.task, acc, "app group " + g.name)
    ticks = round(args.sim_s / app.period_s)
    t0, c0 = time.perf_counter(), time.process_time()
    run.run(ticks)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rows = list(acc.items())
    rows.append(("loop + digest updates", cpu - sum(s for _, s in rows)))
    print(f"{args.scenario}: {run.ticks} ticks ({run.ticks * app.period_s:.1f} s simulated) in "
          f"{cpu:.2f} s CPU ({wall:.2f} s wall): {cpu / run.ticks * 1e6:.1f} us CPU per 1 ms tick")
    for name, s in rows:
        print(f"   {name:24s} {s / run.ticks * 1e6:7.1f} us/tick  {100 * s / cpu:5.1f} %")
    full = 250.0 / (run.ticks * app.period_s) * cpu
    print(f"   a 250 s entry at this rate: {full:.0f} s CPU")


if __name__ == "__main__":
    main()
