"""``hil monitor``: snapshot, live lines, parameter list/set, against a live TelemetryLink.

A vehicle thread owns a TelemetryLink on 127.0.0.1 (sending HEARTBEAT at 10 Hz, ATTITUDE,
NAMED_VALUE_FLOAT and SYS_STATUS at 50 Hz, polling every 10 ms); the monitor side runs in the
test's thread. Ports are picked by the kernel; every wait has a timeout.
"""

from __future__ import annotations

import io
import socket
import threading
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_param_server import FakeTable
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, free_udp_port
from tools import monitor_cmd as mc
from tools.cli import main


class Vehicle:
    """A stand-in flight app: a link in its own thread, sending at rate-group rates."""

    def __init__(self, port: int, table: FakeTable | None = None, **link_kwargs) -> None:
        self.table = table or FakeTable()
        self.link = TelemetryLink(f"udpout:{LOOPBACK}:{port}", system_id=1, component_id=1,
                                  modes=("INIT", "NOMINAL", "SAFE"), params=self.table,
                                  **link_kwargs)
        self.texts: list[str] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        link, tick = self.link, 0
        while not self._stop.is_set():
            t_ms = tick * 20
            if tick % 5 == 0:
                link.heartbeat("NOMINAL", True, False)
            link.attitude(t_ms, 0.1, 0.0, -0.05, -0.2, 0.0, 0.01)  # yaw for the roll-out app
            link.named_value_float(t_ms, "p_err", 0.5)
            link.named_value_float(t_ms, "u_cmd", -1.25)
            link.sys_status(True, 250, 0, 0)
            while self.texts:
                link.statustext(mavlink2.MAV_SEVERITY_NOTICE, self.texts.pop(0))
            for _ in range(2):
                link.poll()
                time.sleep(0.01)
            tick += 1

    def __enter__(self) -> Vehicle:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.link.close()


@pytest.fixture
def live():
    """(ground connection, vehicle) with the vehicle sending to the ground's port."""
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0")
    with Vehicle(conn.port.getsockname()[1]) as vehicle:
        yield conn, vehicle
    conn.close()


def test_snapshot_against_a_live_link(live):
    conn, _ = live
    state = mc.wait_snapshot(conn, timeout=5)
    assert state is not None
    snap = state.snapshot(time.monotonic())
    hb = snap["heartbeat"]
    assert hb["mode"] == "NOMINAL" and hb["custom_mode"] == 1  # named via the mode STATUSTEXT
    assert hb["armed"] and hb["system_status"] == "ACTIVE" and hb["system_id"] == 1
    assert 0 <= hb["age_s"] < 1.0
    assert snap["attitude"]["roll_deg"] == pytest.approx(5.729578, rel=1e-5)
    assert snap["attitude"]["rollspeed_dps"] == pytest.approx(-11.459156, rel=1e-5)
    assert snap["attitude"]["yaw_deg"] == pytest.approx(-2.864789, rel=1e-5)
    screen = mc.format_screen(snap)
    assert "mode NOMINAL" in screen and "roll   +5.730 deg" in screen
    assert "yaw    -2.865 deg   yawspeed    +0.573 deg/s" in screen


def test_live_view_prints_a_line_per_refresh_when_not_a_tty(live):
    conn, vehicle = live
    vehicle.texts.append("x" * 80 + " end")  # chunked on the wire, one line here
    out = io.StringIO()
    assert mc.run_live(conn, out, tty=False, duration=1.1, refresh_s=0.25) == 0
    lines = out.getvalue().splitlines()
    summary = [line for line in lines if not line.startswith("STATUSTEXT")]
    assert 4 <= len(summary) <= 6
    last = summary[-1]
    assert "NOMINAL ACTIVE armed" in last and "roll +5.73deg p -11.46deg/s yaw -2.865deg r +0.573deg/s" in last
    assert "p_err=0.5" in last and "u_cmd=-1.25" in last
    assert "sensors ok load 25.0%" in last
    rates = dict(kv.split("=") for kv in last.split("Hz ")[1].split())
    assert float(rates["ATTITUDE"]) == pytest.approx(40, rel=0.5)
    assert float(rates["HEARTBEAT"]) == pytest.approx(8, rel=0.6)
    assert f"STATUSTEXT NOTICE {'x' * 80} end" in lines
    assert "\x1b[" not in out.getvalue()


def test_live_view_redraws_with_ansi_on_a_tty(live):
    conn, _ = live
    out = io.StringIO()
    mc.run_live(conn, out, tty=True, duration=0.3, refresh_s=0.1)
    text = out.getvalue()
    assert text.startswith("\x1b[2J") and text.count("\x1b[H") >= 2
    assert "ATTITUDE    roll" in text


