"""``hil export --mcap``: a run's timeseries, CAN frames and MAVLink stream read back with the
mcap reader, each channel with a JSON Schema, every record accounted for."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import can
import cantools
import pytest
from mcap.reader import make_reader

from interfaces.can.codec import dbc_path

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("exp")
    run = tmp / "run"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "0.2",
                           "--no-plots", "--out", str(run)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = tmp / "run.mcap"
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "export", str(run), "--mcap", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out, "rb") as fh:
        records = [(schema, channel, message) for schema, channel, message in make_reader(fh).iter_messages()]
    return run, records


def test_every_csv_row_and_can_frame_is_there(exported):
    run, records = exported
    topics = [c.topic for _, c, _ in records]
    n_rows = len((run / "timeseries.csv").read_text().splitlines()) - 1
    n_frames = sum(1 for _ in can.LogReader(str(run / "can.log")))
    assert topics.count("/timeseries") == n_rows == 200
    assert sum(t.startswith("/can/") for t in topics) == n_frames
    assert "/can/undecodable" not in topics
    assert any(t.startswith("/mavlink/HEARTBEAT") for t in topics)


def test_channels_carry_json_with_a_json_schema(exported):
    _, records = exported
    for schema, channel, message in records:
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        assert json.loads(schema.data)["type"] == "object"
        json.loads(message.data)


def test_can_messages_decode_as_the_dbc_says(exported):
    run, records = exported
    db = cantools.database.load_file(str(dbc_path("rv_roll")))
    first = next(m for m in can.LogReader(str(run / "can.log")) if m.arbitration_id == db.get_message_by_name("RATE_SENSOR").frame_id)
    want = db.decode_message(first.arbitration_id, bytes(first.data), decode_choices=False, scaling=False)
    got = json.loads(next(m.data for _, c, m in records if c.topic == "/can/RATE_SENSOR"))
    assert got["raw"] == want and got["sender"] == "PLANT"
    assert got["value"]["ROLL_RATE"] == pytest.approx(want["ROLL_RATE"] / 128)
    # stamped in simulated time: the first timeseries row is at t = 0, the last at 0.199 s
    stamps = [m.log_time for _, c, m in records if c.topic == "/timeseries"]
    assert stamps[0] == 0 and stamps[-1] == pytest.approx(0.199e9, abs=1e6)


def test_not_a_run_dir_is_a_usage_error(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "export", str(tmp_path), "--mcap", str(tmp_path / "x.mcap")],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "not the directory of a finished hil run" in proc.stderr
