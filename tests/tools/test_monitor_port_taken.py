"""A udpin port already bound (by anyone) is a one-line error for ``hil monitor`` and an
EADDRINUSE for the fsw's link (which ``fsw.main`` prints in one line, exit 2): both bind without
SO_REUSEADDR now (review 14c hole 1). Before, both binds succeeded beside a socket that had
SO_REUSEADDR set too, and the datagrams went to whichever bound last."""

from __future__ import annotations

import errno
import socket

import pytest

from interfaces.mavlink.telemetry import TelemetryLink
from tools.errors import UsageError
from tools.monitor_cmd import open_connection

LOOPBACK = "127.0.0.1"


@pytest.fixture
def taken_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as pymavlink's (and the old fsw's)
    s.bind((LOOPBACK, 0))
    yield s.getsockname()[1]
    s.close()


def test_monitor_on_a_taken_udpin_port_is_a_one_line_error(taken_port):
    with pytest.raises(UsageError) as err:
        open_connection(f"udpin:{LOOPBACK}:{taken_port}")
    assert "Address already in use" in str(err.value) and "\n" not in str(err.value)


def test_fsw_link_on_a_taken_udpin_port_is_refused(taken_port):
    with pytest.raises(OSError) as err:
        TelemetryLink(f"udpin:{LOOPBACK}:{taken_port}")
    assert err.value.errno == errno.EADDRINUSE
