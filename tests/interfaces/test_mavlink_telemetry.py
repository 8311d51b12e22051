"""TelemetryLink: MAVLink 2 framing, message contents, commands, robustness, fd sockets.

All traffic is on 127.0.0.1 with ports chosen by the kernel (bind to port 0); every receive
has a timeout. Helpers here (``ground``, ``recv``, ``free_udp_port``, ``pair_link``,
``drain``) are shared with the other MAVLink test modules.
"""

from __future__ import annotations

import socket
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import (
    DEFAULT_SENSORS_PRESENT,
    STATUSTEXT_CHUNK,
    TelemetryLink,
    check_named_value_name,
    mavutil_v2,
    statustext_chunks,
)

LOOPBACK = "127.0.0.1"


# -- helpers shared by the MAVLink tests ------------------------------------------------------

def free_udp_port() -> int:
    """A UDP port on loopback that was free a moment ago (bind to 0, read, close)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


def ground():
    """A pymavlink ground station listening on udpin:127.0.0.1:<kernel port>; (conn, port)."""
    mavutil = mavutil_v2()
    conn = mavutil.mavlink_connection(f"udpin:{LOOPBACK}:0", source_system=255,
                                      source_component=190)
    return conn, conn.port.getsockname()[1]


def recv(conn, kind, timeout: float = 2.0, cond=None, link: TelemetryLink | None = None):
    """The next message of type ``kind`` (str or list) meeting ``cond``; polls ``link``
    meanwhile so it can answer. AssertionError after ``timeout`` s."""
    kinds = [kind] if isinstance(kind, str) else list(kind)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if link is not None:
            link.poll()
        msg = conn.recv_match(type=kinds, blocking=True, timeout=0.02)
        if msg is not None and (cond is None or cond(msg)):
            return msg
    raise AssertionError(f"no {kinds} within {timeout} s")


def pair_link(**kwargs):
    """A link over one end of a Unix datagram socketpair; (link, other end, parser)."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_DGRAM)
    link = TelemetryLink.from_socket_fd(a.detach(), **kwargs)
    b.settimeout(1.0)
    return link, b, mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)


def drain(sock: socket.socket, parser, wait: float = 0.05) -> list:
    """Every message waiting on ``sock`` (first read waits up to ``wait`` s)."""
    out = []
    sock.settimeout(wait)
    while True:
        try:
            data = sock.recv(65535)
        except (TimeoutError, BlockingIOError):
            return out
        sock.settimeout(0.0)
        out.extend(m for m in (parser.parse_buffer(data) or ()) if m.get_type() != "BAD_DATA")


@pytest.fixture
def gs_link():
    """(ground conn, link) with the link sending to the ground station over UDP loopback."""
    conn, port = ground()
    link = TelemetryLink(f"udpout:{LOOPBACK}:{port}", system_id=7, component_id=1,
                         modes=("INIT", "NOMINAL", "SAFE"))
    yield conn, link
    link.close()
    conn.close()


def _handshake(conn, link):
    """Make the ground station know the link's address (udpin answers whoever spoke)."""
    link.heartbeat("INIT", False, False)
    recv(conn, "HEARTBEAT")


# -- framing ----------------------------------------------------------------------------------

