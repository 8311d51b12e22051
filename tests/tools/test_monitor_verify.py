"""``hil monitor --key`` authenticates what it receives (issue 14).

A keyed monitor shows and answers only packets correctly signed with its key and fresh, by the
flight software's own rules (MAVLink 2 signing spec: signature = first 6 bytes of
sha256(key + packet); a timestamp not newer than its stream's last is a replay; a new stream at
most one minute old; our bound: at most 60 s ahead); every other packet is counted by reason and
dropped. Attackers are bare pymavlink encoders (tests/interfaces/test_mavlink_signing.packer),
the vehicle a real TelemetryLink (tests/tools/test_monitor_cmd.Vehicle); all on loopback.
"""

from __future__ import annotations

import io
import socket
import threading
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from tests.interfaces.test_mavlink_signing import OTHER_KEY, _bit_flipped, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, free_udp_port
from tests.tools.test_monitor_cmd import SIGN_KEY, Vehicle, _key_file
from tools import monitor_cmd as mc
from tools.cli import main


def _heartbeat(mav, custom_mode: int = 7) -> bytes:
    """A vehicle HEARTBEAT (the encoder's ids: system 255 / component 190)."""
    return bytes(mav.heartbeat_encode(mavlink2.MAV_TYPE_GENERIC, mavlink2.MAV_AUTOPILOT_GENERIC,
                                      0, custom_mode, mavlink2.MAV_STATE_ACTIVE).pack(mav))


def _received(conn, timeout: float = 0.5) -> list:
    """Every message the connection hands on within ``timeout`` s."""
    out, end = [], time.monotonic() + timeout
    while time.monotonic() < end:
        msg = conn.recv_msg()
        if msg is None:
            conn.select(0.02)
        elif msg.get_type() != "BAD_DATA":
            out.append(msg)
    return out


@pytest.fixture
def keyed_monitor():
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0", key=SIGN_KEY)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.bind((LOOPBACK, 0))
    yield conn, sender, conn.port.getsockname()
    sender.close()
    conn.close()


@pytest.mark.parametrize("reason, packet", [
    ("unsigned", lambda: _heartbeat(packer(None, time.time))),
    ("bad_signature", lambda: _bit_flipped(_heartbeat(packer(SIGN_KEY, time.time, link_id=2)))),
    ("bad_signature", lambda: _heartbeat(packer(OTHER_KEY, time.time, link_id=3))),
    ("stale_timestamp", lambda: _heartbeat(packer(SIGN_KEY, time.time, link_id=4, offset_s=-61.0))),
    ("future_timestamp", lambda: _heartbeat(packer(SIGN_KEY, time.time, link_id=5, offset_s=3600.0))),
], ids=["unsigned", "bit-flipped", "wrong-key", "61s-old", "3600s-ahead"])
def test_keyed_monitor_drops_and_counts_what_is_not_authentic(keyed_monitor, reason, packet):
    conn, sender, addr = keyed_monitor
    sender.sendto(packet(), addr)
    assert _received(conn, 0.3) == []
    assert conn.refused[reason] == 1 and sum(conn.refused.values()) == 1
    assert conn.refused_vehicle_heartbeats == 1
    # the sender of a refused packet is not taken as a peer (the monitor's writes go to peers)
    assert sender.getsockname() not in conn.clients
    good = packer(SIGN_KEY, time.time, link_id=6)
    sender.sendto(_heartbeat(good, custom_mode=3), addr)
    got = _received(conn, 0.3)
    assert [(m.get_type(), m.custom_mode) for m in got] == [("HEARTBEAT", 3)]
    assert sender.getsockname() in conn.clients


def test_keyed_monitor_refuses_a_replayed_packet(keyed_monitor):
    conn, sender, addr = keyed_monitor
    captured = _heartbeat(packer(SIGN_KEY, time.time, link_id=1))
    for _ in range(3):
        sender.sendto(captured, addr)
    assert len(_received(conn, 0.3)) == 1
    assert conn.refused["replayed"] == 2


def test_live_view_shows_only_the_vehicle_not_the_forger():
    """An attacker impersonating the vehicle (its system/component ids, unsigned) floods the
    monitor with a roll of 1 rad and another mode: the keyed live view shows only the vehicle's
    0.1 rad (5.730 deg) and its mode, and counts the forgeries."""
    conn = mc.open_connection(f"udpin:{LOOPBACK}:0", key=SIGN_KEY)
    addr = conn.port.getsockname()
    stop = threading.Event()
    forger = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)

    def flood():
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            while not stop.wait(0.005):
                s.sendto(_heartbeat(forger, custom_mode=2), addr)
                s.sendto(bytes(forger.attitude_encode(0, 1.0, 0, 0, 3.0, 0, 0).pack(forger)), addr)

    thread = threading.Thread(target=flood, daemon=True)
    out = io.StringIO()
    try:
        with Vehicle(addr[1], signing_key=SIGN_KEY):
            thread.start()
            mc.run_live(conn, out, tty=False, duration=1.5, refresh_s=0.25)
    finally:
        stop.set()
        thread.join(1)
        conn.close()
    lines = [ln for ln in out.getvalue().splitlines() if ln.startswith("[")]
    shown = [ln for ln in lines if "roll" in ln]
    assert shown, out.getvalue()
    assert all("roll +5.73deg" in ln and "NOMINAL" in ln for ln in shown), out.getvalue()
    assert "refused unsigned=" in lines[-1]
    assert int(lines[-1].split("refused unsigned=")[1].split()[0]) >= 50  # 2 per 5 ms for 1.5 s


@pytest.mark.parametrize("vehicle_key, monitor_key, hint", [
    (None, SIGN_KEY, "the vehicle's packets are not signed (it runs without --mavlink-key)"),
    (SIGN_KEY, bytes(32), "not signed with --key FILE: not the vehicle's key"),
], ids=["vehicle-without-key", "wrong-key"])
def test_once_with_a_key_the_vehicle_does_not_sign_with_says_why(tmp_path, capsys, vehicle_key,
                                                                 monitor_key, hint):
    key = _key_file(tmp_path, key=monitor_key)
    port = free_udp_port()
    start = time.monotonic()
    with Vehicle(port, signing_key=vehicle_key):
        rc = main(["monitor", "--url", f"udpin:{LOOPBACK}:{port}", "--once", "--timeout", "10",
                   "--key", str(key)])
    err = capsys.readouterr().err
    assert rc == 1 and err.startswith("hil monitor: ") and hint in err
    assert len(err.strip().splitlines()) == 1
    # given up after 3 refused HEARTBEATs (the stand-in vehicle sends 10 a second), not at 10 s
    assert time.monotonic() - start < 5


def test_once_with_the_key_shows_the_vehicle(tmp_path, capsys):
    port = free_udp_port()
    with Vehicle(port, signing_key=SIGN_KEY):
        rc = main(["monitor", "--url", f"udpin:{LOOPBACK}:{port}", "--once", "--timeout", "5",
                   "--key", str(_key_file(tmp_path))])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "mode NOMINAL" in out and "ATTITUDE    roll   +5.730 deg" in out
    assert "REFUSED" not in out


def test_screen_and_line_show_the_refused_counts():
    state = mc.MonitorState(refused={"unsigned": 3, "bad_signature": 0, "replayed": 1})
    snap = state.snapshot(0.0)
    assert snap["refused"] == {"unsigned": 3, "replayed": 1}
    assert "REFUSED     unsigned 3  replayed 1  (not signed with --key" in mc.format_screen(snap)
    assert mc.format_line(snap).endswith("| refused unsigned=3 replayed=1")
