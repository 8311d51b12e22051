"""The lockstep and realtime loops run with the garbage collector off
(:func:`interfaces.can.pacing.enter_lockstep`): safe only while a loop makes no reference cycle per
tick, since nothing frees one until the loop ends. Each node reports what the collection after
its loop found (``gc_cycle_garbage`` in ``fsw_stats.json`` / ``plant_stats.json``); a cycle made
per tick would make it grow with the run's length, so a run five times longer must leave (about)
the same count, for each app, with the MAVLink telemetry on."""

from __future__ import annotations

import gc
import json
import socket

import pytest

from interfaces.can.pacing import enter_lockstep, leave_lockstep
from tests.tools.test_run_bench import hil_subprocess

#: the count may move by a few objects between two runs (start-up paths that depend on timing,
#: e.g. one more retry of the fsw's first announce); a cycle per tick would add >= 1,200 here
SLACK = 25


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_count_sees_cycles_made_with_collection_off():
    enter_lockstep()
    for _ in range(300):
        a = []
        a.append(a)  # a reference cycle per "tick"
    del a
    assert leave_lockstep() >= 300 and gc.isenabled()


def _garbage(scenario: str, duration: float, out) -> tuple[int, int]:
    port = _free_udp_port()
    r = hil_subprocess(["run", scenario, "--duration", str(duration), "--no-plots", "--out", str(out),
                        "--mavlink", f"udpout:127.0.0.1:{port}"])
    assert r.returncode in (0, 1), r.stdout[-600:] + r.stderr[-600:]   # 1: a criterion of a cut run
    fsw = json.loads((out / "fsw_stats.json").read_text())["gc_cycle_garbage"]
    plant = json.loads((out / "plant_stats.json").read_text())["gc_cycle_garbage"]
    return fsw, plant


@pytest.mark.parametrize("scenario", ["rv_roll_const_q", "rollout_normal", "spin_2hz", "mrv_roll90"])
def test_a_longer_run_leaves_no_more_cycles(scenario, tmp_path):
    short = _garbage(scenario, 0.3, tmp_path / "short")
    long = _garbage(scenario, 1.5, tmp_path / "long")
    assert all(isinstance(n, int) for n in short + long), (short, long)
    assert long[0] <= short[0] + SLACK and long[1] <= short[1] + SLACK, (short, long)
