"""Review 15d: a localbus with ``receive_own_messages`` (python-can's option, honoured from
``CAN_CONFIG``: ``tests/interfaces/test_bus.py``) still sends its own copy of each frame by path
(``self._sock.sendto(datagram, str(self._path))`` in ``LocalBus.send``), so the README's "it
sends each frame ... never by path, so between two checks a re-pointed path gets no frame
either" (Transports, "A closed bus") does not hold for it: a link further up the bus path
re-pointed between two checks delivers every frame sent in that interval to a socket with the
bus's own name in the other directory (review 14c's attack, as
``test_localbus_moved_directory.py`` stages it), and the bus itself misses its own frames.

Failed on h-review15d's base (6eb5fc4): the spy in the other directory gets the frame. (A socket
connected to its own path at open, as for the peers, would close it.)
"""

from __future__ import annotations

import os
import socket
import time

import can

from interfaces.can.localbus import LocalBus
from tests.interfaces.can.test_localbus_moved_directory import _linked_bus


def test_own_copy_is_not_sent_by_path_between_checks(tmp_path):
    _, link, second = _linked_bus(tmp_path)
    bus = LocalBus(f"{link}/run-1", receive_own_messages=True)
    spy = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    spy.bind(str(second / "run-1" / bus._path.name))   # the bus's own name, in the other directory
    spy.settimeout(0.2)
    msg = can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False)
    try:
        bus.send(msg)   # checked: the directory it opened
        assert bus.recv(0.5) is not None   # its own copy
        os.unlink(link)
        os.symlink(second, link)
        bus._next_check_ns = time.monotonic_ns() + 10**9   # as if it had just checked (as the 14c test does)
        bus.send(msg)   # before the next check
        try:
            spy.recv(64)
            leaked = True
        except TimeoutError:
            leaked = False
        assert not leaked, "a frame sent between two checks reached a socket in the re-pointed directory"
    finally:
        spy.close()
        bus.shutdown()
