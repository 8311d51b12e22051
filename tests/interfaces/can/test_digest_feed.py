"""RunDigest.feed: one tick's bytes at once give the digest of feeding them one by one.

tools.inprocess feeds each side's digest one tick at a time (interfaces/can/digest.py,
RunDigest.feed); the nodes feed theirs frame by frame. The run digests of the two paths
must agree bit for bit (README "The bench protocol": an in-process run and a two-process
run of the same scenario have the same digests), so for any sequence of frames (payloads of
0..8 bytes), tick marks and plant states, the bulk path must give the same SHA-256 and the
same counts as RunDigest.frame / tick / state.
"""

from __future__ import annotations

from array import array

from hypothesis import given
from hypothesis import strategies as st

from interfaces.can.digest import RunDigest, frame_header, tick_bytes

_EVENT = st.one_of(
    st.tuples(st.just("frame"), st.integers(0, 0x7FF), st.binary(min_size=0, max_size=8)),
    st.tuples(st.just("tick"), st.integers(0, 2**40)),
    st.tuples(st.just("state"), st.lists(st.floats(allow_nan=True, width=64), min_size=1, max_size=20)))


@given(st.lists(st.lists(_EVENT, max_size=12), max_size=6))
def test_feed_of_a_ticks_bytes_equals_frame_by_frame(ticks):
    one_by_one, bulk = RunDigest(), RunDigest()
    for events in ticks:  # one feed per tick, as tools.inprocess does
        buf, counts = bytearray(), {"frame": 0, "tick": 0, "state": 0}
        for kind, *args in events:
            counts[kind] += 1
            if kind == "frame":
                one_by_one.frame(*args)
                buf += frame_header(args[0], len(args[1])) + args[1]
            elif kind == "tick":
                one_by_one.tick(args[0])
                buf += tick_bytes(args[0])
            else:
                one_by_one.state(args[0])
                buf += array("d", args[0])
        bulk.feed(buf, counts["frame"], counts["tick"], counts["state"])
    assert bulk.summary() == one_by_one.summary()


def test_feed_differs_when_one_payload_bit_differs():
    """The bulk path hashes the payload itself: one flipped bit gives another digest."""
    a, b = RunDigest(), RunDigest()
    a.feed(frame_header(0x110, 8) + bytes(8), 1)
    b.feed(frame_header(0x110, 8) + bytes(7) + b"\x01", 1)
    assert a.hexdigest != b.hexdigest
