"""Fuzzing the E2E frame decoder of every app (``interfaces/can/codec.py``, one DBC per app).

Whatever arrives on the wire (any id, standard or extended, remote/error/FD flags, 0..72 data
bytes, any counter and CRC), :meth:`E2ECodec.decode` must return a checked frame or None and
never raise; every frame lands in exactly one counter; a dropped frame changes no receive
state (a receiver that never saw it decodes the rest identically, lost-frame count included);
an accepted frame's signals lie within the ranges the DBC declares. Frames with a valid CRC are
built here with cantools' independent profile-2 CRC (``compute_profile2_crc``), so the range
check is reached: those with a signal outside its DBC range (rv_roll ``VALVE`` = -2 in its
2-bit field, ``BASE_US`` = 0 in both apps) must be dropped as malformed.
"""

from __future__ import annotations

import can
import pytest
from cantools.autosar.end_to_end import compute_profile2_crc
from hypothesis import example, given, strategies as st

from interfaces.can.codec import E2ECodec
from tests.fuzz.budget import bounded, fuzz_settings
from tests.fuzz.dbc_cache import APPS, DBS, new_codec


def data_id(message) -> int:
    return int(message.dbc.attributes["E2EDataID"].value)


def in_declared_range(message, raw: dict[str, int]) -> bool:
    """Oracle: every signal's physical value (raw * factor + offset) within the DBC [min|max]."""
    for sig in message.signals:
        phys = raw[sig.name] * sig.scale + sig.offset
        if sig.minimum is not None and phys < sig.minimum:
            return False
        if sig.maximum is not None and phys > sig.maximum:
            return False
    return True


def frames(app: str):
    """Anything a bus can deliver, biased to the catalog's ids and its 8-byte length."""
    ids = [m.frame_id for m in DBS[app].messages]
    return st.builds(
        can.Message,
        arbitration_id=st.one_of(st.sampled_from(ids), st.integers(0, 0x7FF), st.integers(0, 0x1FFFFFFF)),
        is_extended_id=st.booleans() | st.just(False),
        is_remote_frame=st.booleans() | st.just(False),
        is_error_frame=st.booleans() | st.just(False),
        is_fd=st.booleans() | st.just(False),
        data=st.one_of(st.binary(min_size=8, max_size=8), st.binary(max_size=8), st.binary(max_size=72)),
    )


def valid_crc_frames(app: str):
    """Frames of the catalog, right length, any payload and counter, CRC made valid by cantools."""
    messages = DBS[app].messages

    @st.composite
    def build(draw):
        m = draw(st.sampled_from(messages))
        data = bytearray(draw(st.binary(min_size=m.length, max_size=m.length)))
        data[0] = compute_profile2_crc(bytes(data), data_id(m))
        return can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False)

    return build()


def replay(codec: E2ECodec, seq: list[can.Message]) -> list:
    with bounded():
        return [codec.decode(msg) for msg in seq]


@pytest.mark.parametrize("app", APPS)
@pytest.mark.parametrize("rx", ["all", "fsw"])
@fuzz_settings(60)
@given(data=st.data())
def test_any_frame_sequence_is_checked_counted_and_dropped_without_state(app, rx, data):
    rx_names = None
    if rx == "fsw":  # the fsw listens to the plant's frames only: the others are "ignored"
        rx_names = tuple(m.name for m in DBS[app].messages if "PLANT" in m.senders)
    seq = data.draw(st.lists(st.one_of(frames(app), valid_crc_frames(app)), max_size=30))
    full = new_codec(app, rx_names)
    got = []
    late = []
    ignored = 0
    with bounded():
        for msg in seq:
            got.append(full.decode(msg))
            late.append(full.last_error == "out_of_order")
            ignored += full.last_error == "ignored"
    c = full.counters()
    # every frame in exactly one bin (unknown ids are in c.malformed, see counters())
    assert c.ok + c.crc_errors + c.malformed + c.duplicates + c.out_of_order + ignored == len(seq)
    accepted = [(m, g) for m, g in zip(seq, got) if g is not None]
    assert c.ok == len(accepted)
    for msg, (name, signals) in accepted:
        message = DBS[app].get_message_by_frame_id(msg.arbitration_id)
        assert name == message.name and len(msg.data) == message.length
        assert in_declared_range(message, signals), signals
        assert signals == message.decode(bytes(msg.data), scaling=False, decode_choices=False)
    # a receiver that saw only the accepted frames and those dropped as late (good frames: the
    # sequence window keeps state of them) decodes them identically; its gaps are the
    # same less the frames this one dropped as bad in between (a corrupt frame is counted once,
    # as an integrity error, not again as lost: interfaces/can/codec.py)
    clean = new_codec(app, rx_names)
    kept = [(m, g) for m, g, x in zip(seq, got, late) if g is not None or x]
    assert replay(clean, [m for m, _ in kept]) == [g for _, g in kept]
    assert c.lost <= clean.counters().lost <= c.lost + c.crc_errors + c.malformed


CASES = [(app, m.name) for app in APPS for m in DBS[app].messages]


@pytest.mark.parametrize("app,name", CASES)
@fuzz_settings(60, share=len(CASES) // len(APPS))
@given(payload=st.binary(min_size=8, max_size=8))
@example(payload=bytes(8))  # found: TICK with BASE_US = 0 (DBC range 1..65535) was accepted
@example(payload=bytes([0, 0, 0x02, 0, 0, 0, 0, 0]))  # found: rv_roll VALVE = -2 (range -1..1) accepted
def test_valid_crc_frame_is_accepted_iff_its_signals_are_in_range(app, name, payload):
    message = DBS[app].get_message_by_name(name)
    data = bytearray(payload[:message.length])
    data[0] = compute_profile2_crc(bytes(data), data_id(message))
    msg = can.Message(arbitration_id=message.frame_id, data=data, is_extended_id=False)
    codec = new_codec(app)
    raw = message.decode(bytes(data), scaling=False, decode_choices=False)
    with bounded():
        got = codec.decode(msg)
    if in_declared_range(message, raw):
        assert got == (name, raw)
    else:
        assert got is None and codec.last_error == "malformed"
        assert codec.counters(name).malformed == 1 and codec.counters().ok == 0
    # the same frame again: still refused (no state was kept), or now a duplicate
    with bounded():
        again = codec.decode(msg)
    assert again is None
    assert codec.last_error == ("duplicate" if got is not None else "malformed")
