"""Review 15d: the localbus's check a millisecond (h-speed8) against review 14c's attack, in the
one window the check leaves: between the ``lstat`` of the directory and the ``connect`` of each
newly listed peer, which still resolve the peer's path (``os.listdir(self._dir)``,
``sock.connect(path)`` in ``LocalBus._refresh_peers``).

With sends by path (before h-speed8) a path re-pointed in that window and put back misdirected
the frames sent while it was re-pointed; now the peer's socket is connected once, in that window,
and kept: a re-pointed-and-restored path leaves the bus connected to the socket in the other
directory for the rest of the run, with every later check passing (same device and inode), so
every frame goes there and none to the real peer. The module docstring says "no frame ever
reaches a socket of another directory, also in the time before the next check notices a move".

The race is made deterministic here: ``os.listdir`` is wrapped so that the link further up the
bus path (as in ``test_localbus_moved_directory.py``) is re-pointed just as the listing is read
(what a process looping ``rename`` would hit sooner or later), and put back after that send.
Failed on h-review15d's base (6eb5fc4): the spy gets the frames sent after the link was put back,
the plant none; passes with the localbus of 0745fcc^ (sends by path, checked: the window's one
frame only, not counted). (A fix that keeps connected sockets could resolve peers relative to the opened
directory, e.g. ``/proc/self/fd/DIRFD/NAME``, rather than by the path.)
"""

from __future__ import annotations

import os
import socket
import time

import can

from interfaces.can import localbus
from interfaces.can.bus import open_bus
from tests.interfaces.can.test_localbus_moved_directory import _linked_bus


def test_a_path_re_pointed_while_peers_are_listed_does_not_capture_the_bus(tmp_path, monkeypatch):
    spec, link, second = _linked_bus(tmp_path)   # the link leads to tmp_path / "first"
    first = tmp_path / "first"
    fsw, plant = open_bus(spec), open_bus(spec)
    spy = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    spy.bind(str(second / "run-1" / plant._path.name))  # the plant's own name, in the other directory
    spy.settimeout(0.1)

    real_listdir = os.listdir
    swapped = []

    def listdir_while_re_pointed(path):
        if not swapped:
            swapped.append(True)
            os.unlink(link)
            os.symlink(second, link)   # re-pointed after the lstat, before the connect
        return real_listdir(path)

    msg = can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False)
    try:
        monkeypatch.setattr(os, "listdir", listdir_while_re_pointed)
        try:
            fsw.send(msg)   # first send: checked (the right directory), then listed
        except can.CanOperationError:
            pass            # a bus that notices and stops is a pass too
        monkeypatch.setattr(os, "listdir", real_listdir)
        os.unlink(link)
        os.symlink(first, link)   # put back: every check from now on sees the opened directory
        try:
            spy.recv(64)   # the frame sent while the path was re-pointed (by path too): not counted
        except TimeoutError:
            pass
        got_spy = got_plant = refused = 0
        for _ in range(5):
            time.sleep(localbus._CHECK_NS * 2e-9)   # past the next check
            try:
                fsw.send(msg)
            except can.CanOperationError:
                refused += 1   # a bus that refuses to send on is safe too
                continue
            got_plant += plant.recv(0.1) is not None
            try:
                spy.recv(64)
                got_spy += 1
            except TimeoutError:
                pass
        assert got_spy == 0, f"{got_spy} of 5 frames sent after the path was put back went to the other directory"
        assert got_plant == 5 or refused == 5, (
            f"the plant got {got_plant} of 5 frames sent after the path was put back ({refused} refused)")
    finally:
        spy.close()
        fsw.shutdown()
        plant.shutdown()
