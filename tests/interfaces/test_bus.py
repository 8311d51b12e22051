"""Bus specs (interfaces/can/bus.py) and the localbus transport (interfaces/can/localbus.py).

DESIGN.md "Transports": a bus is opened from a python-can spec; the default needs no privileges
and no kernel CAN; the multi-process path runs over a transport that needs none, only on
loopback or inside a private network namespace. Any spec error is one-line BusSpecError.
"""

from __future__ import annotations

import os
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import can
import pytest

from interfaces.can import bus as busmod
from interfaces.can.bus import BusSpecError, open_bus, parse_spec
from interfaces.can.localbus import LocalBus

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _clean_can_env(monkeypatch):
    for k in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_CONFIG", "HIL_NETNS"):
        monkeypatch.delenv(k, raising=False)


# -- parse_spec -----------------------------------------------------------------------------

@pytest.mark.parametrize("spec,interface,channel", [
    ("localbus:abc", "localbus", "abc"),
    ("localbus", "localbus", "hil"),
    ("virtual:v1", "virtual", "v1"),
    ("virtual", "virtual", "hil"),
    ("socketcan:vcan3", "socketcan", "vcan3"),
    ("socketcan", "socketcan", "vcan0"),
    ("remote:ws://127.0.0.1:54701/", "remote", "ws://127.0.0.1:54701/"),
    ("udp_multicast:239.1.2.3", "udp_multicast", "239.1.2.3"),
    ("udp_multicast", "udp_multicast", "239.74.163.2"),
    ("udp_multicast:ff02::1", "udp_multicast", "ff02::1"),
    (" LocalBus : x1 ", "localbus", "x1"),
])
def test_parse_each_interface(spec, interface, channel):
    s = parse_spec(spec)
    assert (s.interface, s.channel, s.options) == (interface, channel, {})
    assert str(s) == f"{interface}:{channel}"
    assert s.multiprocess == (interface != "virtual")


def test_default_is_localbus_with_default_channel():
    s = parse_spec(None, default_channel="run-7")
    assert (s.interface, s.channel) == ("localbus", "run-7")
    assert parse_spec("").interface == "localbus"


def test_environment_is_honoured(monkeypatch):
    monkeypatch.setenv("CAN_INTERFACE", "virtual")
    monkeypatch.setenv("CAN_CHANNEL", "envchan")
    monkeypatch.setenv("CAN_CONFIG", '{"receive_own_messages": true, "bitrate": 500000}')
    s = parse_spec(None)
    assert (s.interface, s.channel) == ("virtual", "envchan")
    assert s.options == {"receive_own_messages": True, "bitrate": 500000}
    # an explicit spec wins over the environment
    assert parse_spec("localbus:x").interface == "localbus"


@pytest.mark.parametrize("config,needle", [("{nope", "not valid JSON"), ("[1, 2]", "JSON object")])
def test_bad_can_config(monkeypatch, config, needle):
    monkeypatch.setenv("CAN_CONFIG", config)
    with pytest.raises(BusSpecError, match=needle):
        parse_spec(None)


@pytest.mark.parametrize("spec,needle", [
    ("bogus:x", "unknown CAN interface"),
    ("pcan:PCAN_USBBUS1", "unknown CAN interface"),
    ("udp_multicast:1.2.3.4", "not a multicast"),
    ("udp_multicast:not-an-ip", "not an IP"),
    ("udp_multicast:2001:db8::1", "not a multicast"),
    ("remote:http://127.0.0.1:1/", "websocket URL"),
    ("localbus:has space", "localbus channel"),
    ("localbus:a/b", "localbus channel"),
])
def test_bad_specs(spec, needle):
    with pytest.raises(BusSpecError, match=needle) as e:
        parse_spec(spec)
    assert "\n" not in str(e.value)


def test_unknown_interface_from_environment(monkeypatch):
    monkeypatch.setenv("CAN_INTERFACE", "slcan")
    with pytest.raises(BusSpecError, match="unknown CAN interface"):
        parse_spec(None)


def test_socketcan_without_af_can_is_a_clear_error():
    if busmod._af_can_available():
        pytest.skip("this machine has working AF_CAN")
    with pytest.raises(BusSpecError, match="AF_CAN"):
        open_bus(parse_spec("socketcan:vcan0"))


def test_udp_multicast_refused_outside_netns():
    with pytest.raises(BusSpecError, match="network namespace"):
        open_bus(parse_spec("udp_multicast:239.74.163.2"))


def test_remote_without_url_refused_at_open():
    with pytest.raises(BusSpecError, match="needs a URL"):
        open_bus(parse_spec("remote"))


# -- localbus in one process ----------------------------------------------------------------

def _msg(i: int) -> can.Message:
    return can.Message(arbitration_id=0x100 + (i % 0x600), data=struct.pack("<II", i, ~i & 0xFFFFFFFF),
                       is_extended_id=False)


@pytest.fixture
def busdir(tmp_path):
    return str(tmp_path / "bus")


def test_two_buses_exchange_5000_frames_in_order(busdir):
    a = open_bus(parse_spec(f"localbus:{busdir}"))
    b = open_bus(parse_spec(f"localbus:{busdir}"))
    n = 5000
    got: list[can.Message] = []

    def reader():
        while len(got) < n:
            m = b.recv(5.0)  # bounded: a stall ends the reader
            if m is None:
                return
            got.append(m)

    th = threading.Thread(target=reader)
    th.start()
    try:
        for i in range(n):
            a.send(_msg(i))
        th.join(30)
        assert not th.is_alive()
        # lossless and FIFO per sender, like a CAN bus
        assert len(got) == n
        assert [struct.unpack("<I", bytes(m.data[:4]))[0] for m in got] == list(range(n))
        assert all(m.arbitration_id == _msg(i).arbitration_id and not m.is_extended_id
                   for i, m in enumerate(got))
        assert a.recv(0.05) is None  # no self-echo by default
    finally:
        a.shutdown()
        b.shutdown()