def test_list_and_set_params_functions(live):
    conn, vehicle = live
    params = mc.list_params(conn, timeout=5)
    assert [(n, t) for n, _, t in params] == [
        ("RR_KP", mavlink2.MAV_PARAM_TYPE_REAL32), ("RR_NTAPS", mavlink2.MAV_PARAM_TYPE_INT32),
        ("RR_DEADBAND", mavlink2.MAV_PARAM_TYPE_REAL32)]
    refused = mc.set_param(conn, "RR_KP", 20.0, timeout=5)
    assert not refused.accepted and refused.value == 1.5
    assert refused.message == "refused RR_KP=20: out of range [0, 10]"
    accepted = mc.set_param(conn, "RR_KP", 3.5, timeout=5)
    assert accepted.accepted and accepted.value == 3.5 and vehicle.table.values["RR_KP"] == 3.5
    missing = mc.set_param(conn, "NOPE", 1.0, timeout=0.6)
    assert not missing.accepted and "no parameter NOPE" in missing.message


def _cli_with_vehicle(argv_tail, capsys, **link_kwargs):
    port = free_udp_port()
    with Vehicle(port, **link_kwargs) as vehicle:
        rc = main(["monitor", "--url", f"udpin:{LOOPBACK}:{port}", *argv_tail])
    out, err = capsys.readouterr()
    return rc, out, err, vehicle


def test_cli_once(capsys):
    rc, out, err, _ = _cli_with_vehicle(["--once", "--timeout", "5"], capsys)
    assert rc == 0, err
    assert "mode NOMINAL" in out and "ATTITUDE    roll   +5.730 deg" in out


def test_cli_once_times_out_with_exit_1(capsys):
    port = free_udp_port()  # nobody sends there
    start = time.monotonic()
    rc = main(["monitor", "--url", f"udpin:{LOOPBACK}:{port}", "--once", "--timeout", "0.3"])
    assert rc == 1 and time.monotonic() - start < 2
    err = capsys.readouterr().err
    assert "no HEARTBEAT and ATTITUDE" in err and "within 0.3 s" in err


def test_cli_list_params(capsys):
    rc, out, err, _ = _cli_with_vehicle(["--list-params", "--timeout", "5"], capsys)
    assert rc == 0, err
    assert out.splitlines() == ["RR_KP=1.5", "RR_NTAPS=4", "RR_DEADBAND=0.02"]


def test_cli_set_param_refused_exits_1(capsys):
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", "RR_NTAPS=99"], capsys)
    assert rc == 1
    assert "refused RR_NTAPS=99: out of range [1, 16]" in err
    assert vehicle.table.values["RR_NTAPS"] == 4


def test_cli_set_param_accepted(capsys):
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", "RR_NTAPS=8"], capsys)
    assert rc == 0, err
    assert out.strip() == "RR_NTAPS=8" and vehicle.table.values["RR_NTAPS"] == 8


@pytest.mark.parametrize("argv, expected", [
    (["--url", "serial0", "--once"], "expected one of"),
    (["--set-param", "RR_KP"], "expected ID=VALUE"),
    (["--set-param", "RR_KP=fast"], "is not a number"),
    (["--set-param", "A_NAME_OF_17_CHRS=1"], "longer than 16"),
    (["--timeout", "0", "--once"], "--timeout must be > 0"),
    (["--once", "--list-params"], "not allowed with"),
])
def test_cli_usage_errors_exit_2(argv, expected, capsys):
    assert main(["monitor", *argv]) == 2
    err = capsys.readouterr().err
    assert expected in err and len(err.strip().splitlines()) == 1


def _text(text, msg_id=0, seq=0):
    msg = mavlink2.MAVLink_statustext_message(mavlink2.MAV_SEVERITY_INFO, text.encode(),
                                              msg_id, seq)
    msg._header = mavlink2.MAVLink_header(msg.id, srcSystem=1, srcComponent=1)
    return msg


def test_statustext_assembler():
    asm = mc.StatusTextAssembler()
    assert asm.feed(_text("short")) == "short"
    assert asm.feed(_text("a" * 50, 5, 0)) is None
    assert asm.feed(_text("b" * 50, 6, 0)) is None  # another text interleaved
    assert asm.feed(_text("tail", 5, 1)) == "a" * 50 + "tail"
    assert asm.feed(_text("", 6, 1)) == "b" * 50


def test_rates_over_the_window():
    state = mc.MonitorState(rate_window_s=2.0)
    for i in range(300):  # 50 Hz for 6 s
        msg = mavlink2.MAVLink_attitude_message(i * 20, 0, 0, 0, 0, 0, 0)
        msg._header = mavlink2.MAVLink_header(msg.id, srcSystem=1, srcComponent=1)
        state.ingest(msg, i * 0.02)
    assert state.rates(5.99)["ATTITUDE"] == pytest.approx(50, abs=1)
    assert state.rates(20.0)["ATTITUDE"] == 0.0  # stopped: ages out of the window


# -- set_param matches the answer to its own PARAM_SET (issue 9: a false "refused") -----------

