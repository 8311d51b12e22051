"""A faulted campaign row is the run ``hil run`` flies: same digests in process and over two processes.

``tools.inprocess`` applies the faults with the plant node's own :mod:`plant_sim.faults`, so a
fault row flown by the campaign in its worker (no bus) and the same settings flown by
``hil run`` (plant and fsw processes over localbus) must agree bit for bit: the fsw's digest
(every frame it accepted, every tick it ran) and the plant's (every frame it sent or accepted,
its float64 state each tick), with the same fault counts. Faults on the wire's timing
(jitter, with the legacy drop fault beside it; frames out of order) and on the command side
(hard-over, runaway). Before
``tools.inprocess`` applied faults, its digests were those of the unfaulted run.
"""

from __future__ import annotations

import concurrent.futures

import pytest

from tools import scenario
from tools.inprocess import InProcessRun

from tests.tools.test_run_bench import hil_subprocess, summary

BASE = {"run.duration_s": "0.5", "fault.from_s": "0.2", "fault.for_s": "0.15"}
ROWS = {
    "jitter_and_drop": {"fault.kind": "jitter", "fault.ticks": "7", "fault.seed": "3", "fault.drop_every": "9"},
    "hardover": {"fault.kind": "hardover", "fault.hardover": "min"},
    "reorder": {"fault.kind": "reorder", "fault.every": "5", "fault.ticks": "2"},
    "runaway": {"fault.kind": "runaway", "fault.runaway_per_s": "20"},
}


@pytest.fixture(scope="module")
def two_process_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("fault_rows")

    def one(name):
        out = base / name
        sets = [a for k, v in {**BASE, **ROWS[name]}.items() for a in ("--set", f"{k}={v}")]
        proc = hil_subprocess(["run", "rv_roll_const_q", "--out", str(out), "--mavlink", "none", "--no-plots",
                               *sets], timeout=180)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return summary(out)

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        futures = {name: pool.submit(one, name) for name in ROWS}
        yield {name: f.result(timeout=240) for name, f in futures.items()}


@pytest.mark.parametrize("name", list(ROWS))
def test_fault_row_same_digests_in_process_and_two_processes(two_process_runs, name):
    bus = two_process_runs[name]
    assert "two processes" in bus["transport"]
    run = InProcessRun(scenario.load("rv_roll_const_q", {**BASE, **ROWS[name]}))
    run.run()
    assert (run.digest_fsw.hexdigest, run.digest_plant.hexdigest) == (bus["digest_fsw"], bus["digest_plant"])
    assert dict(run.faults.injected) == bus["faults_injected"]
    assert sum(bus["faults_injected"].values()) > 0
    assert bus["criteria"]["wire_clean"]["ok"]  # the receivers counted exactly what was injected
