"""Review 15 (issue 15, "CAN logs in the formats HIL engineers open in their own tools"): what a
Vector or can-utils user sees in the logs `hil run` writes, beyond what python-can reads back.

The plant logs its own sends as python-can Messages with no channel and the default
``is_rx=True``, and its receives with the localbus channel name (``run-PID-NNNNNNNN``). So:

* in ``.asc`` (CANalyzer / CANoe) the frames the plant sent are on channel 1 and those it
  received on channel NNNNNNNN (python-can turns the digits of the bus name into a channel
  number: the very overflow interfaces/can/canlog.py fixed for ``.blf`` only), one bus split in
  two, on a channel no Vector tool has; and every frame, sent or received, is marked ``Rx``;
* in the default candump ``can.log`` the sent frames are on interface ``vcan0`` and the received
  on ``run-PID-NNNNNNNN`` (17 characters, longer than a Linux interface name may be, IFNAMSIZ-1
  = 15): `canplayer` (the README: it "puts it back on a Linux CAN bus") sees two buses, one of
  which cannot exist.

Reproduction: `hil run rv_roll_const_q --duration 0.05 --mavlink none --no-plots --out R
--can-log R.asc; head R.asc` and `head R/can.log` of a run without --can-log.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import cantools
import pytest

from interfaces.can.codec import dbc_path

ROOT = Path(__file__).resolve().parents[2]
RUN = ["run", "rv_roll_const_q", "--duration", "0.05", "--mavlink", "none", "--no-plots"]
DB = cantools.database.load_file(str(dbc_path("rv_roll")))
SENDER = {m.frame_id: m.senders[0] for m in DB.messages}
IFNAMSIZ = 16  #: Linux <net/if.h>: an interface name has at most IFNAMSIZ - 1 characters


def _hil(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("canlog")
    out = {}
    for ext in (".asc", ".log"):
        run = tmp / f"run{ext}"
        extra = ["--can-log", str(tmp / f"frames{ext}")] if ext != ".log" else []
        proc = _hil(*RUN, "--out", str(run), *extra)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        out[ext] = list(can.LogReader(str(tmp / f"frames{ext}" if extra else run / "can.log")))
    return out


def test_asc_log_has_the_one_bus_on_one_channel(logs):
    channels = {m.channel for m in logs[".asc"]}
    assert len(channels) == 1, f"one bus, channels {sorted(channels)} in the .asc"


def test_asc_log_marks_the_plants_own_frames_tx(logs):
    # the log is the plant's view (README: "every frame it sent or received"): what it sent is Tx
    wrong = [(hex(m.arbitration_id), SENDER[m.arbitration_id], "Rx" if m.is_rx else "Tx") for m in logs[".asc"]
             if m.is_rx != (SENDER[m.arbitration_id] != "PLANT")]
    assert not wrong, f"{len(wrong)} of {len(logs['.asc'])} frames with the wrong direction, e.g. {wrong[:3]}"


def test_candump_log_is_one_interface_canplayer_can_use(logs):
    names = {m.channel for m in logs[".log"]}
    assert len(names) == 1, f"one bus, interfaces {sorted(names)} in can.log"
    assert all(len(str(n)) < IFNAMSIZ for n in names), f"interface name longer than IFNAMSIZ-1: {names}"