class ReadBeforeSetTable(FakeTable):
    """A table whose every ``set`` is preceded on the wire by a PARAM_VALUE of the old value,
    as when another ground station's (or our own repeated) read is served just before the set:
    the interleaving that made ``set_param`` report a refusal that did not happen."""

    link = None

    def set(self, name, value):
        self.link.params.send_value(name)  # the read's answer: the old value
        return super().set(name, value)


def test_set_param_not_fooled_by_a_read_answered_before_the_set():
    table = ReadBeforeSetTable()
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0")
    try:
        with Vehicle(conn.port.getsockname()[1], table) as vehicle:
            table.link = vehicle.link
            result = mc.set_param(conn, "RR_KP", 3.5, timeout=5)
    finally:
        conn.close()
    # MAVLink parameter protocol: the PARAM_VALUE answering PARAM_SET holds the new value
    assert result.accepted, result.message
    assert result.value == 3.5 and table.values["RR_KP"] == 3.5


def test_set_param_with_a_concurrent_reader(live):
    """Another ground station reads the same parameter every 2 ms while we set it."""
    conn, vehicle = live
    stop = threading.Event()
    # the other station (system 254) only sends: the vehicle's answers to it reach our port
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    enc = mavlink2.MAVLink(None, srcSystem=254, srcComponent=190)
    read = bytes(enc.param_request_read_encode(1, 1, b"RR_KP", -1).pack(enc))
    deadline = time.monotonic() + 5
    while vehicle.link.local_address[1] == 0 and time.monotonic() < deadline:
        time.sleep(0.01)  # the udpout socket gets its port with the first packet sent
    vehicle_addr = (LOOPBACK, vehicle.link.local_address[1])
    rx_before = vehicle.link.rx_packets

    def spam():
        while not stop.wait(0.002):
            peer.sendto(read, vehicle_addr)

    thread = threading.Thread(target=spam, daemon=True)
    thread.start()
    try:
        for value in (3.5, 4.5, 5.5):
            result = mc.set_param(conn, "RR_KP", value, timeout=5)
            assert result.accepted, result.message
            assert vehicle.table.values["RR_KP"] == value
        assert vehicle.link.rx_packets - rx_before > 50  # the reads did reach the vehicle
    finally:
        stop.set()
        thread.join(1)
        peer.close()


def test_set_param_silent_refusal_is_kept_after_retries(live):
    """A vehicle that refuses without STATUSTEXT (it only answers with the old value)."""
    conn, vehicle = live
    vehicle.link.statustext = lambda severity, text: None  # silence the refusal reason
    start = time.monotonic()
    result = mc.set_param(conn, "RR_KP", 20.0, timeout=8)
    assert not result.accepted and result.message == "vehicle kept RR_KP=1.5"
    assert len(vehicle.table.set_calls) == mc.SILENT_REFUSAL_TRIES
    assert time.monotonic() - start < 8


# -- signing ------------------------------------------------------------------------------------

SIGN_KEY = bytes(range(32))


def _key_file(tmp_path, key=SIGN_KEY, mode=0o600):
    path = tmp_path / "key"
    path.write_bytes(key)
    path.chmod(mode)
    return path


@pytest.mark.parametrize("unsigned_reads, prefix", [(True, ""), (False, "cannot read RR_NTAPS: ")])
def test_cli_set_param_on_a_keyed_vehicle_needs_the_key(capsys, unsigned_reads, prefix):
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", "RR_NTAPS=8", "--timeout", "5"], capsys,
                                              signing_key=SIGN_KEY, unsigned_reads=unsigned_reads)
    assert rc == 1 and vehicle.table.values["RR_NTAPS"] == 4
    assert err.strip() == (f"hil monitor: {prefix}the vehicle handles only signed packets: "
                           "give its key with --key FILE")
    assert vehicle.link.refused_by_reason["unsigned"] >= 1


def test_cli_set_param_with_the_wrong_key(tmp_path, capsys):
    key = _key_file(tmp_path, key=bytes(32))
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", "RR_NTAPS=8", "--key", str(key)], capsys,
                                              signing_key=SIGN_KEY)
    assert rc == 1 and vehicle.table.values["RR_NTAPS"] == 4
    assert "not the vehicle's key" in err


def test_cli_set_param_with_the_key(tmp_path, capsys):
    key = _key_file(tmp_path)
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", "RR_NTAPS=8", "--key", str(key)], capsys,
                                              signing_key=SIGN_KEY)
    assert rc == 0, err
    assert out.strip() == "RR_NTAPS=8" and vehicle.table.values["RR_NTAPS"] == 8
    assert vehicle.link.rx_refused == 0


def test_cli_key_file_open_to_others_is_a_usage_error(tmp_path, capsys):
    key = _key_file(tmp_path, mode=0o640)
    assert main(["monitor", "--key", str(key), "--once"]) == 2
    err = capsys.readouterr().err
    assert "mode 0640 lets group or others at it" in err and len(err.strip().splitlines()) == 1
