"""The E2E receive check's sequence window (interfaces/can/codec.py, MAX_DELTA).

AUTOSAR E2E profile 2 (AUTOSAR_SWS_E2ELibrary, E2E_P02Check): with DeltaCounter = (received -
last valid) mod 16, 0 is a repetition, 1 is in sequence, 2..MaxDeltaCounter is in sequence with
DeltaCounter - 1 frames lost, beyond it the frame is out of sequence. Here a frame out of
sequence whose counter was skipped is a late frame: dropped, counted ``out_of_order``, not lost.
Oracles: the arrival order itself (which frames were overtaken, by how many, which were never
sent); the cantools path (E2ECodec) and the generated one (PrecompiledCodec) must agree on every
result, ``last_error`` and counter for every arrival order (hypothesis).
"""

from __future__ import annotations

import can
import pytest
from hypothesis import given, settings, strategies as st

from interfaces.can.codec import MAX_DELTA, E2ECodec, dbc_path
from interfaces.can.precompiled import PrecompiledCodec
from tests.interfaces.can.test_precompiled import PAIRS, fresh

APP, NAME = "rv_roll", "RATE_SENSOR"
TX = E2ECodec(dbc_path(APP))


def frames(n: int):
    """``n`` consecutive RATE_SENSOR frames (alive counters 1, 2, ... mod 16), each its own copy."""
    TX._by_name[NAME].tx_alive = 0
    out = []
    for k in range(n):
        m = TX.encode(NAME, {"ROLL_RATE": k, "STATUS": 1, "SAMPLE_TICK": k})
        out.append(m)
    return out


def overtaken(msgs, i: int, by: int):
    """Arrival order with frame ``i`` delivered after the ``by`` frames that follow it."""
    order = list(msgs)
    late = order.pop(i)
    order.insert(i + by, late)
    return order


def corrupt(m):
    """A copy of ``m`` with a payload bit flipped: fails the CRC (Hamming distance 4)."""
    data = bytearray(m.data)
    data[3] ^= 0x10
    return can.Message(arbitration_id=m.arbitration_id, data=data, is_extended_id=False)


@pytest.mark.parametrize("codec_type", [E2ECodec, PrecompiledCodec])
@pytest.mark.parametrize("by", range(1, 16 - MAX_DELTA))
def test_a_frame_overtaken_by_up_to_7_later_ones_is_out_of_order_not_lost(codec_type, by):
    # MAX_DELTA = 8: a frame overtaken by 1..7 arrives 9..15 counter steps ahead of the last
    # taken, i.e. 7..1 behind it: out of sequence, and its counter was skipped when its
    # successor arrived (a step of 2)
    rx = PAIRS[APP][codec_type is PrecompiledCodec]
    fresh(rx)
    msgs = frames(30)
    errors = []
    for m in overtaken(msgs, 10, by):
        got = rx.decode(m)
        errors.append(rx.last_error)
        if got is not None:
            assert got[1]["SAMPLE_TICK"] != 10
    c = rx.counters(NAME)
    assert (c.ok, c.lost, c.out_of_order, c.duplicates) == (29, 0, 1, 0)
    assert errors.count("out_of_order") == 1 and errors[10 + by] == "out_of_order"


def test_a_loss_burst_up_to_max_delta_minus_1_is_counted_and_a_longer_one_is_taken():
    # bursts of 1..7 lost frames: the next frame's step is 2..8 (in sequence, step - 1 lost);
    # 8..14 lost: steps 9..15, counters never skipped: the next frame is taken (not late),
    # counted lost step - 1 as before
    for lost in range(1, 15):
        rx = fresh(PAIRS[APP][0])[0]
        msgs = frames(40)
        for m in msgs[:5] + msgs[5 + lost:]:
            assert rx.decode(m) is not None
        c = rx.counters(NAME)
        assert (c.ok, c.lost, c.out_of_order) == (40 - lost, lost, 0), lost


def test_a_frame_overtaken_beyond_the_window_costs_one_frame_not_a_cascade():
    # overtaken by 8: 8 steps behind = 8 ahead, taken as new with 7 lost (profile 2's 4-bit
    # counter cannot tell); the next frame is then 9 ahead of it with a skipped counter:
    # dropped as late, and the one after it follows that one: the stream moved on, taken
    rx = fresh(PAIRS[APP][0])[0]
    msgs = frames(40)
    results = [rx.decode(m) for m in overtaken(msgs, 10, 8)]
    assert sum(r is None for r in results) == 1 and results[19] is None
    c = rx.counters(NAME)
    assert c.out_of_order == 1 and c.ok == 39   # every frame in one bin


def test_resync_forgets_the_skipped_counters():
    rx = fresh(PAIRS[APP][0])[0]
    msgs = frames(20)
    for m in msgs[:3] + msgs[4:6]:
        rx.decode(m)
    rx.resync_rx()
    assert rx.decode(msgs[3]) is not None       # a new stream: its first frame is taken
    assert rx.counters(NAME).out_of_order == 0


@settings(max_examples=60, deadline=None)
@given(moves=st.lists(st.tuples(st.integers(0, 39), st.integers(1, 20)), max_size=4),
       drops=st.sets(st.integers(0, 39), max_size=8), dups=st.sets(st.integers(0, 39), max_size=3),
       flips=st.sets(st.integers(0, 39), max_size=3))
def test_both_paths_agree_over_every_arrival_order(moves, drops, dups, flips):
    ref, pre = fresh(*PAIRS[APP])
    msgs = [corrupt(m) if k in flips else m for k, m in enumerate(frames(40)) if k not in drops]
    msgs = [x for k, m in enumerate(msgs) for x in ((m, m) if k in dups else (m,))]
    for i, by in moves:
        if i < len(msgs):
            msgs = overtaken(msgs, i, min(by, len(msgs) - 1 - i))
    for m in msgs:
        a, b = ref.decode(m), pre.decode(m)
        assert (a is None) == (b is None) and ref.last_error == pre.last_error
        if a is not None:
            assert a[1] == b[1]
    assert ref.counters(NAME) == pre.counters(NAME)
    c = ref.counters(NAME)
    assert c.lost >= 0 and c.out_of_order >= 0
    if not moves and not flips:   # in order: nothing late, every drop between the first and the last frame
        # sent seen (a gap of at most 8 here, so never a multiple of 16)
        first, last = min(set(range(40)) - drops), max(set(range(40)) - drops)
        assert c.out_of_order == 0 and c.lost == sum(1 for k in drops if first < k < last)
