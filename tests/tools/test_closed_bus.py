"""A closed bus (issue 14): the localbus is private to its user, a remote bus stays on loopback.

localbus: whoever can write to a bus's socket files can put frames on it, and the E2E CRC and
alive counter do not tell a forged frame from a real one (README "What E2E protects against").
So directories are made 0700 and sockets 0600, and a directory another user owns or may write
to is refused. python-can-remote: a URL naming another host is refused unless
``--allow-remote-host``; no test here opens a connection to any host but loopback (the other
hosts named are in the RFC 5737 documentation ranges 192.0.2.0/24 and 198.51.100.0/24, or
names that are never looked up).
"""

from __future__ import annotations

import os
import stat

import pytest

from interfaces.can.bus import BusSpecError, open_bus, parse_spec
from tools.cli import main

NOBODY = 65534


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.fixture
def base(tmp_path, monkeypatch):
    """A fresh localbus base directory (``HIL_LOCALBUS_DIR``), not yet created."""
    path = tmp_path / "buses"
    monkeypatch.setenv("HIL_LOCALBUS_DIR", str(path))
    return path


def test_new_bus_directories_are_0700_and_sockets_0600(base):
    old = os.umask(0o022)  # the usual umask: without the fix, 0755 directories and sockets
    try:
        bus = open_bus(parse_spec("localbus:private"))
    finally:
        os.umask(old)
    try:
        assert _mode(base) == 0o700 and _mode(base / "private") == 0o700
        [sock] = list((base / "private").iterdir())
        assert stat.S_ISSOCK(os.stat(sock).st_mode) and _mode(sock) == 0o600
    finally:
        bus.shutdown()


@pytest.mark.parametrize("mode", [0o777, 0o770, 0o702])
def test_bus_directory_writable_by_others_is_refused(base, mode):
    (base / "shared").mkdir(parents=True, mode=0o700)
    (base / "shared").chmod(mode)
    with pytest.raises(BusSpecError) as err:
        open_bus(parse_spec("localbus:shared"))
    message = str(err.value)
    assert f"mode {mode:04o} lets other users add sockets" in message and "\n" not in message
    assert not list((base / "shared").iterdir())  # nothing was bound there


def _owned_by_another_user(path, monkeypatch) -> None:
    if os.getuid() == 0:
        os.chown(path, NOBODY, NOBODY)
    else:  # cannot give a directory away: be another user instead
        uid = os.getuid() + 1
        monkeypatch.setattr(os, "getuid", lambda: uid)


def test_bus_directory_owned_by_another_user_is_refused(base, monkeypatch):
    (base / "theirs").mkdir(parents=True, mode=0o700)
    _owned_by_another_user(base / "theirs", monkeypatch)
    with pytest.raises(BusSpecError, match=r"owned by uid \d+, not by you .*could forge frames"):
        open_bus(parse_spec("localbus:theirs"))


def test_squatted_base_directory_is_refused(base, monkeypatch):
    # another user creates the per-user base (e.g. /tmp/hil-localbus-UID) before we do
    base.mkdir(mode=0o755)
    _owned_by_another_user(base, monkeypatch)
    with pytest.raises(BusSpecError, match=f"localbus directory {base}: owned by uid"):
        open_bus(parse_spec("localbus:mine"))


def test_readable_directory_of_our_own_is_accepted(base):
    (base / "ours").mkdir(parents=True, mode=0o700)
    (base / "ours").chmod(0o755)  # others may list it, not add to it
    bus = open_bus(parse_spec("localbus:ours"))
    bus.shutdown()


def test_hil_run_refuses_an_open_bus_directory_before_starting(tmp_path, capsys):
    shared = tmp_path / "open"
    shared.mkdir()
    shared.chmod(0o777)
    assert main(["run", "rv_roll_const_q", "--duration", "0.1", "--out", str(tmp_path / "o"),
                 "--mavlink", "none", "--can", f"localbus:{shared}"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "lets other users add sockets" in lines[0], lines
    assert not (tmp_path / "o").exists()  # refused before anything was made or started


# -- python-can-remote ----------------------------------------------------------------------------

@pytest.mark.parametrize("url", ["ws://127.0.0.1:54701/", "ws://127.8.9.10:1/", "ws://[::1]:54701/",
                                 "ws://localhost:54701/", "wss://127.0.0.1:443/"])
def test_loopback_remote_urls_accepted(url):
    assert parse_spec(f"remote:{url}").channel == url


@pytest.mark.parametrize("url", ["ws://192.0.2.1:54701/", "ws://198.51.100.2:1/", "ws://[2001:db8::1]:1/",
                                 "ws://example.com:54701/", "ws://0.0.0.0:1/"])
def test_remote_url_to_another_host_needs_the_flag(url, monkeypatch):
    monkeypatch.delenv("HIL_ALLOW_REMOTE_HOST", raising=False)
    with pytest.raises(BusSpecError, match="is not this machine .*--allow-remote-host"):
        parse_spec(f"remote:{url}")
    assert parse_spec(f"remote:{url}", allow_remote_host=True).channel == url  # parsed, not opened
    monkeypatch.setenv("HIL_ALLOW_REMOTE_HOST", "1")  # what hil run sets for its processes
    assert parse_spec(f"remote:{url}").channel == url


def test_can_environment_remote_host_is_checked_too(monkeypatch):
    monkeypatch.delenv("HIL_ALLOW_REMOTE_HOST", raising=False)
    monkeypatch.setenv("CAN_INTERFACE", "remote")
    monkeypatch.setenv("CAN_CHANNEL", "ws://192.0.2.1:54701/")
    with pytest.raises(BusSpecError, match="is not this machine"):
        parse_spec(None)


def test_hil_run_refuses_a_remote_host_in_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("HIL_ALLOW_REMOTE_HOST", raising=False)
    assert main(["run", "rv_roll_const_q", "--out", str(tmp_path / "o"), "--mavlink", "none",
                 "--can", "remote:ws://192.0.2.1:54701/"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "--allow-remote-host" in lines[0]
    assert not (tmp_path / "o").exists()

