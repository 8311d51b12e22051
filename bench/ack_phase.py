"""Plant ACK misses and the fsw's cycle phase of short realtime runs, two trees side by side.

``python bench/ack_phase.py [--before DIR] [--app spin_2hz] [--seconds 2] [--runs 4]`` flies
``hil run APP --mode realtime`` with ``HIL_CYCLE_TRACE`` (:mod:`interfaces.can.cycle_trace`)
alternately from DIR (a source tree, e.g. ``git archive main | tar -x -C DIR``) and this tree,
and prints per run: where the fsw's cycles began after the plant's tick (fraction of a period,
from the two traces' ``t0`` on the shared monotonic clock), the plant's ACK misses (late /
skipped), and how many came in ticks where no side's cycle began 300 us late (review 15c's
count: tests/interfaces/realtime/test_review15c_ack_miss_without_a_late_side.py). Bench only:
prints figures, asserts nothing; on a loaded machine compare the trees side by side.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ON_TIME_US = 300   #: as the review's test


def _fly(tree: Path, app: str, seconds: float, tmp: Path) -> str:
    (tmp / "trace").mkdir()
    env = {**os.environ, "HIL_CYCLE_TRACE": str(tmp / "trace"), "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, "-m", "tools.cli", "run", app, "--mode", "realtime", "--duration", str(seconds),
                    "--mavlink", "none", "--no-plots", "--out", str(tmp / "run")], cwd=tree, env=env,
                   capture_output=True, timeout=600)
    try:
        stats = json.loads((tmp / "run" / "plant_stats.json").read_text())
        fsw = json.loads((tmp / "trace" / "fsw_cycles.json").read_text())
        plant = json.loads((tmp / "trace" / "plant_cycles.json").read_text())
    except OSError as exc:
        return f"failed ({exc})"
    offset = (fsw["t0"] - plant["t0"]) / plant["period_s"]
    p_late, f_late = plant["columns"]["late"], fsw["columns"]["late"]
    on_time = 0
    for k, missed in enumerate(plant["columns"]["ack_miss"]):
        if missed and k:
            j = math.ceil(k - 1 - offset)
            sides = [p_late[k - 1], p_late[k]] + [f_late[i] for i in (j - 1, j) if 0 <= i < len(f_late)]
            on_time += max(sides) < ON_TIME_US
    return (f"phase {offset % 1:.2f}, ACK misses {stats['ack_misses']} (late {stats['ack_late']} / skipped "
            f"{stats['ack_skipped']}), {on_time} with no side {ON_TIME_US} us late, {stats['ticks']} ticks")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, default=None, help="another source tree, flown alternately")
    ap.add_argument("--app", default="spin_2hz", help="scenario (default spin_2hz)")
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--runs", type=int, default=4)
    args = ap.parse_args()
    trees = ([("before", args.before.resolve())] if args.before else []) + [("this tree", ROOT)]
    for n in range(args.runs):
        for name, tree in trees:
            with tempfile.TemporaryDirectory(prefix="ack-phase-") as tmp:
                print(f"{name:9s} run {n}: {_fly(tree, args.app, args.seconds, Path(tmp))}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
