"""``hil run --can-log PATH``: the CAN log in the format of its extension, as python-can writes it
(interfaces/can/canlog.py). Each format is written by a real run and read back with python-can's
``LogReader``: the same frames (id, payload; time stamps to the format's resolution) as the
default candump ``can.log`` of the same lockstep run (lockstep is bit-exact: the frames of two
runs are identical, over localbus every frame carries its sender's sim time), and every frame decodes with cantools against the app's DBC with a good
E2E CRC.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import can
import cantools
import pytest
from e2e.p02 import e2e_p02_check

from interfaces.can.codec import dbc_path

ROOT = Path(__file__).resolve().parents[2]
RUN = ["run", "rv_roll_const_q", "--duration", "0.05", "--mavlink", "none", "--no-plots"]  # two processes, localbus
ACK_ID = cantools.database.load_file(str(dbc_path("rv_roll"))).get_message_by_name("FSW_ACK").frame_id
#: time-stamp resolution of each format as python-can writes it (s)
RESOLUTION = {".log": 1e-6, ".asc": 1e-6, ".blf": 1e-9, ".csv": 1e-6, ".trc": 1e-4, ".mf4": 1e-6}


def _hil(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> list[can.Message]:
    out = tmp_path_factory.mktemp("ref") / "run"
    proc = _hil(*RUN, "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return _from_first_tick(can.LogReader(str(out / "can.log")))


def _from_first_tick(frames) -> list[can.Message]:
    """The frames from tick 0's on (before them the fsw announces itself with FSW_ACK every 0.1 s
    of wall time until the plant hears it: how many announcements a log holds varies per run)."""
    frames = list(frames)
    return frames[next(i for i, m in enumerate(frames) if m.arbitration_id != ACK_ID):]


@pytest.mark.parametrize("ext", [".asc", ".blf", ".csv", ".trc", ".log", ".mf4"])
def test_each_format_reads_back_the_same_frames(ext, reference, tmp_path):
    if ext == ".mf4" and importlib.util.find_spec("asammdf") is None:
        pytest.skip("asammdf is not installed (it is not in the project's dependencies)")
    log = tmp_path / f"frames{ext}"
    proc = _hil(*RUN, "--out", str(tmp_path / "run"), "--can-log", str(log))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert not (tmp_path / "run" / "can.log").exists()  # the log went where it was asked to
    got = _from_first_tick(can.LogReader(str(log)))
    db = cantools.database.load_file(str(dbc_path("rv_roll")))
    # 50 ticks: RATE_SENSOR + TICK sent, VALVE_CMD + FSW_ACK received each tick, THRUST_AIR every 10th
    assert len(got) == len(reference) >= 4 * 50
    ack = db.get_message_by_name("FSW_ACK").frame_id  # carries EXEC_US, wall-clock: differs per run
    for a, b in zip(reference, got):
        assert b.arbitration_id == a.arbitration_id
        assert a.arbitration_id == ack or bytes(b.data) == bytes(a.data)
        assert b.timestamp == pytest.approx(a.timestamp, abs=RESOLUTION[ext])  # sim time, k * 1 ms
        m = db.get_message_by_frame_id(b.arbitration_id)
        attr = int(m.dbc.attributes["E2EDataID"].value)
        assert e2e_p02_check(bytearray(b.data), bytes([attr] * 16))
        m.decode(bytes(b.data), scaling=False)


@pytest.mark.parametrize("path,why", [("frames.xyz", "unknown CAN log format"),
                                      ("no/such/dir/frames.asc", "does not exist")])
def test_bad_can_log_path_is_a_usage_error(path, why, tmp_path):
    proc = _hil(*RUN, "--out", str(tmp_path / "run"), "--can-log", str(tmp_path / path))
    assert proc.returncode == 2 and why in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert not (tmp_path / "run").exists()  # refused before the run directory is made
