"""``hil replay``: a recorded run's sensor frames fed to a fresh fsw give the recorded commands.

Three oracles: a run recorded by this build replays identically; a changed law (a parameter
override) is reported with its first differing tick, frame and signal and exit 1; and the
reference runs stored in ``tests/data/replay/`` (recorded by ``scripts/record_replay_fixtures.sh``
at a known-good build) replay identically on this build: the regression check CI runs.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tools import apps

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


def _hil(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "rv"
    proc = _hil("run", "rv_roll_const_q", "--duration", "0.4", "--no-plots", "--mavlink", "none", "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


def test_same_build_replays_identically(recorded):
    proc = _hil("replay", str(recorded))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "identical to the recording" in proc.stdout and "400 ticks" in proc.stdout


def test_changed_law_gives_first_difference(recorded):
    # pd 25 -> 24 rad/s: the CW pair comes on earlier, VALVE_CMD.VALVE differs (0 recorded, -1 replayed)
    proc = _hil("replay", str(recorded), "--param", "CTRL_PD=24")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "DIFFERENT" in proc.stdout and "first at tick" in proc.stdout
    assert "VALVE_CMD.VALVE: recorded 0, replayed -1" in proc.stdout


@pytest.mark.parametrize("args, says", [
    (["replay", "/nonexistent/run"], "no such directory"),
    (["replay", "RUN", "--param", "NOPE=1"], "expected ID=VALUE"),
    # refused by the app's parameter table before an fsw starts (it exited 1 with the fsw's refusal)
    (["replay", "RUN", "--param", "TLM_HZ=abc"], "is not a number"),
    (["replay", "RUN", "--param", "TLM_HZ=100000"], "out of range"),
])
def test_usage_errors(args, says, recorded):
    args = [str(recorded) if a == "RUN" else a for a in args]
    proc = _hil(*args)
    assert proc.returncode == 2 and says in proc.stderr and proc.stderr.count("\n") == 1


@pytest.mark.parametrize("app", apps.names())
def test_stored_reference_runs_replay_identically(app):
    """If this fails after a deliberate change of a law's output, re-record with
    scripts/record_replay_fixtures.sh and say so in the commit; otherwise a law changed by accident."""
    run = FIXTURES / app
    assert (run / "can.log").is_file(), f"missing reference run {run}: scripts/record_replay_fixtures.sh"
    proc = _hil("replay", str(run))
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_start_up_announces_after_the_first_tick_are_not_answers(recorded, tmp_path):
    # The fsw announces itself (FSW_ACK with tick 0xFFFFFFFF) until it reads the first TICK; on a
    # loaded machine the log can hold announces sent after the plant's TICK 0 went out. They are
    # not the fsw's answer to tick 0 (replay read the first as that tick's ACK and reported the
    # tick different: "frame FSW_ACK recorded, VALVE_CMD replayed").
    import shutil

    import can

    run = tmp_path / "run"
    shutil.copytree(recorded, run)
    msgs = list(can.LogReader(str(recorded / "can.log")))
    announce = next(m for m in msgs if m.arbitration_id == 0x090 and bytes(m.data[2:6]) == b"\xff" * 4)
    first_tick = next(i for i, m in enumerate(msgs) if m.arbitration_id == 0x100)
    with can.Logger(str(run / "can.log")) as log:
        for i, m in enumerate(msgs):
            log.on_message_received(m)
            if i == first_tick:
                for _ in range(3):
                    log.on_message_received(announce)
    proc = _hil("replay", str(run))
    assert proc.returncode == 0 and "identical" in proc.stdout, proc.stdout + proc.stderr


def test_a_recording_without_stop_is_replayed_as_far_as_it_goes(tmp_path):
    # a run ended by SIGTERM leaves its log without the STOP tick: the first 800 lines of the
    # stored rv_roll reference (ticks 0-193, each with its ACK). With the default --timeout the
    # fsw, given no STOP, outwaits replay's wait for it to exit: this ended in a TimeoutExpired
    # traceback before (checked); now the ticks recorded are compared and the line says where it ends
    import shutil

    run = tmp_path / "cut"
    shutil.copytree(FIXTURES / "rv_roll", run)
    lines = (FIXTURES / "rv_roll" / "can.log").read_text().splitlines(keepends=True)
    (run / "can.log").write_text("".join(lines[:800]))
    proc = _hil("replay", str(run))
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stdout + proc.stderr
    assert "identical to the recording" in proc.stdout and "recording ends without STOP at tick" in proc.stdout
