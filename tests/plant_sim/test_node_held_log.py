"""The lockstep plant's bookkeeping after the send (``PlantNode.log_held``: a tick's CAN log entries
and the digest of its sensor frames written after its TICK is sent; ``RvRollIO.prepare_row``: the
truth-log row formatted before the command comes) writes the same CAN log and the same truth CSV
as the node writing each frame and row at once.

Oracle: ``hil run --can virtual``, both nodes in one process driven frame by frame by
``tools/run_cmd.py`` (``begin_tick`` / ``handle`` / ``finish_tick``, no held frames, no prepared
row), against the default two-process run over localbus, whose plant runs ``run_lockstep``. The
frames are compared in order, direction included (Tx / Rx), not their time stamps (python-can's
virtual bus stamps wall time; localbus carries the sim time: ``tests/tools/test_can_log.py``);
FSW_ACK's payload carries the fsw's wall-clock ``EXEC_US`` and differs from run to run, its id and
place do not.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import cantools

from interfaces.can.codec import dbc_path

ROOT = Path(__file__).resolve().parents[2]
ACK_ID = cantools.database.load_file(str(dbc_path("rv_roll"))).get_message_by_name("FSW_ACK").frame_id


def _run(out: Path, *extra: str) -> Path:
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "0.05",
                           "--mavlink", "none", "--no-plots", "--out", str(out), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


def _frames(run: Path) -> list[tuple]:
    frames = list(can.LogReader(str(run / "can.log")))
    first = next(i for i, m in enumerate(frames) if m.arbitration_id != ACK_ID)  # the READYs before tick 0 vary
    return [(m.arbitration_id, m.is_rx, None if m.arbitration_id == ACK_ID else bytes(m.data))
            for m in frames[first:]]


def test_held_log_and_prepared_row_are_those_written_at_once(tmp_path):
    two = _run(tmp_path / "two")  # localbus, two processes: run_lockstep, held frames, prepared rows
    one = _run(tmp_path / "one", "--can", "virtual")  # one process, each frame and row written at once
    held, at_once = _frames(two), _frames(one)
    # 50 ticks: RATE_SENSOR and TICK sent, VALVE_CMD and FSW_ACK received, THRUST_AIR every 10th
    assert len(held) == 4 * 50 + 5
    assert held == at_once
    assert (two / "timeseries.csv").read_text() == (one / "timeseries.csv").read_text()
