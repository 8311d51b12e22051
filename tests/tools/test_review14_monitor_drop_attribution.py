"""Review of issue 14 (``hil monitor --key FILE`` signs its writes): a keyed monitor takes
another ground station's unsigned packets for its own and reports a failure that did not
happen.

The vehicle reports drops as ``dropped N: REASON KIND SYS/COMP`` (telemetry.py), and
``tools/monitor_cmd._dropped_ours`` takes any such text naming 255/190 (the monitor's system
and component, which are also QGroundControl's defaults) as about its own packets, even when
the monitor has the key and so cannot have sent anything unsigned. Set-up as the README
describes for several ground stations: the fsw serves ``--mavlink udpin:...`` with a key, the
monitor connects with ``udpout:`` and ``--key``, and a ground station without signing (e.g. a
QGroundControl without signing, 255/190) sends its HEARTBEAT unsigned. Reproduced on
4e7521d: ``set_param`` returns "cannot read RR_NTAPS: the vehicle handles only signed packets:
give its key with --key FILE" while its own signed packets were all accepted. Fails on 4e7521d.

Second hole, same set-up without the other station: ``hil monitor --url udpout:...`` never
sends anything before it has heard the vehicle (``_Link.gcs_heartbeat`` is only called after a
message is received), and a udpin vehicle sends only to peers it has heard from, so the
monitor cannot reach an fsw run with ``--mavlink udpin:`` at all, keyed or not ("no vehicle
HEARTBEAT within 5 s"; the vehicle's rx_packets stays 0). The first test therefore makes the
monitor known to the vehicle with one signed HEARTBEAT before ``set_param``, as a fixed
monitor would; the second runs ``hil monitor`` as a user does. Both fail on 4e7521d.
"""

from __future__ import annotations

import pytest

import socket
import threading
import time

from interfaces.mavlink import telemetry
from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_param_server import FakeTable
from tests.interfaces.test_mavlink_signing import packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, drain
from tests.tools.test_monitor_cmd import SIGN_KEY, _key_file
from tools import monitor_cmd
from tools.cli import main


class _KeyedServer:
    """A keyed vehicle serving udpin on loopback (link in its own thread, 50 Hz polls, 5 Hz
    HEARTBEAT), and (``other_gcs``) an unsigned ground station 255/190 sending HEARTBEAT every
    20 ms."""

    def __init__(self, other_gcs: bool) -> None:
        self.table = FakeTable()
        self.link = TelemetryLink(f"udpin:{LOOPBACK}:0", system_id=1, component_id=1,
                                  modes=("INIT", "NOMINAL"), params=self.table, signing_key=SIGN_KEY)
        self.port = self.link.local_address[1]
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._vehicle, daemon=True)]
        if other_gcs:
            self._threads.append(threading.Thread(target=self._other_gcs, daemon=True))

    def _vehicle(self) -> None:
        tick = 0
        while not self._stop.is_set():
            if tick % 10 == 0:
                self.link.heartbeat("NOMINAL", True, False)
            self.link.poll()
            time.sleep(0.02)
            tick += 1

    def _other_gcs(self) -> None:
        mav = packer(None, time.time)  # unsigned, system 255, component 190
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            while not self._stop.wait(0.02):
                s.sendto(bytes(mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)), (LOOPBACK, self.port))

    def __enter__(self) -> _KeyedServer:
        for t in self._threads:
            t.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(2)
        self.link.close()


def test_keyed_monitor_is_not_blamed_for_another_stations_unsigned_packets(monkeypatch):
    # The vehicle reports drops at most once per second, so a read or set answered within
    # ~0.1 s sees a report only by chance; with no rate limit every drop of the other station
    # is reported at once and the set always overlaps reports (the texts are the same).
    monkeypatch.setattr(telemetry, "DROP_REPORT_PERIOD_S", 0.0)
    with _KeyedServer(other_gcs=True) as vehicle:
        conn = monitor_cmd.open_connection(f"udpout:{LOOPBACK}:{vehicle.port}", SIGN_KEY)
        try:
            conn.mav.heartbeat_send(6, 8, 0, 0, 4)  # signed: the vehicle learns us as a peer
            time.sleep(0.5)  # the other station's HEARTBEATs are being dropped and reported
            result = monitor_cmd.set_param(conn, "RR_NTAPS", 8, timeout=5.0)
        finally:
            conn.close()
    assert vehicle.link.refused_by_reason["unsigned"] >= 1  # the other station was dropped
    assert vehicle.link.rx_refused == vehicle.link.refused_by_reason["unsigned"]  # none of ours (signed)
    assert result.accepted, result
    assert vehicle.table.values["RR_NTAPS"] == 8


def test_hil_monitor_over_udpout_reaches_a_keyed_udpin_vehicle(tmp_path, capsys):
    key = _key_file(tmp_path)
    with _KeyedServer(other_gcs=False) as vehicle:
        rc = main(["monitor", "--url", f"udpout:{LOOPBACK}:{vehicle.port}", "--key", str(key),
                   "--set-param", "RR_NTAPS=8", "--timeout", "5"])
    out, err = capsys.readouterr()
    assert rc == 0 and out.strip() == "RR_NTAPS=8", err
    assert vehicle.table.values["RR_NTAPS"] == 8


def test_the_vehicle_reports_drops_per_sender_address():
    # Two unsigned ground stations with the same ids (255/190, QGroundControl's and MAVProxy's
    # defaults) each get their own report, naming their address, and are counted apart; a
    # signed station (the peer that hears the reports) is named in none. Failed before: one
    # report per second naming the last drop's 255/190 only, and no count per sender.
    link = TelemetryLink(f"udpin:{LOOPBACK}:0", system_id=1, component_id=1, params=FakeTable(),
                         signing_key=SIGN_KEY)
    vehicle = (LOOPBACK, link.local_address[1])
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(3)]
    try:
        for s in socks:
            s.bind((LOOPBACK, 0))
        listener, a, b = socks
        signed, unsigned = packer(SIGN_KEY, time.time), packer(None, time.time)
        listener.sendto(bytes(signed.heartbeat_encode(6, 8, 0, 0, 4).pack(signed)), vehicle)
        for s in (a, b, a):
            s.sendto(bytes(unsigned.param_set_encode(1, 1, b"RR_KP", 9.0, 9).pack(unsigned)), vehicle)
        time.sleep(0.05)
        link.poll()
        texts = [t for t in map(monitor_cmd.StatusTextAssembler().feed,  # 2 chunks each
                                [m for m in drain(listener, packer(None, time.time))
                                 if m.get_type() == "STATUSTEXT"]) if t is not None]
        name = {s: f"{LOOPBACK}:{s.getsockname()[1]}" for s in socks}
        assert sorted(texts) == sorted([f"dropped 2: unsigned PARAM_SET 255/190 from {name[a]}",
                                        f"dropped 1: unsigned PARAM_SET 255/190 from {name[b]}"])
        assert link.counters()["refused_by_source"] == {name[a]: 2, name[b]: 1}
        assert link.rx_refused == 3
    finally:
        for s in socks:
            s.close()
        link.close()