def test_every_packet_is_mavlink2_framed():
    """MAVLink 2 magic 0xFD on the wire, whatever mavutil's global mode is."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as rx:
        rx.bind((LOOPBACK, 0))
        rx.settimeout(2.0)
        with TelemetryLink(f"udpout:{LOOPBACK}:{rx.getsockname()[1]}") as link:
            link.heartbeat("INIT", False, False)
            link.attitude(1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            first = rx.recv(65535)
            second = rx.recv(65535)
    assert first[0] == 0xFD and second[0] == 0xFD
    assert first[7] | first[8] << 8 | first[9] << 16 == mavlink2.MAVLINK_MSG_ID_HEARTBEAT


def test_mavutil_v2_helper_makes_ground_stations_send_v2():
    mavutil = mavutil_v2()
    assert mavutil.mavlink.WIRE_PROTOCOL_VERSION == "2.0"
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as rx:
        rx.bind((LOOPBACK, 0))
        rx.settimeout(2.0)
        out = mavutil.mavlink_connection(f"udpout:{LOOPBACK}:{rx.getsockname()[1]}")
        out.mav.heartbeat_send(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        assert rx.recv(65535)[0] == 0xFD
        out.close()


# -- message contents ---------------------------------------------------------------------------

def test_heartbeat_fields_and_mode_mapping(gs_link):
    conn, link = gs_link
    link.heartbeat("NOMINAL", True, False)
    hb = recv(conn, "HEARTBEAT")
    assert hb.get_srcSystem() == 7 and hb.get_srcComponent() == 1
    assert hb.type == mavlink2.MAV_TYPE_GENERIC
    assert hb.autopilot == mavlink2.MAV_AUTOPILOT_GENERIC
    assert hb.base_mode == (mavlink2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                            | mavlink2.MAV_MODE_FLAG_SAFETY_ARMED)
    assert hb.custom_mode == 1  # index of NOMINAL in modes
    assert hb.system_status == mavlink2.MAV_STATE_ACTIVE
    assert hb.mavlink_version == 3
    text = recv(conn, "STATUSTEXT")
    assert text.text == "mode NOMINAL (custom_mode 1)"

    link.heartbeat("SAFE", False, True)
    hb = recv(conn, "HEARTBEAT")
    assert hb.custom_mode == 2 and hb.system_status == mavlink2.MAV_STATE_CRITICAL
    assert not hb.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
    texts = [recv(conn, "STATUSTEXT").text for _ in range(2)]
    assert texts == ["mode SAFE (custom_mode 2)", "failsafe"]

    link.heartbeat("BRAND_NEW", False, False)  # not in `modes`: appended, stable number
    hb = recv(conn, "HEARTBEAT")
    assert hb.custom_mode == 3 and hb.system_status == mavlink2.MAV_STATE_STANDBY
    assert link.modes == {"INIT": 0, "NOMINAL": 1, "SAFE": 2, "BRAND_NEW": 3}


def test_mode_text_sent_only_on_change():
    link, peer, parser = pair_link(modes=("A",))
    for _ in range(3):
        link.heartbeat("A", False, False)
    kinds = [m.get_type() for m in drain(peer, parser)]
    assert kinds == ["HEARTBEAT", "STATUSTEXT", "HEARTBEAT", "HEARTBEAT"]
    link.close()


def test_attitude_values(gs_link):
    conn, link = gs_link
    link.attitude(123456, 0.1, -0.2, 3.0, 0.5, -0.25, 1e-3)
    att = recv(conn, "ATTITUDE")
    assert att.time_boot_ms == 123456
    got = (att.roll, att.pitch, att.yaw, att.rollspeed, att.pitchspeed, att.yawspeed)
    assert got == pytest.approx((0.1, -0.2, 3.0, 0.5, -0.25, 1e-3), rel=1e-6)


def test_sys_status_bitmasks_and_units(gs_link):
    conn, link = gs_link
    link.sys_status(True, 123, 4, 25)
    ok = recv(conn, "SYS_STATUS")
    assert ok.onboard_control_sensors_present == DEFAULT_SENSORS_PRESENT
    assert ok.onboard_control_sensors_present & mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO
    assert ok.onboard_control_sensors_enabled == DEFAULT_SENSORS_PRESENT
    assert ok.onboard_control_sensors_health == DEFAULT_SENSORS_PRESENT
    assert ok.load == 123 and ok.errors_comm == 4
    assert ok.drop_rate_comm == 250  # 25 permille = 2.5 % = 250 c%
    assert ok.voltage_battery == 0xFFFF and ok.battery_remaining == -1

    link.sys_status(False, 5000, 10**6, 10**4)
    bad = recv(conn, "SYS_STATUS")
    assert not bad.onboard_control_sensors_health & mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO
    assert bad.onboard_control_sensors_health & mavlink2.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    assert bad.errors_comm == 65535 and bad.drop_rate_comm == 10000  # saturated, not wrapped


def test_named_value_float_names(gs_link):
    conn, link = gs_link
    link.register_named_value("p_err")
    link.named_value_float(10, "p_err", 0.125)
    link.named_value_float(20, "TEN_CHARSx", -3.5)  # exactly 10: the maximum
    first = recv(conn, "NAMED_VALUE_FLOAT")
    second = recv(conn, "NAMED_VALUE_FLOAT")
    assert (first.name, first.value, first.time_boot_ms) == ("p_err", 0.125, 10)
    assert (second.name, second.value) == ("TEN_CHARSx", -3.5)


@pytest.mark.parametrize("name", ["ELEVEN_CHRS", "", "ünï"])
def test_named_value_float_bad_names_refused_not_truncated(name):
    with pytest.raises(ValueError):
        check_named_value_name(name)
    link, _peer, _ = pair_link()
    with pytest.raises(ValueError):
        link.register_named_value(name)
    with pytest.raises(ValueError):
        link.named_value_float(0, name, 1.0)
    assert link.tx_packets == 0
    link.close()


def test_statustext_short_is_one_message(gs_link):
    conn, link = gs_link
    link.statustext(mavlink2.MAV_SEVERITY_NOTICE, "x" * STATUSTEXT_CHUNK)
    msg = recv(conn, "STATUSTEXT")
    assert (msg.text, msg.id, msg.chunk_seq, msg.severity) == (
        "x" * 50, 0, 0, mavlink2.MAV_SEVERITY_NOTICE)


def test_statustext_long_is_chunked_with_id_and_seq(gs_link):
    conn, link = gs_link
    text = "".join(chr(ord("a") + i % 26) for i in range(123))
    link.statustext(mavlink2.MAV_SEVERITY_WARNING, text)
    link.statustext(mavlink2.MAV_SEVERITY_WARNING, "y" * 100)  # exact multiple of 50
    chunks = [recv(conn, "STATUSTEXT") for _ in range(6)]
    first, second = chunks[:3], chunks[3:]
    assert [c.chunk_seq for c in first] == [0, 1, 2]
    assert len({c.id for c in first}) == 1 and first[0].id != 0
    assert "".join(c.text for c in first) == text
    assert [len(c.text) for c in first] == [50, 50, 23]
    # 100 chars: two full chunks and an empty one whose NUL marks the end
    assert [c.text for c in second] == ["y" * 50, "y" * 50, ""]
    assert [c.chunk_seq for c in second] == [0, 1, 2]
    assert second[0].id not in (0, first[0].id)


def test_statustext_chunks_are_bounded():
    assert len(statustext_chunks("z" * 10_000)) == 8
    assert statustext_chunks("héllo") == [b"h?llo"]


def test_servo_and_actuator_outputs(gs_link):
    conn, link = gs_link
    link.servo_output_raw(1_000_000, [1500, 1100, 70000, -5])
    servo = recv(conn, "SERVO_OUTPUT_RAW")
    assert (servo.time_usec, servo.servo1_raw, servo.servo2_raw) == (1_000_000, 1500, 1100)
    assert (servo.servo3_raw, servo.servo4_raw, servo.servo16_raw) == (65535, 0, 0)
    link.actuator_output_status(42, [0.5, -1.0, float("nan")])
    act = recv(conn, "ACTUATOR_OUTPUT_STATUS")
    assert act.time_usec == 42 and act.active == 0b011
    assert act.actuator[:3] == [0.5, -1.0, 0.0]


# -- commands ---------------------------------------------------------------------------------

def test_command_long_callback_and_ack(gs_link):
    conn, link = gs_link
    calls = []

    def on_command(cmd, params):
        calls.append((cmd, params))
        if cmd == mavlink2.MAV_CMD_COMPONENT_ARM_DISARM:
            return mavlink2.MAV_RESULT_ACCEPTED
        if cmd == mavlink2.MAV_CMD_DO_SET_MODE:
            return mavlink2.MAV_RESULT_DENIED, "not in flight"
        return None

    link.on_command = on_command
    _handshake(conn, link)
    conn.mav.command_long_send(7, 1, mavlink2.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                               1, 0, 0, 0, 0, 0, 0)
    ack = recv(conn, "COMMAND_ACK", link=link)
    assert ack.command == mavlink2.MAV_CMD_COMPONENT_ARM_DISARM
    assert ack.result == mavlink2.MAV_RESULT_ACCEPTED
    assert ack.target_system == 255 and ack.target_component == 190
    assert calls[0][0] == mavlink2.MAV_CMD_COMPONENT_ARM_DISARM and calls[0][1][0] == 1.0

    conn.mav.command_long_send(7, 1, mavlink2.MAV_CMD_DO_SET_MODE, 0, 0, 0, 0, 0, 0, 0, 0)
    ack = recv(conn, "COMMAND_ACK", link=link)
    assert ack.result == mavlink2.MAV_RESULT_DENIED
    assert recv(conn, "STATUSTEXT", link=link).text == "refused DO_SET_MODE: not in flight"

    conn.mav.command_long_send(7, 1, mavlink2.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 0, 0)
    ack = recv(conn, "COMMAND_ACK", link=link)
    assert (ack.command, ack.result) == (mavlink2.MAV_CMD_NAV_LAND,
                                         mavlink2.MAV_RESULT_UNSUPPORTED)
    text = recv(conn, "STATUSTEXT", link=link)
    assert text.text == "refused NAV_LAND: unsupported"
    assert text.severity == mavlink2.MAV_SEVERITY_WARNING


def test_unknown_command_without_callback_and_other_targets_ignored():
    link, peer, parser = pair_link(system_id=3)
    peer.send(parser.command_long_encode(9, 1, 54321, 0, 0, 0, 0, 0, 0, 0, 0).pack(parser))
    link.poll()
    assert drain(peer, parser) == []  # for system 9, not us: no answer
    peer.send(parser.command_long_encode(3, 0, 54321, 0, 0, 0, 0, 0, 0, 0, 0).pack(parser))
    link.poll()
    got = drain(peer, parser)
    assert [m.get_type() for m in got] == ["COMMAND_ACK", "STATUSTEXT"]
    assert got[0].result == mavlink2.MAV_RESULT_UNSUPPORTED
    assert got[1].text == "refused 54321: unsupported"
    link.close()


def test_callback_exception_is_a_failed_command_not_a_crash():
    def boom(cmd, params):
        raise RuntimeError("law not initialised")

    link, peer, parser = pair_link(on_command=boom)
    peer.send(parser.command_long_encode(1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0).pack(parser))
    link.poll()
    ack, text = drain(peer, parser)
    assert ack.result == mavlink2.MAV_RESULT_FAILED
    assert text.text == "refused COMPONENT_ARM_DISARM: law not initialised"
    link.close()


def test_request_heartbeat_repeats_mode_name_and_capabilities():
    link, peer, parser = pair_link(modes=("INIT", "RUN"))
    link.heartbeat("RUN", True, False)
    drain(peer, parser)
    peer.send(parser.command_long_encode(1, 1, mavlink2.MAV_CMD_REQUEST_MESSAGE, 0,
                                         mavlink2.MAVLINK_MSG_ID_HEARTBEAT,
                                         0, 0, 0, 0, 0, 0).pack(parser))
    peer.send(parser.command_long_encode(1, 1, mavlink2.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
                                         0, 1, 0, 0, 0, 0, 0, 0).pack(parser))
    link.poll()
    got = drain(peer, parser)
    assert [m.get_type() for m in got] == ["COMMAND_ACK", "HEARTBEAT", "STATUSTEXT",
                                           "COMMAND_ACK", "AUTOPILOT_VERSION"]
    assert got[1].custom_mode == 1 and got[2].text == "mode RUN (custom_mode 1)"
    caps = got[4].capabilities
    assert caps & mavlink2.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert caps & mavlink2.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
    link.close()


# -- robustness -------------------------------------------------------------------------------

def _icmp_refusal_reported(port: int) -> bool:
    """Does this kernel report ICMP port-unreachable to a connected UDP socket?"""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.connect((LOOPBACK, port))
        for _ in range(5):
            try:
                probe.send(b"x")
                time.sleep(0.01)
                probe.send(b"x")
            except ConnectionRefusedError:
                return True
    return False


def test_sending_with_nobody_listening_never_raises():
    port = free_udp_port()
    plain = TelemetryLink(f"udpout:{LOOPBACK}:{port}")
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.connect((LOOPBACK, port))  # connected: ICMP errors come back as ECONNREFUSED
    connected = TelemetryLink.from_socket_fd(s.detach())
    for i in range(10):
        for link in (plain, connected):
            link.heartbeat("INIT", False, False)
            link.attitude(i, 0, 0, 0, 0, 0, 0)
            link.statustext(mavlink2.MAV_SEVERITY_INFO, "t" * 120)
            link.poll()
        time.sleep(0.005)
    assert plain.tx_packets == connected.tx_packets > 0
    if _icmp_refusal_reported(port):
        assert connected.tx_errors + connected.rx_errors > 0  # the error path was exercised
    plain.close()
    connected.close()


def test_malformed_input_never_raises():
    link, peer, parser = pair_link()
    garbage = [b"", b"\xfd", b"\xfd\xff" + bytes(300), bytes(range(256)),
               b"\xfe\x09\x00\x01\x01\x00" + bytes(11)]
    good = parser.heartbeat_encode(6, 8, 0, 0, 0).pack(parser)
    corrupt = bytearray(good)
    corrupt[-1] ^= 0xFF  # bad CRC
    for data in garbage + [bytes(corrupt), good]:
        peer.send(data)
    handled = link.poll()
    assert handled == 1 and link.rx_packets == 1 and link.rx_bad >= 1
    link.close()


# -- sockets from outside -----------------------------------------------------------------------

def test_from_socket_fd_socketpair_both_ways():
    link, peer, parser = pair_link(system_id=4)
    link.heartbeat("INIT", False, False)
    got = drain(peer, parser)
    assert got[0].get_type() == "HEARTBEAT" and got[0].get_srcSystem() == 4
    assert link.url.startswith("fd:")
    link.close()
    peer.close()


def test_from_socket_fd_unconnected_udp_with_remote_and_replies():
    conn, port = ground()
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))  # as a parent process outside the namespace would make it
    link = TelemetryLink.from_socket_fd(s.detach(), remote=(LOOPBACK, port),
                                        on_command=lambda c, p: mavlink2.MAV_RESULT_ACCEPTED)
    link.heartbeat("INIT", False, False)
    assert recv(conn, "HEARTBEAT").get_srcSystem() == 1
    conn.mav.command_long_send(1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0)
    assert recv(conn, "COMMAND_ACK", link=link).result == mavlink2.MAV_RESULT_ACCEPTED
    link.close()
    conn.close()


def test_udpin_link_answers_whoever_spoke():
    port = free_udp_port()
    link = TelemetryLink(f"udpin:{LOOPBACK}:{port}")
    mavutil = mavutil_v2()
    gcs = mavutil.mavlink_connection(f"udpout:{LOOPBACK}:{port}", source_system=255)
    gcs.mav.heartbeat_send(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    deadline = time.monotonic() + 2
    while link.poll() == 0 and time.monotonic() < deadline:
        time.sleep(0.005)
    link.attitude(5, 0.3, 0, 0, 0, 0, 0)
    assert recv(gcs, "ATTITUDE").roll == pytest.approx(0.3)
    link.close()
    gcs.close()


def test_bad_urls_and_sockets_are_refused():
    for url in ("tcp:127.0.0.1:5760", "udpout:127.0.0.1", "udpout:127.0.0.1:x",
                "udpout:127.0.0.1:70000"):
        with pytest.raises(ValueError):
            TelemetryLink(url)
    stream = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    with pytest.raises(ValueError):
        TelemetryLink.from_socket_fd(stream.detach())


# -- counters that reach the run's summary (issue 9) ---------------------------------------------

def test_handler_exceptions_are_counted_with_their_text(tmp_path):
    # before: an exception of a handler was swallowed into rx_bad (as if the input were garbage)
    def boom(cmd, params):
        raise RuntimeError("law not initialised")

    link, peer, parser = pair_link(on_command=boom, tlog_path=str(tmp_path / "t.tlog"))
    link._dispatch = lambda msg: (_ for _ in ()).throw(KeyError("PARAM_X"))  # a broken handler
    peer.send(parser.heartbeat_encode(6, 8, 0, 0, 0).pack(parser))
    link.poll()
    c = link.counters()
    assert c["handler_errors"] == 1 and c["rx_bad"] == 0 and c["rx_packets"] == 1
    assert c["last_handler_error"] == "KeyError: 'PARAM_X'"
    del link._dispatch
    peer.send(parser.command_long_encode(1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0).pack(parser))
    link.poll()
    c = link.counters()
    assert c["handler_errors"] == 2 and c["last_handler_error"] == "RuntimeError: law not initialised"
    assert set(c) >= {"tx_packets", "tx_errors", "rx_errors", "tlog_records", "tlog_errors"}
    assert c["tlog_records"] >= 2 and c["tlog_errors"] == 0
    link.close()


def test_flush_puts_the_tlog_on_disk_now(tmp_path):
    path = tmp_path / "t.tlog"
    link, peer, parser = pair_link(tlog_path=str(path))
    link.heartbeat("INIT", False, False)
    size_before = path.stat().st_size
    link.flush()
    assert size_before == 0 and path.stat().st_size > 8  # buffered until the flush
    link.close()


@pytest.mark.parametrize("url,ok", [
    ("none", True), ("udpout:127.0.0.1:14550", True), ("udpin:0.0.0.0:14550", True),
    ("udp:localhost:14550", True), ("udpin:127.0.0.1:0", True),
    ("bogus", False), ("udpout:127.0.0.1", False), ("udpout:127.0.0.1:x", False),
    ("udpout:127.0.0.1:70000", False), ("udpout:127.0.0.1:0", False),
    ("udpout:example.invalid:14550", False), ("tcp:127.0.0.1:5760", False), ("", False),
])
def test_check_url(url, ok):
    from interfaces.mavlink.telemetry import check_url

    why = check_url(url)
    assert (why is None) == ok, why
    if why is not None:
        assert "\n" not in why and url in why or url == ""
