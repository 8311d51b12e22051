"""Review 14b of issue 14: the secret key of a SETUP_SIGNING that reaches the fsw is written in
plain text to its ``telemetry.tlog``, which every local user can read.

The README explains why SETUP_SIGNING is not acted on: "SETUP_SIGNING carries the new key in
plain text (signing authenticates, it does not encrypt), so anyone who can read the UDP traffic
would learn it". But the link writes every received packet to the tlog *before* it checks it
(``TelemetryLink.poll``: ``self.tlog.write(msg.get_msgbuf())`` then ``_authentic``), so the
refused SETUP_SIGNING, its ``secret_key[32]`` included, lands in the run's tlog; the tlog is
created with the process umask (mode 0644 under the usual 022): a local user who cannot sniff
loopback reads the key from the file. And ``hil keygen`` itself tells the user to type the
passphrase into "MAVProxy 'signing setup'" (tools/keygen_cmd.py), which is the command that
sends SETUP_SIGNING (the README's MAVProxy steps say ``signing key``;
tests/tools/test_review14b_keygen_advice.py). With the fsw's own key the leak is total; with
another key (MAVProxy's ``signing setup OTHER`` sends the key it is about to use) it is that
ground station's key.

End to end (e150bc4): ``hil run rv_roll_const_q --duration 3 --mavlink udpin:127.0.0.1:14777
--mavlink-key K --out run1`` and 12 unsigned SETUP_SIGNING(K) from pymavlink: all 12 refused
and counted (``refused.unsigned`` 12), and ``run1/telemetry.tlog`` (0644, in a 0755 directory)
holds the key 12 times.

Property: after a SETUP_SIGNING carrying the fsw's key, signed or not, the key's bytes are in
no file readable by group or others. Fails on e150bc4 (both cases: the key is in a 0644 tlog).
"""

from __future__ import annotations

import os
import socket
import stat
import time

import pytest

from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_signing import KEY, FakeWall, packer
from tests.interfaces.test_mavlink_telemetry import LOOPBACK


@pytest.mark.parametrize("signed", [False, True])
def test_setup_signing_key_is_not_left_readable_in_the_tlog(tmp_path, signed):
    wall = FakeWall()
    tlog = tmp_path / "telemetry.tlog"
    old = os.umask(0o022)  # the usual umask (a run inherits the user's)
    try:
        link = TelemetryLink(f"udpin:{LOOPBACK}:0", signing_key=KEY, signing_clock_s=wall,
                             tlog_path=str(tlog))
    finally:
        os.umask(old)
    gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        # MAVProxy's "signing setup PASSPHRASE": SETUP_SIGNING(target 1/1, secret_key, timestamp)
        mav = packer(KEY if signed else None, wall)
        gcs.sendto(bytes(mav.setup_signing_encode(1, 1, list(KEY), 0).pack(mav)),
                   (LOOPBACK, link.local_address[1]))
        deadline = time.monotonic() + 2
        while link.rx_packets == 0 and time.monotonic() < deadline:
            link.poll()
            time.sleep(0.002)
        assert link.rx_packets == 1
        link.flush()
        mode = stat.S_IMODE(os.stat(tlog).st_mode)
        leaked = KEY.rstrip(b"\0") in tlog.read_bytes()  # MAVLink 2 drops trailing zero bytes
        assert not (leaked and mode & 0o044), (
            f"the secret key is in {tlog.name}, mode {mode:04o}")
    finally:
        gcs.close()
        link.close()