def test_flags_survive(busdir):
    a, b = LocalBus(busdir), LocalBus(busdir)
    try:
        a.send(can.Message(arbitration_id=0x1ABCDEF0, data=b"\x01\x02", is_extended_id=True))
        a.send(can.Message(arbitration_id=0x123, is_remote_frame=True, dlc=4, is_extended_id=False))
        m1, m2 = b.recv(2.0), b.recv(2.0)
        assert m1.is_extended_id and m1.arbitration_id == 0x1ABCDEF0 and bytes(m1.data) == b"\x01\x02"
        assert m2.is_remote_frame and m2.dlc == 4
    finally:
        a.shutdown()
        b.shutdown()


def test_receive_own_messages(busdir):
    a = LocalBus(busdir, receive_own_messages=True)
    b = LocalBus(busdir)
    try:
        a.send(_msg(7))
        own = a.recv(2.0)
        assert own is not None and bytes(own.data) == bytes(_msg(7).data)
        assert b.recv(2.0) is not None
        assert b.recv(0.05) is None
    finally:
        a.shutdown()
        b.shutdown()


def test_shut_down_bus_is_forgotten(busdir):
    a, b, c = LocalBus(busdir), LocalBus(busdir), LocalBus(busdir)
    try:
        a.send(_msg(1))
        assert b.recv(2.0) is not None and c.recv(2.0) is not None
        c_path = c._path
        c.shutdown()
        assert not c_path.exists()
        a.send(_msg(2))  # must not raise
        assert struct.unpack("<I", bytes(b.recv(2.0).data[:4]))[0] == 2
    finally:
        a.shutdown()
        b.shutdown()


def test_crashed_peer_is_forgotten(busdir):
    # a peer that died without unlinking its socket file (SIGKILL): sendto is refused; the
    # sender drops that peer, unlinks the stale file and keeps serving the live one
    a, b = LocalBus(busdir), LocalBus(busdir)
    stale = Path(busdir) / "99999-dead.sock"
    s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    s.bind(str(stale))
    s.close()
    try:
        assert stale.exists()
        a.send(_msg(3))
        assert not stale.exists()
        assert str(stale) not in a._peers
        assert b.recv(2.0) is not None
        a.send(_msg(4))
        assert b.recv(2.0) is not None
    finally:
        a.shutdown()
        b.shutdown()


def test_python_can_opens_it_by_name(busdir):
    # entry point can.interface = localbus (pip install -e)
    a = can.Bus(interface="localbus", channel=busdir)
    b = can.Bus(interface="localbus", channel=busdir)
    try:
        assert isinstance(a, LocalBus)
        a.send(_msg(5))
        assert b.recv(2.0) is not None
    finally:
        a.shutdown()
        b.shutdown()


def test_named_channel_under_hil_localbus_dir(monkeypatch, tmp_path):
    monkeypatch.setenv("HIL_LOCALBUS_DIR", str(tmp_path))
    a, b = LocalBus("named"), LocalBus("named")
    try:
        assert (tmp_path / "named").is_dir()
        a.send(_msg(6))
        assert b.recv(2.0) is not None
    finally:
        a.shutdown()
        b.shutdown()


# -- localbus across two processes ----------------------------------------------------------

def test_two_processes_in_order(busdir):
    # bench/echo.py: a child process echoes 0x700 requests as 0x701 replies
    n = 2000
    spec = f"localbus:{busdir}"
    bus = open_bus(parse_spec(spec))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([sys.executable, str(ROOT / "bench" / "echo.py"), "--serve", spec, str(n)],
                             stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert child.stdout.readline().strip() == "ready"
        got = []
        window = 8  # below the kernel's datagram queue length; the echo never blocks for long
        for start in range(0, n, window):
            for i in range(start, min(n, start + window)):
                bus.send(can.Message(arbitration_id=0x700, data=struct.pack("<II", i, 0), is_extended_id=False))
            while len(got) < min(n, start + window):
                m = bus.recv(5.0)
                assert m is not None, f"echo stalled after {len(got)} frames"
                if m.arbitration_id == 0x701:
                    got.append(struct.unpack("<I", bytes(m.data[:4]))[0])
        assert got == list(range(n))
        assert child.wait(10) == 0
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(5)
        bus.shutdown()


# regression: a peer joining within the same coarse mtime tick was never heard (fixed in localbus)
def test_peer_joining_right_after_a_send_receives_frames(busdir):
    a, b = LocalBus(busdir), LocalBus(busdir)
    c = None
    try:
        a.send(_msg(1))  # a reads the peer list: [b]
        before = os.stat(busdir).st_mtime_ns
        c = LocalBus(busdir)  # a new node joins the bus
        # make the join land in the same mtime interval deterministically (this is what the
        # coarse timestamp does on its own almost every time, see the reason above)
        os.utime(busdir, ns=(before, before))
        # the sender checks its directory at most every localbus._CHECK_NS (1 ms) of sending:
        # a frame sent 2 ms later reaches the new node
        a.send(_msg(10))
        time.sleep(2e-3)
        a.send(_msg(11))
        assert c.recv(0.5) is not None, "a node that joined the bus never hears the other node"
    finally:
        for x in (a, b, c):
            if x is not None:
                x.shutdown()
