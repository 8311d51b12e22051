"""A running localbus notices its directory path being re-pointed (review 14c hole 3):
``LocalBus._refresh_peers`` compares the path's ``lstat`` with the directory checked at open,
so a link further up the path re-pointed to another directory (one whose own checks would pass)
stops the send with :class:`can.CanOperationError` instead of sending frames there. Failed
before the fix (the frame went to the socket in the other directory). A link as the directory
itself is refused at open, saying so."""

from __future__ import annotations

import os
import socket

import can
import pytest

from interfaces.can.bus import BusSpecError, open_bus, parse_spec


def _linked_bus(tmp_path):
    """Two private directories with a bus directory each, and a link to the first further up
    the path of the bus (not checked at open): (the bus spec through the link, the link, the
    second directory)."""
    first, second = tmp_path / "first", tmp_path / "second"
    for d in (first, second):
        (d / "run-1").mkdir(parents=True, mode=0o700)
        os.chmod(d, 0o700)
    link = tmp_path / "link"
    os.symlink(first, link)
    return parse_spec(f"localbus:{link}/run-1"), link, second


def test_bus_refuses_to_send_after_its_path_was_re_pointed(tmp_path):
    spec, link, second = _linked_bus(tmp_path)
    fsw, plant = open_bus(spec), open_bus(spec)
    spy = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    spy.bind(str(second / "run-1" / "spy.sock"))
    spy.settimeout(0.2)
    try:
        os.unlink(link)
        os.symlink(second, link)
        with pytest.raises(can.CanOperationError, match="no longer the directory"):
            fsw.send(can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False))
        with pytest.raises(TimeoutError):
            spy.recv(64)
    finally:
        spy.close()
        fsw.shutdown()
        plant.shutdown()


def test_a_symlinked_bus_directory_is_refused_naming_the_link(tmp_path):
    real = tmp_path / "real"
    real.mkdir(mode=0o700)
    link = tmp_path / "link"
    os.symlink(real, link)
    with pytest.raises(BusSpecError, match="is a symbolic link"):
        open_bus(parse_spec(f"localbus:{link}"))


def test_a_sending_bus_re_pointed_sends_nothing_there_and_stops_at_its_next_check(tmp_path):
    # The directory is checked at most every localbus._CHECK_NS (1 ms) of sending; frames go out
    # through sockets connected to each peer when it was listed (no send resolves a path). So a
    # bus that has just sent (its check is fresh) and is then re-pointed sends no frame into the
    # other directory in the time before the next check, and raises from that check on.
    import time

    from interfaces.can import localbus

    spec, link, second = _linked_bus(tmp_path)
    fsw, plant = open_bus(spec), open_bus(spec)
    # a socket in the other directory with the plant's own name: a path lookup would find it
    spy = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    spy.bind(str(second / "run-1" / plant._path.name))
    spy.settimeout(0.2)
    msg = can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False)
    try:
        fsw.send(msg)  # checked and listed: the plant
        assert plant.recv(1.0) is not None
        os.unlink(link)
        os.symlink(second, link)
        fsw._next_check_ns = time.monotonic_ns() + 10**9  # as if it had just checked: no check now
        fsw.send(msg)  # before the next check: sent, to the plant's connected socket only
        assert plant.recv(1.0) is not None
        time.sleep(localbus._CHECK_NS * 1e-9)
        fsw._next_check_ns = time.monotonic_ns()  # the interval is over
        with pytest.raises(can.CanOperationError, match="no longer the directory"):
            fsw.send(msg)
        with pytest.raises(TimeoutError):
            spy.recv(64)
    finally:
        spy.close()
        fsw.shutdown()
        plant.shutdown()
