"""The .tlog: every packet sent and received, stamped, readable by pymavlink's log reader."""

from __future__ import annotations

import struct
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import TelemetryLink, mavutil_v2
from interfaces.mavlink.tlog import TlogWriter, read_tlog, sim_clock_us, wall_clock_us
from tests.interfaces.test_mavlink_param_server import FakeTable
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, ground, recv

EPOCH_US = 1_700_000_000_000_000


class StepClock:
    """A clock advancing 1 ms per reading, from EPOCH_US."""

    def __init__(self) -> None:
        self.n = 0

    def __call__(self) -> int:
        self.n += 1
        return EPOCH_US + 1000 * self.n


def test_round_trip_sent_and_received_with_types_and_stamps(tmp_path):
    path = tmp_path / "run.tlog"
    conn, port = ground()
    clock = StepClock()
    link = TelemetryLink(f"udpout:{LOOPBACK}:{port}", tlog_path=str(path), params=FakeTable(),
                         tlog_clock_us=clock)
    link.heartbeat("INIT", False, False)            # HEARTBEAT + STATUSTEXT (mode)
    link.attitude(5, 0.25, 0, 0, -0.5, 0, 0)
    link.named_value_float(5, "p_err", 0.75)
    link.statustext(mavlink2.MAV_SEVERITY_INFO, "z" * 70)  # two chunks
    recv(conn, "HEARTBEAT")
    conn.mav.param_request_read_send(1, 1, b"RR_KP", -1)  # received by the link
    recv(conn, "PARAM_VALUE", link=link)                   # and its answer, sent
    link.close()
    conn.close()

    mavutil = mavutil_v2()
    log = mavutil.mavlink_connection(str(path))  # pymavlink's own reader, as MAVProxy uses
    got = []
    while (msg := log.recv_msg()) is not None:
        got.append(msg)
    log.close()
    assert [m.get_type() for m in got] == [
        "HEARTBEAT", "STATUSTEXT", "ATTITUDE", "NAMED_VALUE_FLOAT", "STATUSTEXT", "STATUSTEXT",
        "PARAM_REQUEST_READ", "PARAM_VALUE"]
    assert [m._timestamp for m in got] == pytest.approx(
        [(EPOCH_US + 1000 * k) * 1e-6 for k in range(1, 9)], abs=1e-7)
    assert got[2].roll == pytest.approx(0.25) and got[3].name == "p_err"
    assert got[6].get_srcSystem() == 255 and got[6].param_id == "RR_KP"  # the ground's packet
    assert got[7].get_srcSystem() == 1 and got[7].param_id == "RR_KP"
    assert read_tlog(str(path))[0][1].get_type() == "HEARTBEAT"


def test_record_layout_is_big_endian_us_then_packet(tmp_path):
    path = tmp_path / "one.tlog"
    with TlogWriter(str(path), clock_us=lambda: EPOCH_US + 7) as log:  # low bits cleared
        log.write(b"\xfd\x01\x02")
    data = path.read_bytes()
    assert struct.unpack(">Q", data[:8])[0] == EPOCH_US + 4
    assert data[8:] == b"\xfd\x01\x02"


def test_default_stamp_is_wall_clock(tmp_path):
    path = tmp_path / "wall.tlog"
    before = time.time()
    with TelemetryLink(f"udpout:{LOOPBACK}:9", tlog_path=str(path)) as link:
        link.attitude(0, 0, 0, 0, 0, 0, 0)
    after = time.time()
    ((stamp, msg),) = read_tlog(str(path))
    assert msg.get_type() == "ATTITUDE"
    assert before - 1e-5 <= stamp <= after


def test_sim_clock_and_switching_clocks(tmp_path):
    sim_t = [0.0]
    clock = sim_clock_us(lambda: sim_t[0], epoch_us=EPOCH_US)
    assert clock() == EPOCH_US
    sim_t[0] = 2.5
    assert clock() == EPOCH_US + 2_500_000
    assert abs(sim_clock_us(lambda: 0.0)() - wall_clock_us()) < 1_000_000

    path = tmp_path / "sim.tlog"
    with TelemetryLink(f"udpout:{LOOPBACK}:9", tlog_path=str(path)) as link:
        link.set_tlog_clock(clock)
        link.attitude(0, 0, 0, 0, 0, 0, 0)
        sim_t[0] = 3.0
        link.attitude(1, 0, 0, 0, 0, 0, 0)
        link.set_tlog_clock(None)  # back to the wall clock
        link.attitude(2, 0, 0, 0, 0, 0, 0)
    stamps = [t for t, _ in read_tlog(str(path))]
    assert stamps[:2] == pytest.approx([EPOCH_US * 1e-6 + 2.5, EPOCH_US * 1e-6 + 3.0], abs=1e-6)
    assert stamps[2] == pytest.approx(time.time(), abs=5.0)


def test_writer_errors_are_counted_not_raised(tmp_path):
    log = TlogWriter(str(tmp_path / "bad.tlog"), clock_us=lambda: -1)  # cannot be a uint64
    log.write(b"\xfd")
    assert log.errors == 1 and log.records == 0
    log.close()
    log.write(b"\xfd")  # after close: ignored
    assert log.records == 0


@pytest.mark.parametrize("append", [False, True])
def test_tlog_is_private_whatever_the_umask_and_an_existing_file_too(tmp_path, append):
    # issue 14, review 14b: the tlog records every packet received, those an attacker sent
    # included, and was created with the umask (0644 under 022): mode 0600 now, as a key file
    import os
    import stat
    path = tmp_path / "run.tlog"
    path.write_bytes(b"")
    path.chmod(0o644)  # left by an earlier run
    old = os.umask(0)
    try:
        TlogWriter(str(path), append=append).close()
        TlogWriter(str(tmp_path / "new.tlog")).close()
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    assert stat.S_IMODE(os.stat(tmp_path / "new.tlog").st_mode) == 0o600


@pytest.mark.parametrize("keyed", [False, True], ids=["no_key", "key_refused_unsigned"])
def test_a_received_setup_signing_is_logged_with_its_key_zeroed(tmp_path, keyed):
    # issue 14, review 14b: SETUP_SIGNING carries a key in clear; the tlog keeps the packet (the
    # record of what came) but not the key. Oracle: pymavlink's log reader (a valid CRC) and the
    # key's bytes searched in the file (MAVLink 2 drops trailing zero bytes of a payload).
    import socket
    from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
    wall = FakeWall()
    path = tmp_path / "run.tlog"
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", tlog_path=str(path), signing_clock_s=wall,
                         signing_key=KEY if keyed else None)
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        mav = packer(None, wall)
        gcs.sendto(bytes(mav.setup_signing_encode(1, 1, list(KEY), 12345).pack(mav)),
                   (LOOPBACK, link.local_address[1]))
        deadline = time.monotonic() + 2
        while link.rx_packets == 0 and time.monotonic() < deadline:
            link.poll()
            time.sleep(0.002)
        assert link.rx_refused == (1 if keyed else 0)
    finally:
        gcs.close()
        link.close()
    assert KEY.rstrip(b"\0") not in path.read_bytes()
    logged = [m for _, m in read_tlog(str(path)) if m.get_type() == "SETUP_SIGNING"]
    assert len(logged) == 1
    msg = logged[0]
    assert (msg.target_system, msg.target_component, msg.initial_timestamp) == (1, 1, 12345)
    assert list(msg.secret_key) == [0] * 32 and msg.get_srcSystem() == 255
