"""Review 15d: the README's "a node that joins a running bus hears the frames sent from 1 ms after
it joined" (Transports, "A closed bus") holds only where directory timestamps are finer than
localbus's ``_SETTLE_NS`` (0.2 s).

``LocalBus._refresh_peers`` re-reads the peer list when the directory's mtime changed, or for
0.2 s after the mtime (measured from the mtime, not from when the change was seen). On a file
system that stores whole seconds (ext3 / ext4 with 128-byte inodes, HFS+, FAT's 2 s, some NFS
servers), a change at 10.9 s reads back as 10.0 s: a node that joins in the same second as the
last listed change leaves the mtime unchanged, and by then its stored mtime is already more than
0.2 s old, so the sender never lists it: it hears nothing until some other node joins or leaves
in a later second. (Tmpfs and ext4 here keep the kernel's coarse clock, a few ms: this test makes
the whole-second timestamp with ``os.utime``, as ``tests/interfaces/test_bus.py::
test_peer_joining_right_after_a_send_receives_frames`` makes the same-tick one.)

Failed on h-review15d's base (6eb5fc4): the joined node hears none of 20 frames sent over 40 ms (and
all 20 with the second utime left out: checked, so the test fails for the timestamp only).
Not new in h-speed8 (the settle rule is older); the README's 1 ms claim is today's.
"""

from __future__ import annotations

import math
import os
import struct
import time

import can

from interfaces.can.localbus import LocalBus


def _msg(i: int) -> can.Message:
    return can.Message(arbitration_id=0x100 + i, data=struct.pack("<I", i), is_extended_id=False)


def test_a_node_joining_in_the_second_of_the_last_change_is_heard(tmp_path):
    busdir = str(tmp_path / "bus")
    a, b = LocalBus(busdir), LocalBus(busdir)
    c = None
    try:
        # b's join, stored in whole seconds: 0.5 s earlier than the change (a second's truncation)
        whole = (math.floor(time.time()) - 1) * 10**9
        os.utime(busdir, ns=(whole, whole))
        a.send(_msg(1))      # a lists [b], with the directory's (whole-second) mtime
        assert b.recv(0.5) is not None
        c = LocalBus(busdir)  # c joins in that same second (on such a file system)
        os.utime(busdir, ns=(whole, whole))
        heard = 0
        for i in range(20):
            time.sleep(2e-3)     # every send past the 1 ms check interval
            a.send(_msg(10 + i))
            heard += c.recv(0.01) is not None
            while b.recv(0) is not None:   # b is read as it goes (a queue holds few datagrams)
                pass
        assert heard >= 19, f"the node that joined heard {heard} of 20 frames sent 2-40 ms after it joined"
    finally:
        for x in (a, b, c):
            if x is not None:
                x.shutdown()
