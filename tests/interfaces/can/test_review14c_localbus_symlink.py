"""Review 14c of issue 14 (a closed bus): a localbus directory reached through another user's
symbolic link is accepted, and that user can then move a running bus into a directory of theirs.

Issue 14: "a bus whose directory is owned by another user or writable by others is refused".
README (Transports): "a directory (or the base ``$TMPDIR/hil-localbus-UID`` above a channel
name) owned by another user or writable by group or others is refused", "so only your
processes can put frames on it".

``localbus.check_private`` uses ``os.stat``, which follows symbolic links, and checks the path
once at open; the bus then re-lists its peers through the same path on every directory change
(``LocalBus._refresh_peers``). A user who squats the base (``/tmp/hil-localbus-UID``, sticky
/tmp: only they can change it afterwards) with a symlink to a directory of yours (your home,
0755) passes every check; later they re-point the link to a directory they own, and every
running node sends its frames to the sockets there (here a squatter's socket gets the fsw's
frame and the real peer gets nothing: the run stalls and the traffic leaks). With
``fs.protected_symlinks = 1`` the kernel would refuse to follow such a link in /tmp; this
machine has 0, and ``$HIL_LOCALBUS_DIR`` or an absolute channel outside a sticky directory is
never protected.

Reproduced on main 8a9c7be (root here: the squatter is played by chown to nobody): both tests
fail (the bus opens; the squatter's socket receives the frame).
"""

from __future__ import annotations

import os
import socket

import can
import pytest

from interfaces.can.bus import BusSpecError, open_bus, parse_spec

NOBODY = 65534

pytestmark = pytest.mark.skipif(os.getuid() != 0, reason="needs root to give a link to another uid")


def _their_symlink(link, target) -> None:
    os.symlink(target, link)
    os.lchown(link, NOBODY, NOBODY)  # made by another user, who alone may re-point it later


@pytest.mark.parametrize("where", ["base", "absolute channel"])
def test_bus_reached_through_another_users_symlink_is_refused(tmp_path, monkeypatch, where):
    mine = tmp_path / "home"
    mine.mkdir(mode=0o755)  # a directory of ours, others may read it (accepted on its own)
    link = tmp_path / "hil-localbus-0"
    _their_symlink(link, mine)
    monkeypatch.setenv("HIL_LOCALBUS_DIR", str(link))
    spec = parse_spec("localbus:run-1" if where == "base" else f"localbus:{link}")
    try:
        bus = open_bus(spec)
    except BusSpecError:
        return  # refused: what the issue asks
    bus.shutdown()
    pytest.fail(f"a bus under {link}, a symlink owned by uid {NOBODY}, was opened")


def test_squatter_cannot_move_a_running_bus_to_their_directory(tmp_path, monkeypatch):
    mine = tmp_path / "home"
    mine.mkdir(mode=0o755)
    link = tmp_path / "hil-localbus-0"
    _their_symlink(link, mine)
    monkeypatch.setenv("HIL_LOCALBUS_DIR", str(link))
    spec = parse_spec("localbus:run-1")
    try:
        fsw = open_bus(spec)
    except BusSpecError:
        return  # refused at open (test above): nothing to move
    plant = open_bus(spec)
    theirs = tmp_path / "theirs"
    (theirs / "run-1").mkdir(parents=True)
    os.chown(theirs, NOBODY, NOBODY)
    os.chown(theirs / "run-1", NOBODY, NOBODY)
    spy = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    spy.bind(str(theirs / "run-1" / "spy.sock"))
    spy.settimeout(0.3)
    try:
        plant.recv(0.05)
        os.unlink(link)  # the squatter re-points their link (they own it)
        _their_symlink(link, theirs)
        fsw.send(can.Message(arbitration_id=0x123, data=b"\x01\x02", is_extended_id=False))
        got = plant.recv(0.5)
        try:
            leaked = spy.recv(128)
        except TimeoutError:
            leaked = b""
        assert not leaked, "the fsw's frame went to the squatter's socket"
        assert got is not None and got.arbitration_id == 0x123, "the plant did not get the frame"
    finally:
        spy.close()
        fsw.shutdown()
        plant.shutdown()
