"""Review 14c of issue 14: another local user binds the fsw's (or ``hil monitor``'s) udpin
port too and takes every datagram meant for it.

``TelemetryLink`` binds a udpin address with ``SO_REUSEADDR`` (``interfaces/mavlink/telemetry.py``)
and ``hil monitor`` opens ``udpin:`` (its default, ``udpin:127.0.0.1:14550``) through pymavlink,
which sets it too. On Linux two UDP sockets that both set ``SO_REUSEADDR`` may bind the same
address and port *whatever their users*, and a unicast datagram goes to the socket bound last.
So any local user who binds the port after the run started receives the ground station's
packets instead of the fsw (or the vehicle's packets instead of the monitor):

- without a key, the ground station's parameter writes and commands are lost (and read);
- with a key, signing does not help: the attacker, who cannot forge, still withholds the
  station's correctly signed PARAM_SET and may release it whenever they like: a stream the fsw
  has seen accepts any newer timestamp, however old (``Verifier.check`` bounds only a *new*
  stream's age), so a captured write can be applied minutes later, at a moment the attacker picks.

Claims this contradicts: README (MAVLink 2 signing) says what an attacker without the key can
still do to a keyed link, floods ("signing authenticates, it does not keep the link up"), and
nothing of this; README (Transports) "Where others share the machine, use ``localbus`` (private
to your user)": the bus is private, the telemetry port is not. ``_check_udpin_free`` in ``hil
run`` checks the port once, before the fsw binds it. (Binding without SO_REUSEADDR is enough
here: UDP has no TIME_WAIT, so a restarted fsw can still bind its port at once.)

Reproduced on main 8a9c7be (root here; the attacker is a forked child with uid 65534): both
tests fail: the other user's bind succeeds and it receives the station's packet.
"""

from __future__ import annotations

import os
import socket
import time

import pytest

from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer, param_set

NOBODY = 65534
LOOPBACK = "127.0.0.1"

pytestmark = pytest.mark.skipif(os.getuid() != 0, reason="needs root to play another local user")


def _other_user_binds(port: int) -> tuple[int, int]:
    """Fork a process of uid 65534 that binds 127.0.0.1:``port`` with SO_REUSEADDR (as any
    program may) and reports on a pipe "bound" or "refused", then the first datagram it gets."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the attacker
        try:
            os.close(r)
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind((LOOPBACK, port))
            except OSError:
                os.write(w, b"refused\n")
                os._exit(0)
            os.write(w, b"bound\n")
            s.settimeout(2.0)
            try:
                os.write(w, b"got " + s.recv(512).hex().encode() + b"\n")
            except OSError:
                os.write(w, b"got nothing\n")
        finally:
            os._exit(0)
    os.close(w)
    return pid, r


def _read_line(r: int) -> str:
    out = b""
    while not out.endswith(b"\n"):
        chunk = os.read(r, 4096)
        if not chunk:
            break
        out += chunk
    return out.decode().strip()


def _attack(port: int, deliver) -> tuple[str, str]:
    pid, r = _other_user_binds(port)
    try:
        first = _read_line(r)
        if first == "bound":
            deliver()
        second = _read_line(r) if first == "bound" else ""
    finally:
        os.waitpid(pid, 0)
        os.close(r)
    return first, second


def test_another_user_cannot_take_the_fsw_udpin_port():
    wall = FakeWall()
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall)
    port = link.local_address[1]
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    packet = param_set(packer(KEY, wall), 2.0)  # the station's correctly signed write
    try:
        first, second = _attack(port, lambda: gcs.sendto(packet, (LOOPBACK, port)))
        deadline = time.monotonic() + 1.0
        while link.rx_packets == 0 and time.monotonic() < deadline:
            link.poll()
            time.sleep(0.01)
        assert first == "refused", (
            f"uid {NOBODY} bound the fsw's udpin port {port} too and {second!r} "
            f"(fsw rx_packets={link.rx_packets})")
    finally:
        gcs.close()
        link.close()


def test_another_user_cannot_take_the_monitors_udpin_port():
    from tools.monitor_cmd import open_connection
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind((LOOPBACK, 0))
    port = probe.getsockname()[1]
    probe.close()
    conn = open_connection(f"udpin:{LOOPBACK}:{port}", KEY)
    vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        first, second = _attack(port, lambda: vehicle.sendto(b"\xfd vehicle packet", (LOOPBACK, port)))
        assert first == "refused", f"uid {NOBODY} bound hil monitor's udpin port {port} too and {second!r}"
    finally:
        vehicle.close()
        conn.close()
